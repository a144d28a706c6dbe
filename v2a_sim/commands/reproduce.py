"""``v2a reproduce``: the whole chain of published figures, resumable stage by stage."""
from __future__ import annotations

from pathlib import Path

from engine.errors import V2AError

from ._common import emit


def register(sub) -> None:
    from v2a_sim.reproduce.settings import PRESETS
    p = sub.add_parser("reproduce", help="run every stage behind the published figures (skips fresh stages)")
    p.add_argument("--preset", required=True, choices=sorted(PRESETS), help="dataset size and training budgets")
    p.add_argument("--out", required=True, metavar="results/NAME", help="folder of the run's summaries")
    p.add_argument("--work", metavar="DIR", help="folder for datasets, checkpoints and predictions "
                                                 "(default out/reproduce/NAME; never committed)")
    p.add_argument("--seed", type=int, metavar="S", help="dataset and training seed (default the preset's)")
    p.add_argument("--workers", type=int, default=2, metavar="W", help="processes for generation, rendering and "
                                                                        "rollouts (default 2)")
    p.add_argument("--stages", metavar="A,B", help="run only these stages and what they need")
    p.add_argument("--dry-run", action="store_true", help="say which stages would run, and stop")
    p.set_defaults(func=run)


def run(args) -> int:
    from v2a_sim.reproduce import runner, settings
    from v2a_sim.reproduce.context import Context
    from v2a_sim.reproduce.stages import STAGES
    if args.workers < 1:
        raise V2AError(f"--workers must be at least 1, got {args.workers}")
    names = [n for n in (args.stages or "").split(",") if n] or None
    bad = [n for n in names or [] if n not in STAGES]
    if bad:
        raise V2AError(f"unknown stage {bad[0]!r}; valid: {', '.join(STAGES)}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise V2AError(f"--out {out} is a file, not a folder")
    if not out.parent.is_dir():
        raise V2AError(f"--out folder {out.parent} does not exist")
    work = Path(args.work) if args.work else Path("out") / "reproduce" / (out.name or "run")
    ctx = Context(settings.get(args.preset, args.seed), out, work, args.workers)
    if args.dry_run:
        p = runner.plan(ctx, names)
        emit({"stages": p.order, "to_run": p.to_run, "keys": p.keys})
        return 0
    out.mkdir(exist_ok=True)
    work.mkdir(parents=True, exist_ok=True)
    summary = runner.run(ctx, names)
    emit({"out": str(out), "stages": list(summary["stages"]), "wall_s": summary["run"]["wall_s"]})
    return 0
