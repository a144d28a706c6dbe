"""Scenes: our scene records and SHOP-VRB / MuBlE scene files, read unchanged.

Frame (spec section 1): robot base at the origin, x away from the robot
across the table, z up, table top at z = 0. The scene camera faces the robot,
so ``front`` is +x, ``behind`` -x, ``left`` -y and ``right`` +y.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, fields
from functools import lru_cache
from pathlib import Path

from . import catalogue as cat_mod
from .catalogue import Affordances
from .errors import CatalogueError, SceneError

RELATIONS = ("left", "right", "front", "behind")
# Unit vectors of each relation in the table plane (x, y).
DIRECTIONS = {"left": (0.0, -1.0), "right": (0.0, 1.0), "front": (1.0, 0.0), "behind": (-1.0, 0.0)}


@dataclass(frozen=True)
class SceneObject:
    index: int
    file: str
    category: str
    name: str
    shape: str
    size: str
    colour: str
    material: str
    movability: str
    weight: str
    weight_gt: float
    x: float
    y: float
    z: float
    yaw: float
    bbox: tuple
    scale_factor: float
    stackable: bool
    stack_base: bool
    pickupable: bool
    aff: Affordances


@dataclass(frozen=True)
class Scene:
    objects: tuple
    name: str = ""
    raw: dict | None = None  # the record as read, kept so it is written back unchanged

    def __len__(self) -> int:
        return len(self.objects)

    def relate(self, i: int, relation: str) -> tuple:
        """Indices j that stand ``relation`` of object i (CLEVR convention)."""
        dx, dy = DIRECTIONS[relation]
        a = self.objects[i]
        return tuple(o.index for o in self.objects
                     if o.index != i and (o.x - a.x) * dx + (o.y - a.y) * dy > 0.0)

    def relationships(self) -> dict:
        return {r: [list(self.relate(i, r)) for i in range(len(self))] for r in RELATIONS}


def _category(catalogue, file: str, name: str) -> str:
    if file in catalogue.instances:
        return catalogue.instances[file]["category"]
    key = name.replace(" ", "_")
    if key in catalogue.categories:
        return key
    raise SceneError(f"object {file!r} ({name!r}) is of no known SHOP-VRB category")


@lru_cache(maxsize=4096)
def _stem(path: str) -> str:
    return os.path.splitext(os.path.basename(path))[0]


def _yaw(q) -> float:
    w, _, _, z = (float(v) for v in q)
    return 2.0 * math.atan2(z, w)


def _object(catalogue, i: int, d: dict) -> SceneObject:
    if not isinstance(d, dict):
        raise SceneError(f"object {i} is not a JSON object")
    file = _stem(str(d.get("file", d.get("shape_file", "")))) or str(d.get("name", "")).replace(" ", "_")
    inst = catalogue.instances.get(file, {})
    name = str(d.get("name", inst.get("name", "")))
    category = _category(catalogue, file, name)
    try:
        x, y, z = (float(v) for v in d["3d_coords"])
    except (KeyError, TypeError, ValueError):
        raise SceneError(f"object {i} ({file}) needs '3d_coords' as [x, y, z]") from None
    q = d.get("orientation", [1.0, 0.0, 0.0, 0.0])
    size = str(d.get("size", "medium-sized"))
    scale = float(d.get("scale_factor", catalogue.constants["scale_large"]))
    ext = inst.get("extents")
    bbox = d.get("bbox") or ([e * scale for e in ext] if ext else None)
    if not bbox or len(bbox) != 3:
        raise SceneError(f"object {i} ({file}) needs 'bbox' as three extents in metres")
    material = str(d.get("material", ""))
    colour = str(d.get("colour", d.get("color", "")))
    movability = str(d.get("movability", inst.get("movability", "portable")))
    stackable = bool(d.get("stackable", inst.get("stackable", False)))
    stack_base = bool(d.get("stack_base", inst.get("stack_base", False)))
    weight_gt = float(d.get("weight_gt", inst.get("weight_g", 100.0)))
    shape = str(d.get("shape", inst.get("shape", "")))
    try:
        box = tuple(float(v) for v in bbox)
        aff = _derive(catalogue, category, shape, material, colour, box,
                      movability, stackable, stack_base, weight_gt, scale, inst.get("opening_fraction"))
    except CatalogueError as exc:
        raise SceneError(f"object {i} ({file}): {exc}") from None
    return _scene_object(i, file, category, name, shape, size, colour, material, movability,
                         str(d.get("weight", inst.get("weight_class", ""))), weight_gt, x, y, z,
                         _yaw(q), box, scale, stackable, stack_base,
                         bool(d.get("pickupable", inst.get("pickupable", True))), aff)


_FIELDS = tuple(f.name for f in fields(SceneObject))


def _scene_object(*values) -> SceneObject:
    """SceneObject(*values) without the frozen dataclass's one object.__setattr__ per
    field (half the cost of reading an object): the same instance dict, filled at once."""
    o = object.__new__(SceneObject)
    o.__dict__.update(zip(_FIELDS, values))
    return o


@lru_cache(maxsize=8192)
def _derive(catalogue, category, shape, material, colour, bbox, movability, stackable, stack_base,
            weight_gt, scale, opening_fraction=None) -> Affordances:
    """catalogue.derive, memoised: a dataset repeats the same object variants many times."""
    return cat_mod.derive(catalogue, category=category, shape=shape, material=material,
                          colour=colour, extents=bbox, movability=movability, stackable=stackable,
                          stack_base=stack_base, weight_g=weight_gt, scale=scale,
                          opening_fraction=opening_fraction)


def from_record(record, catalogue=None) -> Scene:
    """Build a scene from a record: ``{"objects": [...]}`` or a bare list of objects."""
    catalogue = catalogue or cat_mod.load()
    objs = record.get("objects") if isinstance(record, dict) else record
    if not isinstance(objs, list) or not objs:
        raise SceneError("a scene needs a non-empty 'objects' list")
    name = str(record.get("image_filename", record.get("name", ""))) if isinstance(record, dict) else ""
    return Scene(tuple(_object(catalogue, i, d) for i, d in enumerate(objs)), name,
                 record if isinstance(record, dict) else {"objects": objs})


def load(path) -> Scene:
    """Read one scene JSON file; SceneError with one line when it cannot."""
    try:
        record = json.loads(Path(path).read_text())
    except OSError as exc:
        raise SceneError(f"cannot read scene {path}: {exc.strerror or exc}") from None
    except ValueError as exc:
        raise SceneError(f"scene {path} is not JSON: {exc}") from None
    return from_record(record)
