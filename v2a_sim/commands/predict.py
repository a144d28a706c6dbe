"""``v2a predict``: a trained model's plans for a split, as JSONL ``v2a evaluate`` scores."""
from __future__ import annotations

import sys

from ._common import emit, out_file


def register(sub) -> None:
    p = sub.add_parser("predict", help="write a trained model's plans for a split (JSONL)")
    p.add_argument("--model", required=True, metavar="CKPT", help="checkpoint from v2a train")
    p.add_argument("--data", required=True, metavar="DIR", help="dataset directory")
    p.add_argument("--split", required=True, metavar="S", help="train, val, test or benchmark")
    p.add_argument("--out", required=True, metavar="FILE", help='JSONL of {"id": ..., "plan": [...]}')
    p.add_argument("--scenes", metavar="FILE",
                   help="scenes.jsonl the model reads instead of the split's own (e.g. `v2a vision infer`); "
                        "object tokens are mapped back through each object's gt_index")
    p.add_argument("--threads", type=int, default=1, metavar="T")
    p.set_defaults(func=run)


def run(args) -> int:
    import torch
    from models import bundle, inferred
    from v2a_sim.evaluation import data as ev_data
    from engine.errors import V2AError
    from engine import scene as scene_mod
    if args.threads < 1:
        raise V2AError(f"--threads must be at least 1, got {args.threads}")
    out_file(args.out, "--out")
    torch.set_num_threads(max(1, min(2, args.threads)))
    b = bundle.load(args.model)
    split = ev_data.load_split(args.data, args.split)  # every record checked before the model reads it
    if args.scenes:
        for k, rec in ev_data.read_jsonl(args.scenes, "scenes", numbered=True):
            if isinstance(rec, dict) and rec.get("objects") == []:
                continue  # an inferred scene where the detector found nothing: the model reads it empty
            scene_mod.from_record(rec, where=f"{args.scenes} line {k}: ", max_objects=scene_mod.MAX_OBJECTS)
    slots = getattr(b.out, "max_objects", None)
    most = max((len(r["objects"]) for r in split.scenes.values()), default=0)
    if slots is not None and most > slots:
        raise V2AError(f"{args.data}/{args.split} has a scene of {most} objects; model {args.model} "
                       f"has {slots} object slots")
    items, plans, phantoms = inferred.predict_split(b, args.data, args.split, args.scenes)
    n = ev_data.write_predictions(args.out, ((it.q["id"], p) for it, p in zip(items, plans)))
    print(f"wrote {n} predictions to {args.out}", file=sys.stderr)
    emit({"predictions": str(args.out), "count": n, "model": b.kind,
          "invalid_share": round(sum(p == ["INVALID"] for p in plans) / max(1, n), 4),
          **({"scenes": str(args.scenes), "phantom_plans": phantoms} if args.scenes else {})})
    return 0
