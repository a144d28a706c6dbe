"""Vision inference speed: images per second through SegNet + ResNet-34, one JSON line.

    python benchmarks/vision.py [--data DIR] [--ckpt CKPT] [--split test] [--n 40]

With --ckpt, the trained networks (their config's widths); without, freshly
initialised networks of the ``short`` configuration, timed on ground-truth
masks for the attribute stage (an untrained SegNet finds nothing to describe).
Without --data, 12 scenes are written and rendered at 240x160 in a temporary
directory.  Baseline in the same run: the SegNet alone (ratio = pipeline
time / SegNet time).  One thread (torch.set_num_threads(1)), batch 1 as in
``v2a vision infer`` of a single scene, after one warm-up image.
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def _data(args) -> Path:
    if args.data:
        return Path(args.data)
    from v2a_sim import cli
    from v2a_sim.vision import scenes
    d = Path(tempfile.mkdtemp(prefix="v2a_vis_bench_"))
    scenes.write(d, {args.split: 12}, seed=11)
    if cli.main(["render", "--data", str(d), "--split", args.split, "--width", "240", "--height", "160"]) != 0:
        raise SystemExit("rendering failed")
    return d


def _nets(args):
    from v2a_sim.vision import config, data, labels, nets, train
    if args.ckpt:
        return train.load_nets(config.load(args.ckpt)) + (True,)
    cfg = config.get("short")
    return (cfg, nets.SegNet(cfg.seg_width).eval(),
            nets.AttrNet(labels.vocab().sizes(), cfg.attr_width, n_feats=data.N_FEATS).eval(), False)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--data")
    ap.add_argument("--ckpt")
    ap.add_argument("--split", default="test")
    ap.add_argument("--n", type=int, default=40)
    args = ap.parse_args()
    import torch
    torch.set_num_threads(1)
    from v2a_sim.vision import data, pipeline
    cfg, seg_net, attr_net, trained = _nets(args)
    split = data.load(_data(args), args.split, args.n, cfg.crop, progress=False)
    n = len(split.rgb)
    pipeline.detect(seg_net, split.rgb[:1], split.depth[:1], bs=1, cam=split.cam)
    t0 = time.perf_counter()
    found = [pipeline.detect(seg_net, split.rgb[i:i + 1], split.depth[i:i + 1], bs=1, cam=split.cam)[0]
             for i in range(n)]
    t_seg = time.perf_counter() - t0
    if not trained:
        found = [[split.seg[i] == k for k in sorted(set(split.seg[i].ravel()) - {253, 254, 255})] for i in range(n)]
    t1 = time.perf_counter()
    n_obj = sum(len(pipeline.describe(attr_net, split.rgb[i], split.depth[i], found[i], cfg.crop, split.cam))
                for i in range(n))
    t_attr = time.perf_counter() - t1
    print(json.dumps({"benchmark": "vision", "images": n, "objects": n_obj, "image_size": list(split.rgb.shape[1:3]),
                      "trained": trained, "seg_width": cfg.seg_width, "attr_width": cfg.attr_width, "crop": cfg.crop,
                      "images_per_s": round(n / (t_seg + t_attr), 2), "segnet_images_per_s": round(n / t_seg, 2),
                      "attr_objects_per_s": round(n_obj / t_attr, 1) if t_attr else None,
                      "ratio_to_segnet_alone": round((t_seg + t_attr) / t_seg, 2), "threads": 1}))


if __name__ == "__main__":
    main()
