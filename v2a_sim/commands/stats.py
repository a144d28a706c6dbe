"""``v2a stats``: counts of a generated dataset per split, task, template and validity."""
from __future__ import annotations

from pathlib import Path

from ._common import emit, out_file


def register(sub) -> None:
    p = sub.add_parser("stats", help="print dataset counts as JSON and write a PNG histogram")
    p.add_argument("--data", required=True, metavar="DIR", help="a folder written by v2a generate")
    p.add_argument("--plot", metavar="FILE.png", help="histogram path (default DIR/stats.png)")
    p.set_defaults(func=run)


def _check(data) -> None:
    """Every split's records checked (v2a_sim.evaluation.data), and each template and task known."""
    from engine import tasks
    from engine.errors import V2AError
    from v2a_sim.dataset.language import templates
    from v2a_sim.dataset.pipeline import SPLITS
    from v2a_sim.evaluation import data as ev_data
    root = Path(data)
    if not (root / "dataset.json").is_file():
        raise V2AError(f"{root} holds no dataset.json; run v2a generate --out {root} first")
    ev_data._meta(root)
    known = {t.id for t in templates()}
    for s in SPLITS:
        if not (root / s / "instructions.jsonl").is_file():
            continue
        sp = ev_data.load_split(root, s)
        for k, q in enumerate(sp.instructions, 1):
            if q["template_id"] not in known:
                raise V2AError(f"{root / s / 'instructions.jsonl'} record {k}: field 'template_id' "
                               f"{str(q['template_id'])[:20]!r} is no template (0..{max(known)})")
            tasks.get(q["task"])


def run(args) -> int:
    from v2a_sim.dataset import stats
    _check(args.data)
    path = out_file(args.plot, "--plot") if args.plot else Path(args.data) / "stats.png"
    st = stats.compute(args.data)
    stats.plot(st, path)
    st["plot"] = str(path)
    emit(st)
    return 0
