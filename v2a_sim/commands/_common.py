"""Arguments shared by several subcommands."""
from __future__ import annotations

import json
import sys

from engine.errors import V2AError


def add_task_args(p) -> None:
    p.add_argument("--scene", required=True, metavar="FILE", help="one scene JSON (ours, SHOP-VRB or MuBlE)")
    p.add_argument("--task", required=True, metavar="NAME", help="one of the 22 task names")
    p.add_argument("--targets", required=True, metavar="I[,J]", help="object indices, comma-separated")
    p.add_argument("--param", action="append", default=[], metavar="K=V", help="task parameter, e.g. direction=left")


def add_backend_args(p) -> None:
    """--backend and --address (where the rollouts run; v2a_sim.backends)."""
    p.add_argument("--backend", choices=("local", "ray"), default="local",
                   help="local processes (default; --workers W) or Ray actors (pip install 'v2a-sim[ray]')")
    p.add_argument("--address", metavar="auto|HOST:PORT",
                   help="with --backend ray: the cluster to join (default: a private local instance)")


def targets(text: str) -> tuple:
    try:
        return tuple(int(x) for x in text.split(","))
    except ValueError:
        raise V2AError(f"--targets must be object indices like 0 or 0,2, got {text!r}") from None


def params(pairs) -> dict:
    out = {}
    for pair in pairs:
        k, sep, v = pair.partition("=")
        if not sep or not k:
            raise V2AError(f"--param must be K=V, got {pair!r}")
        out[k] = v
    return out


def emit(obj) -> None:
    sys.stdout.write(json.dumps(obj) + "\n")
