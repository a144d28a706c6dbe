"""Scene sampler: 3-6 catalogue objects on the table, no overlap, random yaw.

Every scene is drawn from its own RNG, seeded from (seed, split, index,
attempt), so a scene never depends on which worker made it. Splits train, val
and test draw from the catalogue instances with ``split == "train"``; the
benchmark split only from those with ``split == "benchmark"``.

Placement (docs/dataset.md): object footprints (oriented rectangles, the
scaled ``bbox``) lie fully inside the table area TABLE_X x TABLE_Y. In an
ordinary scene every pair of footprints is at least SPREAD_GAP_M apart, more
than the gripper clearance, so no lowering needs ``avoid``; in a *close*
scene (a controlled share) one focus object gets one or two neighbours at a
gap under the clearance, so ``avoid`` matters when it is a target.
"""
from __future__ import annotations

import hashlib
import math
import random
from functools import cache
from typing import NamedTuple

from engine import catalogue as cat_mod
from engine import geometry as geo

TABLE_X = (0.25, 0.70)
TABLE_Y = (-0.35, 0.35)
SPREAD_GAP_M = 0.045
CLOSE_GAP_M = (0.006, 0.034)
PLACE_TRIES = 300
SPLIT_POOL = {"train": "train", "val": "train", "test": "train", "benchmark": "benchmark"}


class Sampled(NamedTuple):
    record: dict  # the scene record as written to scenes.jsonl
    close_pairs: tuple  # (i, j) pairs whose footprint gap is under the clearance


def rng_for(seed: int, split: str, index: int, attempt: int = 0, salt: str = "scene") -> random.Random:
    digest = hashlib.sha256(f"v2a:{salt}:{seed}:{split}:{index}:{attempt}".encode()).digest()
    return random.Random(int.from_bytes(digest[:8], "big"))


@cache
def _pool(split: str) -> dict:
    return pool(split)


def pool(split: str, catalogue=None) -> dict:
    """category -> sorted instance keys usable in this split."""
    cat = catalogue or cat_mod.load()
    want = SPLIT_POOL[split]
    out: dict = {}
    for key in sorted(cat.instances):
        inst = cat.instances[key]
        if inst["split"] == want:
            out.setdefault(inst["category"], []).append(key)
    return out


def make_object(cat, key: str, variant: dict, rng: random.Random, x: float, y: float, yaw: float) -> dict:
    """One scene object record (SHOP-VRB / MuBlE field names)."""
    inst = cat.instances[key]
    scale = cat.scale(variant["scale"])
    colour = variant["colour"]
    if colour == "palette":
        colour = rng.choice(sorted(cat.palette))
    return {
        "file": key, "name": inst["name"], "category": inst["category"], "shape": inst["shape"],
        "size": variant["size"], "material": variant["material"], "colour": colour,
        "3d_coords": [round(x, 4), round(y, 4), 0.0],
        "orientation": [round(math.cos(yaw / 2.0), 6), 0.0, 0.0, round(math.sin(yaw / 2.0), 6)],
        "bbox": [round(e * scale, 5) for e in inst["extents"]], "scale_factor": scale,
        "weight_gt": inst["weight_g"], "weight": inst["weight_class"], "movability": inst["movability"],
        "stackable": inst["stackable"], "stack_base": inst["stack_base"], "pickupable": inst["pickupable"],
    }


def footprint(obj: dict) -> tuple:
    x, y, _ = obj["3d_coords"]
    w, _, _, z = obj["orientation"]
    return geo.rect(x, y, 2.0 * math.atan2(z, w), obj["bbox"][0], obj["bbox"][1])


def on_table(poly) -> bool:
    return all(TABLE_X[0] <= px <= TABLE_X[1] and TABLE_Y[0] <= py <= TABLE_Y[1] for px, py in poly)


def close_pairs(objects, clearance: float) -> tuple:
    polys = [footprint(o) for o in objects]
    return tuple((i, j) for i in range(len(polys)) for j in range(i + 1, len(polys))
                 if geo.gap(polys[i], polys[j]) < clearance)


def choose_objects(cat, split: str, rng: random.Random, n: int, seeds=()) -> list:
    """(instance key, variant) for n objects: the seeds first, the rest uniform over categories."""
    p = pool(split, cat)
    chosen = list(seeds)[:n]
    cats = sorted(p)
    while len(chosen) < n:
        key = rng.choice(p[rng.choice(cats)])
        chosen.append((key, rng.choice(cat.instances[key]["variants"])))
    return chosen


def namesake(split: str, key: str, rng: random.Random, catalogue=None) -> tuple:
    """(key, variant) of a random object of the same category as instance ``key``."""
    cat = catalogue or cat_mod.load()
    other = rng.choice((pool(split, cat) if catalogue else _pool(split))[cat.instances[key]["category"]])
    return other, rng.choice(cat.instances[other]["variants"])


