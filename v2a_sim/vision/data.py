"""Rendered splits as arrays: images, depth, masks, object crops and attribute labels.

A split is ``DIR/<split>/scenes.jsonl`` plus the renderer's files
``DIR/<split>/images/<index>_rgb.png``, ``_depth.npy`` (float32 metres along
the view axis) and ``_seg.png`` (uint8: object index, 253 arm, 254 table, 255
background), as written by ``v2a render --data DIR --split S``.  Scenes whose
three files are missing are skipped (and counted).

``load(DIR, split)`` reads a split once and caches the arrays in
``DIR/<split>/vision_cache_<W>x<H>_c<S>.npz`` (written atomically).
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import NamedTuple

import numpy as np

from engine.errors import V2AError
from v2a_sim.files import atomic_path

from . import camera, labels

CROP = 64  # attribute-network input side (pixels)
N_FEATS = 8
SEG_FILES = ("rgb.png", "depth.npy", "seg.png")  # the renderer's file names (v2a_sim.sim.render.FILES)


class Split(NamedTuple):
    records: list  # scene records, in file order, only rendered scenes
    rgb: np.ndarray  # (N, H, W, 3) uint8
    depth: np.ndarray  # (N, H, W) float32
    seg: np.ndarray  # (N, H, W) uint8
    crops: np.ndarray  # (M, 6, CROP, CROP) uint8: masked object crop, full image
    feats: np.ndarray  # (M, N_FEATS) float32 geometric features of the mask
    y: np.ndarray  # (M, len(ATTRS)) int64 class indices
    pos: np.ndarray  # (M, 2) float32 ground-truth (x, y)
    geo: np.ndarray  # (M, 2) float32 geometric position estimate from the GT mask
    obj: np.ndarray  # (M, 2) int64 (scene row, object index)
    missing: int  # scenes without rendered files
    invisible: int  # objects with no visible pixel
    cam: camera.Camera  # the camera of the images (camera.json beside them, else the twin's)


def camera_for(split_dir) -> camera.Camera:
    return camera.scene_camera(str(Path(split_dir) / "images" / "camera.json"))


def image_paths(split_dir: Path, index: int) -> dict:
    d = Path(split_dir) / "images"
    return {f.split(".")[0]: d / f"{index}_{f}" for f in SEG_FILES}


def read_records(path: Path, limit: int | None = None) -> list:
    if not Path(path).is_file():
        raise V2AError(f"no scene records at {path}")
    out = []
    with open(path) as fh:
        for n, line in enumerate(fh):
            if limit is not None and len(out) >= limit:
                break
            if line.strip():
                try:
                    out.append(json.loads(line))
                except ValueError:
                    raise V2AError(f"{path}:{n + 1} is not JSON") from None
    return out


def read_images(paths: dict) -> tuple:
    import cv2
    rgb = cv2.imread(str(paths["rgb"]), cv2.IMREAD_COLOR)
    seg = cv2.imread(str(paths["seg"]), cv2.IMREAD_UNCHANGED)
    if rgb is None or seg is None:
        raise V2AError(f"cannot read rendered images {paths['rgb']}")
    depth = np.load(paths["depth"], allow_pickle=False).astype(np.float32)
    return np.ascontiguousarray(rgb[..., ::-1]), depth, seg


def crop_box(mask: np.ndarray, margin: float = 0.15) -> tuple:
    """Square (y0, y1, x0, x1) around the mask, ``margin`` of its side added, maybe off-image."""
    vs, us = np.nonzero(mask)
    cy, cx = (vs.min() + vs.max() + 1) / 2.0, (us.min() + us.max() + 1) / 2.0
    side = max(vs.max() - vs.min() + 1, us.max() - us.min() + 1, 4) * (1.0 + 2 * margin)
    h = side / 2.0
    return int(round(cy - h)), int(round(cy + h)), int(round(cx - h)), int(round(cx + h))


def _padded_crop(img: np.ndarray, box: tuple) -> np.ndarray:
    y0, y1, x0, x1 = box
    H, W = img.shape[:2]
    out = np.zeros((y1 - y0, x1 - x0) + img.shape[2:], img.dtype)
    sy0, sy1, sx0, sx1 = max(y0, 0), min(y1, H), max(x0, 0), min(x1, W)
    out[sy0 - y0:sy1 - y0, sx0 - x0:sx1 - x0] = img[sy0:sy1, sx0:sx1]
    return out


def make_input(rgb: np.ndarray, mask: np.ndarray, size: int = CROP) -> np.ndarray:
    """(6, size, size) uint8: the masked object crop beside the whole image."""
    import cv2
    box = crop_box(mask)
    masked = rgb * mask[..., None].astype(rgb.dtype)
    obj = cv2.resize(_padded_crop(masked, box), (size, size), interpolation=cv2.INTER_AREA)
    full = cv2.resize(rgb, (size, size), interpolation=cv2.INTER_AREA)
    return np.concatenate([obj, full], 2).transpose(2, 0, 1).copy()


def features(cam, mask: np.ndarray, depth: np.ndarray) -> tuple:
    """(feature vector, geometric (x, y)) of one mask; metric extents tell the size."""
    x, y = camera.position(cam, mask, depth)
    p = camera.mask_points(cam, mask, depth)
    lo, hi = np.percentile(p, [2, 98], axis=0)
    d = float(np.median(depth[mask]))
    vs, us = np.nonzero(mask)
    aspect = (us.max() - us.min() + 1) / (vs.max() - vs.min() + 1)
    f = [x - 0.45, y, hi[2] * 5, (hi[0] - lo[0]) * 5, (hi[1] - lo[1]) * 5, d - 1.0,
         np.log(mask.sum()) / 5.0, np.log(aspect)]
    return np.asarray(f, np.float32), (x, y)


def object_entries(records, rgb, depth, seg, cam, size: int = CROP) -> dict:
    """Per visible ground-truth object: crop, features, labels, positions."""
    from engine import scene as scene_mod
    out = {k: [] for k in ("crops", "feats", "y", "pos", "geo", "obj")}
    invisible = 0
    for row, rec in enumerate(records):
        sc = scene_mod.from_record(rec)
        for o in sc.objects:
            mask = seg[row] == o.index
            if mask.sum() < 2:
                invisible += 1
                continue
            f, g = features(cam, mask, depth[row])
            out["crops"].append(make_input(rgb[row], mask, size))
            out["feats"].append(f)
            out["y"].append(labels.encode(labels.object_labels(o)))
            out["pos"].append((o.x, o.y))
            out["geo"].append(g)
            out["obj"].append((row, o.index))
    arrays = {k: np.asarray(v) for k, v in out.items()}
    arrays["invisible"] = invisible
    return arrays


def _atomic_savez(path: Path, **arrays) -> None:
    with atomic_path(path, ".npz") as tmp:
        np.savez(tmp, **arrays)


def _read_split(split_dir: Path, limit, size: int, progress: bool) -> dict:
    from tqdm import tqdm
    records = read_records(split_dir / "scenes.jsonl", limit)
    kept, imgs, missing = [], [], 0
    for rec in tqdm(records, desc=f"read {split_dir.name}", unit="scene", disable=not progress):
        paths = image_paths(split_dir, int(rec.get("index", len(kept) + missing)))
        if not all(p.is_file() for p in paths.values()):
            missing += 1
            continue
        kept.append(rec)
        imgs.append(read_images(paths))
    if not kept:
        raise V2AError(f"no rendered scenes in {split_dir} (run: v2a render --data "
                       f"{split_dir.parent} --split {split_dir.name})")
    rgb, depth, seg = (np.stack(a) for a in zip(*imgs))
    ent = object_entries(kept, rgb, depth, seg, camera_for(split_dir), size)
    return dict(records=np.asarray([json.dumps(r) for r in kept]), rgb=rgb, depth=depth, seg=seg,
                missing=missing, **ent)


def load(data_dir, split: str, limit: int | None = None, size: int = CROP, progress: bool = True) -> Split:
    split_dir = Path(data_dir) / split
    if not split_dir.is_dir():
        raise V2AError(f"no split directory {split_dir}")
    rendered = len(list((split_dir / "images").glob("*_rgb.png")))
    cache = split_dir / f"vision_cache_n{limit if limit is not None else 'all'}_r{rendered}_c{size}.npz"
    jsonl = split_dir / "scenes.jsonl"
    newest = max(jsonl.stat().st_mtime if jsonl.is_file() else 0.0,
                 (split_dir / "images").stat().st_mtime if (split_dir / "images").is_dir() else 0.0)
    if cache.is_file() and cache.stat().st_mtime >= newest:
        with np.load(cache, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
    else:
        arrays = _read_split(split_dir, limit, size, progress)
        _atomic_savez(cache, **arrays)
    recs = [json.loads(str(s)) for s in arrays.pop("records")]
    return Split(recs, **{k: (int(v) if k in ("missing", "invisible") else v) for k, v in arrays.items()},
                 cam=camera_for(split_dir))
