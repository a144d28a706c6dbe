"""A small seeded sampler of non-overlapping scene records (for tests and benchmarks).

Not the dataset generator: it only places 3-6 catalogue objects with random
variants and yaw inside x 0.25..0.70, y -0.35..0.35, at least ``gap`` metres
apart (footprint rectangles), so the twin can be checked on many layouts.
"""
from __future__ import annotations

import math
import random


def variant_object(rng: random.Random, key: str) -> dict:
    from engine import catalogue
    cat = catalogue.load()
    inst = cat.instances[key]
    v = rng.choice(inst["variants"])
    colour = rng.choice(sorted(cat.palette)) if v["colour"] == "palette" else v["colour"]
    scale = cat.scale(v["scale"])
    return {"file": key, "name": inst["name"], "shape": inst["shape"], "size": v["size"],
            "material": v["material"], "colour": colour, "scale_factor": scale,
            "bbox": [round(e * scale, 5) for e in inst["extents"]], "weight_gt": inst["weight_g"],
            "weight": inst["weight_class"], "movability": inst["movability"],
            "stackable": inst["stackable"], "stack_base": inst["stack_base"],
            "pickupable": inst["pickupable"]}


def random_scene(rng: random.Random, n: int | None = None, keys=None, gap: float = 0.01,
                 x=(0.25, 0.70), y=(-0.35, 0.35)) -> dict:
    """A scene record of n objects (3..6 when None) placed without overlap."""
    from engine import catalogue, geometry
    keys = sorted(keys or catalogue.load().instances)
    n = n or rng.randint(3, 6)
    objs, polys = [], []
    for _ in range(50 * n):
        if len(objs) == n:
            break
        o = variant_object(rng, rng.choice(keys))
        for _ in range(100):
            px, py, yaw = rng.uniform(*x), rng.uniform(*y), rng.uniform(-math.pi, math.pi)
            p = geometry.rect(px, py, yaw, o["bbox"][0], o["bbox"][1])
            if all(geometry.gap(p, q) > gap for q in polys):
                o["3d_coords"] = [round(px, 5), round(py, 5), 0.0]
                o["orientation"] = [round(math.cos(yaw / 2), 6), 0.0, 0.0, round(math.sin(yaw / 2), 6)]
                objs.append(o)
                polys.append(p)
                break
    return {"objects": objs}
