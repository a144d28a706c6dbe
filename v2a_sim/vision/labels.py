"""Attribute vocabularies (from the catalogue) and the catalogue facts ``infer`` needs.

The attributes of the paper's Table 5: ``name`` (the SHOP-VRB category), size,
weight class, colour, material, movability and shape.  Each is a closed set read
from ``assets/catalogue.json`` (sorted, so class indices never depend on the
data), and each object's label is read through ``engine.scene.from_record``.
"""
from __future__ import annotations

from collections import Counter
from functools import lru_cache
from typing import NamedTuple

ATTRS = ("name", "size", "weight", "colour", "material", "movability", "shape")


class Vocab(NamedTuple):
    classes: dict  # attr -> tuple of class names

    def index(self, attr: str, value: str) -> int:
        return self.classes[attr].index(value)

    def sizes(self) -> dict:
        return {a: len(c) for a, c in self.classes.items()}


@lru_cache(maxsize=1)
def vocab() -> Vocab:
    from engine import catalogue
    vals = catalogue.load().attribute_values("category")
    return Vocab({a: vals[a] for a in ATTRS})


def object_labels(scene_obj) -> dict:
    """attr -> class name of one ``engine.scene.SceneObject``."""
    return {"name": scene_obj.category, "size": scene_obj.size, "weight": scene_obj.weight,
            "colour": scene_obj.colour, "material": scene_obj.material,
            "movability": scene_obj.movability, "shape": scene_obj.shape}


def encode(labels: dict) -> list:
    v = vocab()
    return [v.index(a, labels[a]) for a in ATTRS]


class Prototype(NamedTuple):
    display: str  # catalogue name ("baking tray")
    extents: tuple  # nominal extents (m, before scale), mean over training instances
    weight_g: float
    stackable: bool
    stack_base: bool
    pickupable: bool
    scale_of_size: dict  # size label -> scale factor seen for it


def _vote(values):
    return Counter(values).most_common(1)[0][0]


@lru_cache(maxsize=1)
def prototypes() -> dict:
    """category -> Prototype, from the training-split instances of the catalogue."""
    from engine import catalogue
    cat = catalogue.load()
    out = {}
    for c in vocab().classes["name"]:
        insts = [i for i in cat.instances.values() if i["category"] == c and i["split"] == "train"]
        insts = insts or [i for i in cat.instances.values() if i["category"] == c]
        ext = tuple(sum(i["extents"][k] for i in insts) / len(insts) for k in range(3))
        sizes = {}
        for i in insts:
            for v in i["variants"]:
                sizes.setdefault(v["size"], []).append(cat.scale(v["scale"]))
        out[c] = Prototype(insts[0]["name"], ext, sum(i["weight_g"] for i in insts) / len(insts),
                           _vote(i["stackable"] for i in insts), _vote(i["stack_base"] for i in insts),
                           _vote(i["pickupable"] for i in insts),
                           {s: _vote(v) for s, v in sizes.items()})
    return out


def scale_for(category: str, size: str) -> float:
    """Scale factor for an inferred (category, size): the catalogue's, else large."""
    from engine import catalogue
    cat = catalogue.load()
    return prototypes()[category].scale_of_size.get(size, cat.constants["scale_large"])
