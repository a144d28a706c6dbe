"""``v2a vision scenes|train|eval|infer``: the perception front end (docs/vision.md).

``scenes`` writes scene-only splits for rendering; ``train`` fits the SegNet and
the ResNet-34 attribute network on rendered splits; ``eval`` prints the
paper's Table 5 for test and benchmark; ``infer`` writes scene records of the
dataset schema from images.
"""
from __future__ import annotations

import sys
from pathlib import Path

from engine.errors import V2AError

from ._common import emit, out_file


def register(sub) -> None:
    p = sub.add_parser("vision", help="segmentation and attribute extraction from rendered scenes")
    vs = p.add_subparsers(dest="vision_command", metavar="STEP", parser_class=type(p))
    vs.required = True
    s = vs.add_parser("scenes", help="write scene-only splits (DIR/<split>/scenes.jsonl) for rendering")
    s.add_argument("--out", required=True, metavar="DIR")
    s.add_argument("--seed", type=int, default=0)
    for split, n in (("train", 600), ("val", 100), ("test", 150), ("benchmark", 150)):
        s.add_argument(f"--{split}", type=int, default=n, metavar="N", help=f"scenes (default {n})")
    s.set_defaults(func=run_scenes)
    t = vs.add_parser("train", help="train SegNet then the attribute ResNet-34 on DIR/train (val for selection)")
    t.add_argument("--data", required=True, metavar="DIR")
    t.add_argument("--out", required=True, metavar="CKPT")
    t.add_argument("--config", default="short", help="short (10 min), small (22 min), medium (33 min CPU), full, tiny")
    t.add_argument("--seed", type=int)
    t.add_argument("--train-limit", type=int, metavar="N", help="use the first N rendered train scenes")
    t.add_argument("--seg-epochs", type=int)
    t.add_argument("--attr-epochs", type=int)
    t.set_defaults(func=run_train)
    e = vs.add_parser("eval", help="print Table 5 (per-attribute accuracy, overall, position error)")
    e.add_argument("--data", required=True, metavar="DIR")
    e.add_argument("--ckpt", required=True, metavar="CKPT")
    e.add_argument("--splits", default="test,benchmark", metavar="S[,S]")
    e.add_argument("--limit", type=int, metavar="N", help="first N scenes of each split")
    e.add_argument("--json", metavar="FILE", help="also write the figures as JSON")
    e.set_defaults(func=run_eval)
    i = vs.add_parser("infer", help="write inferred scene records (scenes.jsonl schema)")
    i.add_argument("--ckpt", required=True, metavar="CKPT")
    src = i.add_mutually_exclusive_group(required=True)
    src.add_argument("--data", metavar="DIR", help="dataset dir with rendered DIR/<split>/images")
    src.add_argument("--frames", metavar="DIR", help="output of `v2a render --scene FILE --out DIR`")
    i.add_argument("--split", metavar="S", help="split (with --data)")
    i.add_argument("--limit", type=int, metavar="N")
    i.add_argument("--out", required=True, metavar="FILE", help="JSONL of scene records (JSON with --frames)")
    i.set_defaults(func=run_infer)


def _positive(name: str, v) -> None:
    if v is not None and v < 0:
        raise V2AError(f"--{name} must be >= 0")


def run_scenes(args) -> int:
    from v2a_sim.vision import scenes
    counts = {s: getattr(args, s) for s in ("train", "val", "test", "benchmark")}
    for k, v in counts.items():
        _positive(k, v)
    emit({"out": args.out, "seed": args.seed, "scenes": scenes.write(args.out, counts, args.seed)})
    return 0


def run_train(args) -> int:
    from v2a_sim.vision import config
    out_file(args.out, "--out")  # before training: a missing folder is an error, never created
    for k in ("train_limit", "seg_epochs", "attr_epochs"):
        _positive(k.replace("_", "-"), getattr(args, k))
    cfg = config.get(args.config, seed=args.seed, train_limit=args.train_limit,
                     seg_epochs=args.seg_epochs, attr_epochs=args.attr_epochs)
    from v2a_sim.vision import train
    emit(train.run(args.data, args.out, cfg, progress=True))
    return 0


def _nets(path):
    import torch
    from v2a_sim.vision import config, train
    ck = config.load(path)
    torch.set_num_threads(max(1, min(int(ck["config"].get("threads", 1)), 2)))
    return train.load_nets(ck)


def run_eval(args) -> int:
    _positive("limit", args.limit)
    splits = [s for s in args.splits.split(",") if s]
    if not splits:
        raise V2AError("--splits needs at least one split name")
    cfg, seg_net, attr_net = _nets(args.ckpt)
    from v2a_sim.vision import data, evaluate
    results = {s: evaluate.evaluate(seg_net, attr_net, data.load(args.data, s, args.limit, cfg.crop), cfg.crop)
               for s in splits}
    print(evaluate.table(results))
    if args.json:
        from v2a_sim.vision.infer import write_jsonl
        write_jsonl(args.json, [results])
    return 0


def _infer_split(args, cfg, seg_net, attr_net) -> dict:
    from tqdm import tqdm

    from v2a_sim.vision import data, infer, pipeline
    if not args.split:
        raise V2AError("--data needs --split S")
    split = data.load(args.data, args.split, args.limit, cfg.crop)
    frames = pipeline.detect(seg_net, split.rgb, split.depth, cam=split.cam)
    recs = []
    for row, masks in enumerate(tqdm(frames, desc=f"infer {args.split}", unit="scene", file=sys.stderr)):
        dets = pipeline.describe(attr_net, split.rgb[row], split.depth[row], masks, cfg.crop, split.cam)
        recs.append(infer.scene_record(dets, split.records[row], split.seg[row]))
    infer.write_jsonl(args.out, recs)
    return {"out": args.out, "scenes": len(recs), "objects": sum(len(r["objects"]) for r in recs),
            "empty_scenes": sum(not r["objects"] for r in recs)}


def _infer_frames(args, cfg, seg_net, attr_net) -> dict:
    import numpy as np

    from v2a_sim.vision import camera, data, infer, pipeline
    d = Path(args.frames)
    paths = {"rgb": d / "rgb.png", "depth": d / "depth.npy", "seg": d / "seg.png"}
    for k in ("rgb", "depth"):
        if not paths[k].is_file():
            raise V2AError(f"no {paths[k]} (render with: v2a render --scene FILE --out {d})")
    if not paths["seg"].is_file():
        paths["seg"] = paths["rgb"]  # the label image is not used without ground truth
    rgb, depth, _ = data.read_images(paths)
    cam = camera.scene_camera(str(d / "camera.json"))
    masks = pipeline.detect(seg_net, rgb[None], depth[None], cam=cam)[0]
    rec = infer.scene_record(pipeline.describe(attr_net, rgb, depth, masks, cfg.crop, cam))
    out = out_file(args.out, "--out")
    infer.write_jsonl(out, [rec])
    return {"out": args.out, "scenes": 1, "objects": len(rec["objects"]), "shape": list(np.shape(rgb))}


def run_infer(args) -> int:
    _positive("limit", args.limit)
    cfg, seg_net, attr_net = _nets(args.ckpt)
    emit(_infer_split(args, cfg, seg_net, attr_net) if args.data else _infer_frames(args, cfg, seg_net, attr_net))
    return 0
