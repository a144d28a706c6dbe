"""Random scene records for engine tests and benchmarks (pure Python).

A deliberately small sampler: the dataset generator (v2a_sim.dataset) has
the full one; this one only needs valid, non-overlapping scenes with some
close neighbours (``tight``), fast and seeded. Object variants come from the
twin's sampler, which imports nothing heavy.
"""
from __future__ import annotations

import math
import random

from v2a_sim.sim.sampler import variant_object

from engine import catalogue, geometry

X, Y = (0.28, 0.68), (-0.32, 0.32)


def random_scene(rng: random.Random, n: int | None = None, keys=None, tight: bool = False) -> dict:
    """A scene record of n objects placed without overlap; tight packs them closer."""
    cat = catalogue.load()
    keys = keys or sorted(k for k, v in cat.instances.items() if v["split"] == "train")
    n = n or rng.randint(3, 6)
    objs, polys = [], []
    while len(objs) < n:
        o = variant_object(rng, rng.choice(keys))
        for _ in range(200):
            x, y = rng.uniform(*X), rng.uniform(*Y)
            yaw = rng.uniform(-math.pi, math.pi)
            p = geometry.rect(x, y, yaw, o["bbox"][0], o["bbox"][1])
            gaps = [geometry.gap(p, q) for q in polys]
            if all(g > 0.005 for g in gaps) and (not tight or not polys or min(gaps) < 0.06):
                break
        else:
            continue
        o["3d_coords"] = [round(x, 5), round(y, 5), 0.0]
        o["orientation"] = [round(math.cos(yaw / 2), 6), 0.0, 0.0, round(math.sin(yaw / 2), 6)]
        objs.append(o)
        polys.append(p)
    return {"objects": objs}