def _circle(poly) -> tuple:
    cx = sum(p[0] for p in poly) / len(poly)
    cy = sum(p[1] for p in poly) / len(poly)
    return cx, cy, max(math.hypot(p[0] - cx, p[1] - cy) for p in poly)


def _apart(a, b, min_gap: float) -> bool:
    """Footprint gap at least min_gap (bounding circles first, the exact gap when they meet)."""
    (ax, ay, ar), (bx, by, br) = _circle(a), _circle(b)
    if math.hypot(ax - bx, ay - by) >= ar + br + min_gap:
        return True
    return geo.gap(a, b) >= min_gap


def _free(poly, placed, min_gap: float) -> bool:
    return on_table(poly) and all(_apart(poly, q, min_gap) for q in placed)


def _rect(cat, key: str, variant: dict, x: float, y: float, yaw: float) -> tuple:
    ex, ey, _ = cat.instances[key]["extents"]
    k = cat.scale(variant["scale"])
    return geo.rect(x, y, yaw, round(ex * k, 5), round(ey * k, 5))


def _random_spot(cat, key, variant, rng, placed, min_gap):
    for _ in range(PLACE_TRIES):
        yaw = rng.uniform(0.0, 2.0 * math.pi)
        x, y = rng.uniform(*TABLE_X), rng.uniform(*TABLE_Y)
        if _free(_rect(cat, key, variant, x, y, yaw), placed, min_gap):
            obj = make_object(cat, key, variant, rng, x, y, yaw)
            poly = footprint(obj)
            if on_table(poly):
                return obj, poly
    return None


def _close_spot(cat, key, variant, rng, focus_poly, focus_xy, placed, clearance):
    """A spot whose gap to the focus footprint is in CLOSE_GAP_M and clear of the others."""
    fx, fy = focus_xy[0], focus_xy[1]
    for _ in range(PLACE_TRIES // 3):
        yaw, ang = rng.uniform(0.0, 2.0 * math.pi), rng.uniform(0.0, 2.0 * math.pi)
        want = rng.uniform(*CLOSE_GAP_M)
        c, s = math.cos(ang), math.sin(ang)
        lo, hi = 0.0, 0.6
        for _ in range(18):  # bisection on the centre distance along the ray
            mid = (lo + hi) / 2.0
            g = geo.gap(_rect(cat, key, variant, fx + mid * c, fy + mid * s, yaw), focus_poly)
            lo, hi = (mid, hi) if g < want else (lo, mid)
        if not on_table(_rect(cat, key, variant, fx + hi * c, fy + hi * s, yaw)):
            continue
        obj = make_object(cat, key, variant, rng, fx + hi * c, fy + hi * s, yaw)
        poly = footprint(obj)
        g = geo.gap(poly, focus_poly)
        others = [q for q in placed if q is not focus_poly]
        if 0.0 < g < clearance and on_table(poly) and all(geo.gap(poly, q) >= 0.005 for q in others):
            return obj, poly
    return None


def place(cat, chosen, rng: random.Random, close: bool) -> list | None:
    """Object records for the chosen (key, variant) list, or None when they do not fit."""
    clearance = cat.constants["gripper_clearance_m"]
    objs, polys = [], []
    n_close = (1 + (rng.random() < 0.4)) if close else 0
    for k, (key, variant) in enumerate(chosen):
        if 1 <= k <= n_close:
            spot = _close_spot(cat, key, variant, rng, polys[0], objs[0]["3d_coords"], polys, clearance)
        else:
            spot = _random_spot(cat, key, variant, rng, polys, SPREAD_GAP_M)
        if spot is None:
            return None
        objs.append(spot[0])
        polys.append(spot[1])
    return objs


def sample(seed: int, split: str, index: int, close: bool, seeds=(), catalogue=None,
           first_attempt: int = 0, max_attempts: int = 50) -> Sampled:
    """The scene record of one (split, index); the object order is shuffled after placing."""
    cat = catalogue or cat_mod.load()
    for attempt in range(max_attempts):
        rng = rng_for(seed, split, index, first_attempt + attempt)
        n = rng.randint(3, 6)
        chosen = choose_objects(cat, split, rng, n, seeds if attempt < max_attempts // 2 else ())
        objs = place(cat, chosen, rng, close)
        if objs is None:
            continue
        order = list(range(len(objs)))
        rng.shuffle(order)
        objs = [objs[i] for i in order]
        record = {"index": index, "split": split, "image_filename": f"{split}_{index:06d}.png",
                  "objects": objs}
        return Sampled(record, close_pairs(objs, cat.constants["gripper_clearance_m"]))
    raise RuntimeError(f"could not place a scene for {split} {index}")  # never seen in practice
