"""Per-object attribute vectors from a scene record (the pluggable scene input).

A *scene source* is a function ``record -> list[list[float]]`` (one vector per
object, file order). ``SOURCES`` is the registry; ``"gt"`` reads the record's
ground-truth attributes. Inferred scene records (the vision issue) have the
same schema, so the same encoder turns them into vectors: pass the inferred
records in place of the ground-truth ones (``models.data.load(...,
scenes_from=...)``), or register another source here.

The value lists come from the catalogue once and are stored in the
checkpoint (``Featurizer.to_dict``), so a model reads a scene the same way
after the catalogue grows. Unknown values encode as all-zero one-hots.
"""
from __future__ import annotations

import math

from engine import catalogue as cat_mod

CATEGORICAL = ("name", "shape", "size", "material", "colour", "weight", "movability")
FLAGS = ("stackable", "stack_base", "pickupable")
X0, X1, Y0, Y1 = 0.20, 0.75, -0.40, 0.40  # the workspace (catalogue constants)


def catalogue_values() -> dict:
    """attribute -> sorted list of values the catalogue can produce."""
    vals = cat_mod.load().attribute_values("name")
    return {a: list(vals[a]) for a in CATEGORICAL}


class Featurizer:
    """One-hots of the SHOP-VRB attributes, three affordance flags, position, yaw, extents."""

    def __init__(self, values: dict | None = None):
        self.values = {a: list(v) for a, v in (values or catalogue_values()).items()}
        self.index = {a: {v: i for i, v in enumerate(vs)} for a, vs in self.values.items()}
        self.dim = sum(len(v) for v in self.values.values()) + len(FLAGS) + 3 + 2 + 3

    def to_dict(self) -> dict:
        return {"values": self.values}

    @classmethod
    def from_dict(cls, d: dict) -> Featurizer:
        return cls(d["values"])

    def object_vector(self, o: dict) -> list:
        out = []
        for a in CATEGORICAL:
            one = [0.0] * len(self.values[a])
            k = self.index[a].get(str(o.get(a, o.get("color") if a == "colour" else None)))
            if k is not None:
                one[k] = 1.0
            out += one
        out += [1.0 if o.get(f) else 0.0 for f in FLAGS]
        x, y, z = (float(v) for v in o.get("3d_coords", (0.0, 0.0, 0.0)))
        out += [(x - X0) / (X1 - X0) * 2 - 1, (y - Y0) / (Y1 - Y0) * 2 - 1, z * 10]
        w, _, _, qz = (float(v) for v in o.get("orientation", (1.0, 0.0, 0.0, 0.0)))
        yaw = 2.0 * math.atan2(qz, w)
        out += [math.cos(2 * yaw), math.sin(2 * yaw)]  # footprints are symmetric under 180 degrees
        out += [float(e) * 5 for e in (o.get("bbox") or (0.0, 0.0, 0.0))[:3]]
        return out

    def __call__(self, record: dict) -> list:
        return [self.object_vector(o) for o in record["objects"]]


def ground_truth(featurizer: Featurizer):
    """The ``gt`` source: the record's own attributes."""
    return featurizer


SOURCES = {"gt": ground_truth}
