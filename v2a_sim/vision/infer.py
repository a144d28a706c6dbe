"""Scene records from what the networks see (``v2a vision infer``).

Each detected object becomes a scene-record object of the dataset schema:
``file`` is the inferred category key (the twin then uses its procedural
mesh for that category; the engine reads the category from it), ``name`` the
catalogue's display name, the inferred size, colour, material, weight class,
movability and shape, ``3d_coords`` [x, y, 0] from the mask and depth, yaw 0
(orientation is not inferred), ``bbox`` and ``scale_factor`` from the
catalogue's training instances of that category and inferred size, and
``weight_gt``, ``stackable``, ``stack_base``, ``pickupable`` from the same
prototype.  Every record passes ``engine.scene.from_record``.

Object order: with ground truth (a dataset split), objects matched to a
ground-truth object come first in ground-truth index order and carry
``gt_index``; unmatched detections follow (``gt_index`` null).  Without
ground truth, objects are ordered left to right in the image.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from v2a_sim.files import atomic_write

from . import labels, segment


def object_record(det) -> dict:
    cat = det.attrs["name"]
    proto = labels.prototypes()[cat]
    scale = labels.scale_for(cat, det.attrs["size"])
    return {"file": cat, "name": proto.display, "category": cat, "shape": det.attrs["shape"],
            "size": det.attrs["size"], "material": det.attrs["material"], "colour": det.attrs["colour"],
            "3d_coords": [round(det.xy[0], 4), round(det.xy[1], 4), 0.0], "orientation": [1.0, 0.0, 0.0, 0.0],
            "bbox": [round(e * scale, 5) for e in proto.extents], "scale_factor": scale,
            "weight_gt": round(proto.weight_g, 1), "weight": det.attrs["weight"],
            "movability": det.attrs["movability"], "stackable": proto.stackable,
            "stack_base": proto.stack_base, "pickupable": proto.pickupable}


def _order(dets: list, gt_seg: np.ndarray | None, n_gt: int) -> list:
    """(det, gt_index or None) pairs in the documented order."""
    if gt_seg is None:
        return [(d, None) for d in sorted(dets, key=lambda d: np.nonzero(d.mask)[1].mean())]
    gts = {i: gt_seg == i for i in range(n_gt) if (gt_seg == i).any()}
    m = segment.match([d.mask for d in dets], gts)
    first = [(dets[p], g) for g, p in sorted(m.items())]
    used = set(m.values())
    return first + [(d, None) for k, d in enumerate(dets) if k not in used]


def scene_record(dets: list, base: dict | None = None, gt_seg=None) -> dict:
    from engine import scene as scene_mod
    base = base or {}
    n_gt = len(base.get("objects", []))
    objs = []
    for det, g in _order(dets, gt_seg, n_gt):
        o = object_record(det)
        o["gt_index"] = g
        objs.append(o)
    rec = {"index": base.get("index", 0), "split": base.get("split", ""),
           "image_filename": base.get("image_filename", ""), "inferred": True, "objects": objs}
    if objs:
        rec["relationships"] = scene_mod.from_record(rec).relationships()
    else:
        rec["relationships"] = {r: [] for r in scene_mod.RELATIONS}
    return rec


def write_jsonl(path, records: list) -> None:
    Path(path).parent.mkdir(parents=True, exist_ok=True)  # an inferred split's folder (DIR/<split>/scenes.jsonl)
    atomic_write(path, "".join(json.dumps(r) + "\n" for r in records))
