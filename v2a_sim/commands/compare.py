"""``v2a compare``: how often the engine's and the physics' verdicts agree over a split."""
from __future__ import annotations

import os

from ._common import add_backend_args, emit, out_dir, out_file


def register(sub) -> None:
    p = sub.add_parser("compare", help="symbolic vs physical verdicts on ground-truth and corrupted plans")
    p.add_argument("--data", required=True, metavar="DIR", help="a dataset written by v2a generate")
    p.add_argument("--split", required=True, metavar="S", help="train, val, test or benchmark")
    p.add_argument("--limit", type=int, metavar="N", help="first N valid instructions (default all)")
    p.add_argument("--skip", type=int, default=0, metavar="K",
                   help="skip the first K valid instructions (e.g. those a controller was tuned on; default 0)")
    p.add_argument("--corrupt", type=int, default=1, metavar="K", help="corrupted plans per instruction (default 1)")
    p.add_argument("--workers", type=int, default=1, metavar="W", help="worker processes (default 1)")
    add_backend_args(p)
    p.add_argument("--out", metavar="REPORT", help="write REPORT.json and REPORT.md (REPORT without extension)")
    p.add_argument("--videos", metavar="DIR", help="write an mp4 of each disagreement (at most --max-videos)")
    p.add_argument("--max-videos", type=int, default=10, metavar="M")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def _check(args) -> None:
    """Every value checked before the sweep: counts, output paths, and the split's records
    (v2a_sim.evaluation.data.load_split), so a bad record is exit 2, never a "crash" disagreement."""
    from engine.errors import V2AError
    from v2a_sim.evaluation.data import load_split
    for name in ("limit", "skip", "corrupt", "workers", "max_videos"):
        v = getattr(args, name)
        if v is not None and (v < 0 or (name == "workers" and v < 1)):
            least = "at least 1" if name == "workers" else ">= 0"
            raise V2AError(f"--{name.replace('_', '-')} must be {least}, got {v}")
    if args.out:
        base = _base(args.out)
        if not os.path.basename(base) or os.path.isdir(base):
            raise V2AError(f"--out {args.out} names a folder; give REPORT (REPORT.json and REPORT.md are written)")
        out_file(base + ".json", "--out")
    if args.videos:
        out_dir(args.videos, "--videos")
    load_split(args.data, args.split, keys=COMPARE_KEYS)


COMPARE_KEYS = ("id", "scene_index", "task", "valid", "targets", "params", "gt_plan")  # what compare reads


def _base(out: str) -> str:
    return out[:-5] if out.endswith(".json") else out[:-3] if out.endswith(".md") else out


def _write(path, text: str) -> None:
    from v2a_sim.files import atomic_write
    atomic_write(path, text)


def _videos(rep, data, split, out_dir, most: int) -> list:
    from pathlib import Path

    from v2a_sim.control.verdict.compare import load_split
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.verdict.rollout import rollout
    from v2a_sim.control.verdict.video import Recorder, write
    scenes, _ = load_split(data, split)
    Path(out_dir).mkdir(exist_ok=True)  # the folder asked for; its parent was checked to exist
    paths = []
    for d in rep["disagreements"][:most]:
        ph = new(scenes[d["scene_index"]])
        rec = Recorder(ph.twin)
        rollout(ph, d["task"], d["targets"], d["params"], d["plan"], recorder=rec)
        path = Path(out_dir) / f"{d['id']}_{d['kind']}.mp4"
        write(rec.frames, path)
        rec.close()
        d["video"] = str(path)
        paths.append(str(path))
    return paths


def run(args) -> int:
    import json

    from v2a_sim.control.verdict.compare import markdown, report, sweep
    _check(args)
    results, skipped = sweep(args.data, args.split, args.limit, args.corrupt, args.workers, not args.quiet,
                             skip=args.skip, backend=args.backend, address=args.address)
    rep = report(results, skipped)
    if args.videos:
        rep["videos"] = _videos(rep, args.data, args.split, args.videos, args.max_videos)
    if args.out:
        base = _base(args.out)
        _write(base + ".json", json.dumps(rep, indent=1) + "\n")
        _write(base + ".md", markdown(rep, args.data, args.split))
    summary = {k: v for k, v in rep.items() if k != "disagreements"}
    summary["disagreements"] = len(rep["disagreements"])
    emit(summary)
    return 0
