"""Training loops: SegNet on rendered masks, then the ResNet-34 attribute network.

The attribute network trains on ground-truth-mask crops plus the crops of the
trained SegNet's own masks matched to ground truth (``detector_samples``).
Deterministic for a seed (torch and numpy seeded, batches from a seeded
permutation, single-process).  Each stage ends with an atomic checkpoint;
a rerun with the same ``--out`` resumes after the last finished stage
(``<out>.seg.pt`` holds the trained SegNet).
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import torch
from torch.nn import functional as F

from . import config as C
from . import data, labels, nets, pipeline, segment
from .nets import crops_float, predict_attrs


def seed_all(seed: int) -> torch.Generator:
    torch.manual_seed(seed)
    np.random.seed(seed)
    g = torch.Generator()
    g.manual_seed(seed)
    return g


def _log(msg: str) -> None:
    print(f"v2a vision: {msg}", file=sys.stderr, flush=True)


def _batches(n: int, bs: int, gen: torch.Generator):
    perm = torch.randperm(n, generator=gen)
    for i in range(0, n, bs):
        yield perm[i:i + bs]


def seg_tensors(split: data.Split) -> tuple:
    fg, off = segment.targets(split.seg)
    return segment.net_input(split.rgb, split.depth, split.cam), torch.from_numpy(fg), torch.from_numpy(off)


def _flip_seg(x, fg, off):
    off = off.flip(-1).clone()
    off[:, 1] = -off[:, 1]
    return x.flip(-1), fg.flip(-1), off


def train_seg(cfg: C.Config, train: data.Split, progress=True) -> tuple:
    gen = seed_all(cfg.seed)
    net = nets.SegNet(cfg.seg_width)
    opt = torch.optim.Adam(net.parameters(), cfg.seg_lr)
    x, fg, off = seg_tensors(train)
    steps = cfg.seg_epochs * -(-len(x) // cfg.seg_batch)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, cfg.seg_lr, total_steps=max(steps, 1))
    log = []
    for ep in range(cfg.seg_epochs):
        net.train()
        tot, t0 = 0.0, time.time()
        for idx in _batches(len(x), cfg.seg_batch, gen):
            b = (x[idx], fg[idx], off[idx])
            if torch.rand(1, generator=gen).item() < 0.5:
                b = _flip_seg(*b)
            loss = segment.loss(net(b[0]), *b[1:])
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            tot += loss.item() * len(idx)
        log.append({"epoch": ep, "seg_loss": tot / len(x), "seconds": time.time() - t0})
        if progress:
            _log(f"seg epoch {ep + 1}/{cfg.seg_epochs} loss {tot / len(x):.4f} ({time.time() - t0:.0f} s)")
    return net, log


def detector_samples(seg_net, split: data.Split, crop: int) -> dict:
    """Attribute samples from the SegNet's own masks (matched to ground truth by IoU >= 0.5),
    so the attribute network also sees the mask errors it will meet at test time."""

    out = {k: [] for k in ("crops", "feats", "y", "pos", "geo")}
    index = {(int(r), int(i)): k for k, (r, i) in enumerate(split.obj)}
    for row, masks in enumerate(pipeline.detect(seg_net, split.rgb, split.depth, cam=split.cam)):
        gts = {i: split.seg[row] == i for (r, i) in index if r == row}
        for g, p in segment.match(masks, gts).items():
            f, xy = data.features(split.cam, masks[p], split.depth[row])
            out["crops"].append(data.make_input(split.rgb[row], masks[p], crop))
            out["feats"].append(f)
            out["geo"].append(xy)
            out["y"].append(split.y[index[(row, g)]])
            out["pos"].append(split.pos[index[(row, g)]])
    return {k: np.asarray(v) for k, v in out.items()}


def attr_tensors(split, extra: dict | None = None) -> tuple:
    parts = [dict(crops=split.crops, feats=split.feats, y=split.y, pos=split.pos, geo=split.geo)]
    if extra is not None and len(extra["y"]):
        parts.append(extra)
    cat = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    res = np.nan_to_num(np.clip((cat["pos"] - cat["geo"]).astype(np.float32), -0.15, 0.15))
    return (torch.from_numpy(cat["crops"]), torch.from_numpy(np.nan_to_num(cat["feats"])),
            torch.from_numpy(cat["y"].astype(np.int64)), torch.from_numpy(res))


def attr_loss(out: dict, y: torch.Tensor, res: torch.Tensor) -> torch.Tensor:
    ce = sum(F.cross_entropy(out[a], y[:, k]) for k, a in enumerate(labels.ATTRS))
    return ce + F.smooth_l1_loss(out["pos"] * 20.0, res * 20.0)


def _flip_attr(c, f, res):
    f, res = f.clone(), res.clone()
    f[:, 1], res[:, 1] = -f[:, 1], -res[:, 1]
    return c.flip(-1), f, res


def attr_accuracy(pred: dict, y: np.ndarray) -> dict:
    acc = {a: float((pred[a] == y[:, k]).mean()) for k, a in enumerate(labels.ATTRS)}
    acc["overall"] = float(np.mean([acc[a] for a in labels.ATTRS]))
    return acc


def train_attr(cfg: C.Config, train: data.Split, val: data.Split | None, progress=True,
               extra: dict | None = None) -> tuple:
    gen = seed_all(cfg.seed + 1)
    net = nets.AttrNet(labels.vocab().sizes(), cfg.attr_width, n_feats=data.N_FEATS)
    opt = torch.optim.AdamW(net.parameters(), cfg.attr_lr, weight_decay=1e-4)
    c, f, y, res = attr_tensors(train, extra)
    steps = cfg.attr_epochs * -(-len(c) // cfg.attr_batch)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, cfg.attr_lr, total_steps=max(steps, 1))
    log, best = [], (-1.0, None)
    for ep in range(cfg.attr_epochs):
        net.train()
        tot, t0 = 0.0, time.time()
        for idx in _batches(len(c), cfg.attr_batch, gen):
            bc, bf, br = c[idx], f[idx], res[idx]
            if torch.rand(1, generator=gen).item() < 0.5:
                bc, bf, br = _flip_attr(bc, bf, br)
            loss = attr_loss(net(crops_float(bc), bf), y[idx], br)
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            tot += loss.item() * len(idx)
        entry = {"epoch": ep, "attr_loss": tot / len(c), "seconds": time.time() - t0}
        if val is not None and len(val.crops):
            acc = attr_accuracy(predict_attrs(net, torch.from_numpy(val.crops), torch.from_numpy(val.feats)),
                                val.y)
            entry["val_overall"] = acc["overall"]
            if acc["overall"] > best[0]:
                best = (acc["overall"], {k: v.clone() for k, v in net.state_dict().items()})
        log.append(entry)
        if progress:
            _log(f"attr epoch {ep + 1}/{cfg.attr_epochs} loss {entry['attr_loss']:.4f}"
                 + (f" val {entry['val_overall']:.3f}" if "val_overall" in entry else "")
                 + f" ({entry['seconds']:.0f} s)")
    if best[1] is not None:
        net.load_state_dict(best[1])
    return net, log


def payload(cfg: C.Config, seg_net, attr_net, log: dict) -> dict:
    vocab = {a: list(v) for a, v in labels.vocab().classes.items()}
    return {"format": C.FORMAT, "config": C.as_dict(cfg), "vocab": vocab,
            "seg": seg_net.state_dict() if seg_net is not None else {},
            "attr": attr_net.state_dict() if attr_net is not None else {}, "log": log}


SEG_KEYS = ("seg_width", "seg_epochs", "seg_batch", "seg_lr", "seed", "train_limit", "threads")


def _seg_key(cfg: dict) -> tuple:
    return tuple(cfg.get(k) for k in SEG_KEYS)


def run(data_dir, out, cfg: C.Config, progress: bool = True) -> dict:
    """Train both stages (resuming after a finished SegNet stage) and write ``out``."""
    torch.set_num_threads(min(cfg.threads, 2))
    out = Path(out)
    stage = out.with_name(out.name + ".seg.pt")
    train = data.load(data_dir, "train", cfg.train_limit, cfg.crop, progress)
    t0 = time.time()
    if stage.is_file() and _seg_key(C.load(stage)["config"]) == _seg_key(C.as_dict(cfg)):
        ck = C.load(stage)
        seg_net = nets.SegNet(cfg.seg_width)
        seg_net.load_state_dict(ck["seg"])
        seg_log = ck["log"]["seg"]
        _log(f"resumed the trained SegNet from {stage}")
    else:
        seg_net, seg_log = train_seg(cfg, train, progress)
        C.save(stage, payload(cfg, seg_net, None, {"seg": seg_log}))
    val = None
    if (Path(data_dir) / "val" / "scenes.jsonl").is_file():
        try:
            val = data.load(data_dir, "val", None, cfg.crop, progress)
        except Exception as exc:  # an unrendered val split only loses model selection
            _log(f"no validation split used ({exc})")
    extra = detector_samples(seg_net, train, cfg.crop) if cfg.detector_samples else None
    attr_net, attr_log = train_attr(cfg, train, val, progress, extra)
    n_extra = int(len(extra["y"])) if extra is not None else 0
    log = {"seg": seg_log, "attr": attr_log, "train_scenes": len(train.records),
           "train_objects": int(len(train.crops)), "detector_samples": n_extra, "seconds": time.time() - t0}
    C.save(out, payload(cfg, seg_net, attr_net, log))
    return {"checkpoint": str(out), "train_scenes": len(train.records), "train_objects": int(len(train.crops)),
            "detector_samples": n_extra,
            "seg_loss": seg_log[-1]["seg_loss"] if seg_log else None,
            "attr_loss": attr_log[-1]["attr_loss"] if attr_log else None,
            "val_overall": max((e.get("val_overall", -1) for e in attr_log), default=None),
            "seconds": round(time.time() - t0, 1)}


def load_nets(ck: dict) -> tuple:
    cfg = C.from_dict(ck["config"])
    if ck["vocab"] != {a: list(v) for a, v in labels.vocab().classes.items()}:
        from engine.errors import V2AError
        raise V2AError("checkpoint vocabulary differs from the catalogue's attributes; retrain")
    seg_net = nets.SegNet(cfg.seg_width)
    seg_net.load_state_dict(ck["seg"])
    attr_net = nets.AttrNet(labels.vocab().sizes(), cfg.attr_width, n_feats=data.N_FEATS)
    attr_net.load_state_dict(ck["attr"])
    return cfg, seg_net.eval(), attr_net.eval()
