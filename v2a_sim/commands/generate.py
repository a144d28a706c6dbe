"""``v2a generate``: write a dataset (scenes, instructions, programs, plans)."""
from __future__ import annotations

from engine.errors import V2AError

from ._common import emit, out_dir


def register(sub) -> None:
    p = sub.add_parser("generate", help="write a V2A dataset (four splits) to DIR")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (resumes an unfinished run)")
    p.add_argument("--preset", default="small", help="paper (Table 3 sizes) or small (default; for tests and the demo)")
    p.add_argument("--seed", default="0", metavar="S", help="integer seed (default 0)")
    p.add_argument("--workers", default="1", metavar="K",
                   help="worker processes (default 1); the bytes do not depend on it")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _int(name: str, text: str, low: int) -> int:
    if not (text.isascii() and text.isdigit() and len(text) <= 18):
        raise V2AError(f"--{name} must be an integer, got {text[:40]!r}")
    v = int(text)
    if v < low:
        raise V2AError(f"--{name} must be at least {low}, got {v}")
    return v


def run(args) -> int:
    from v2a_sim.dataset import pipeline, runner
    if args.preset not in pipeline.PRESETS:
        raise V2AError(f"unknown preset {args.preset!r}; valid: {', '.join(pipeline.PRESETS)}")
    out_dir(args.out, "--out")
    seed = _int("seed", args.seed, 0)
    workers = _int("workers", args.workers, 1)
    meta = runner.generate(args.out, preset=args.preset, seed=seed, workers=workers, progress=not args.quiet)
    emit({"out": args.out, **meta})
    return 0
