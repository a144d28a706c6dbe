"""Arguments shared by several subcommands, and the checks every command-line value passes.

Every value read from the command line is checked here before anything is built from it:
a bad one is a V2AError of one line naming the option (exit 2, see v2a_sim.cli).
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from engine.errors import V2AError

TARGETS_MAX = 2  # a task takes one or two objects
PARAM_MAX = 200  # characters in one --param value


def add_task_args(p) -> None:
    add_scene_args(p, required=True)
    p.add_argument("--task", required=True, metavar="NAME", help="one of the 22 task names")
    p.add_argument("--targets", required=True, metavar="I[,J]", help="object indices, comma-separated")
    p.add_argument("--param", action="append", default=[], metavar="K=V", help="task parameter, e.g. direction=left")


def add_scene_args(p, required: bool = True, group=None) -> None:
    (group or p).add_argument("--scene", required=required if group is None else False, metavar="FILE",
                              help="one scene JSON (ours, SHOP-VRB or MuBlE), or a combined file with --index")
    p.add_argument("--index", metavar="K", help='which scene of a combined {"info", "scenes": [...]} file')


def index(text) -> int | None:
    """--index K: an ASCII non-negative integer."""
    if text is None:
        return None
    from engine.tokens import index_of
    i = index_of(text) if isinstance(text, str) and len(text) <= 9 else None
    if i is None and isinstance(text, str) and text.isascii() and text.isdigit() and len(text) <= 9:
        i = int(text)
    if i is None:
        raise V2AError(f"--index must be a scene position like 0 or 3, got {_short(text)}")
    return i


def load_scene(args):
    """The engine Scene of --scene FILE [--index K], every field checked (SceneError names the field)."""
    from engine import scene
    return scene.load(args.scene, index(getattr(args, "index", None)))


def add_backend_args(p) -> None:
    """--backend and --address (where the rollouts run; v2a_sim.backends)."""
    p.add_argument("--backend", choices=("local", "ray"), default="local",
                   help="local processes (default; --workers W) or Ray actors (pip install 'v2a-sim[ray]')")
    p.add_argument("--address", metavar="auto|HOST:PORT",
                   help="with --backend ray: the cluster to join (default: a private local instance)")


def targets(text: str) -> tuple:
    from engine.tokens import index_of
    parts = text.split(",") if len(text) <= 40 else []
    out = tuple(index_of(x) for x in parts)
    if not out or len(out) > TARGETS_MAX or None in out:
        raise V2AError(f"--targets must be object indices like 0 or 0,2, got {_short(text)}")
    return out


def params(pairs) -> dict:
    out = {}
    for pair in pairs:
        k, sep, v = pair.partition("=")
        if not sep or not k or len(pair) > PARAM_MAX:
            raise V2AError(f"--param must be K=V, got {_short(pair)}")
        out[k] = v
    return out


def out_file(path, option: str) -> Path:
    """An output file's path: its folder must exist (never created) and it must not be a folder."""
    p = Path(path)
    if str(path).endswith(("/", "\\")) or p.is_dir():
        raise V2AError(f"{option} {path} is a folder; give a file name")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise V2AError(f"{option} {path}: folder {parent} does not exist")
    return p


def out_dir(path, option: str) -> Path:
    """An output folder: it may be new, but the folder holding it must exist."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise V2AError(f"{option} {path} is a file, not a folder")
    parent = p.resolve().parent
    if not p.exists() and not parent.is_dir():
        raise V2AError(f"{option} {path}: folder {parent} does not exist")
    return p


def _short(v) -> str:
    r = repr(v)
    return r if len(r) <= 40 else r[:36] + "...'"


def _finite(obj):
    """obj with every non-finite float as null (JSON has no NaN)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def emit(obj) -> None:
    """One line of JSON on stdout; always valid JSON (a NaN would be written as null)."""
    try:
        text = json.dumps(obj, allow_nan=False)
    except ValueError:
        text = json.dumps(_finite(obj), allow_nan=False)
    sys.stdout.write(text + "\n")
