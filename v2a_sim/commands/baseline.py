"""``v2a baseline``: reference predictions (oracle, invalid, random, blind-prior)."""
from __future__ import annotations

import sys

from engine.errors import V2AError

from v2a_sim.evaluation.baselines import KINDS

from ._common import emit


def register(sub) -> None:
    p = sub.add_parser("baseline", help="write reference predictions for a split as JSONL")
    p.add_argument("--data", required=True, metavar="DIR", help="dataset directory (v2a generate --out)")
    p.add_argument("--split", required=True, metavar="S", help="train, val, test or benchmark")
    p.add_argument("--kind", required=True, choices=KINDS, help="which baseline")
    p.add_argument("--out", required=True, metavar="FILE", help="predictions JSONL to write")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="seed of the random baseline (default 0)")
    p.set_defaults(func=run)


def run(args) -> int:
    from v2a_sim.evaluation import baselines, data

    split = data.load_split(args.data, args.split, scenes=args.kind in baselines.NEEDS_SCENES)
    if args.kind in baselines.NEEDS_SCENES:
        lost = sorted({q["scene_index"] for q in split.instructions} - set(split.scenes), key=str)
        if lost:
            raise V2AError(f"{args.split}/scenes.jsonl lacks scene {lost[0]} that instructions name")
    rows = baselines.predict(args.kind, split, args.seed)
    try:
        from tqdm import tqdm
        rows = tqdm(rows, total=len(split.instructions), desc=f"baseline {args.kind}", file=sys.stderr,
                    disable=None, leave=False)
    except ImportError:
        pass
    n = data.write_predictions(args.out, rows)
    emit({"kind": args.kind, "split": args.split, "seed": args.seed, "predictions": n, "out": str(args.out)})
    return 0
