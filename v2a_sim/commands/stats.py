"""``v2a stats``: counts of a generated dataset per split, task, template and validity."""
from __future__ import annotations

from pathlib import Path

from ._common import emit


def register(sub) -> None:
    p = sub.add_parser("stats", help="print dataset counts as JSON and write a PNG histogram")
    p.add_argument("--data", required=True, metavar="DIR", help="a folder written by v2a generate")
    p.add_argument("--plot", metavar="FILE.png", help="histogram path (default DIR/stats.png)")
    p.set_defaults(func=run)


def run(args) -> int:
    from v2a_sim.dataset import stats
    st = stats.compute(args.data)
    path = Path(args.plot) if args.plot else Path(args.data) / "stats.png"
    if path.parent and not path.parent.is_dir():
        from engine.errors import V2AError
        raise V2AError(f"--plot folder {path.parent} does not exist")
    stats.plot(st, path)
    st["plot"] = str(path)
    emit(st)
    return 0
