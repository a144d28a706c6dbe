"""Scenes: our scene records and SHOP-VRB / MuBlE scene files, read unchanged.

Frame (spec section 1): robot base at the origin, x away from the robot
across the table, z up, table top at z = 0. The scene camera faces the robot,
so ``front`` is +x, ``behind`` -x, ``left`` -y and ``right`` +y.
"""
from __future__ import annotations

import dataclasses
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
    rels: dict | None = None  # a SHOP-VRB / MuBlE file's own ``relationships`` (relation -> tuples)

    def __len__(self) -> int:
        return len(self.objects)

    def relate(self, i: int, relation: str) -> tuple:
        """Indices j that stand ``relation`` of object i (CLEVR convention).

        A generator's file brings its own relationships (computed from its camera's
        directions); they are honoured as written. Otherwise they follow from the frame."""
        if self.rels is not None:
            return self.rels[relation][i]
        dx, dy = DIRECTIONS[relation]
        a = self.objects[i]
        return tuple(o.index for o in self.objects
                     if o.index != i and (o.x - a.x) * dx + (o.y - a.y) * dy > 0.0)

    def relationships(self) -> dict:
        return {r: [list(self.relate(i, r)) for i in range(len(self))] for r in RELATIONS}


# Physical ranges every scene is checked against before anything is built from it (docs/dataset.md,
# "Scene formats and validation"). The table top is x -0.15..1.05, y -0.6..0.6 (v2a_sim.sim.scene).
TABLE_X = (-0.15, 1.05)
TABLE_Y = (-0.6, 0.6)
HEIGHT_Z = (-0.05, 1.0)  # an object's bottom centre: on the table, or held at most a metre above it
EXTENT_M = (0.001, 1.0)  # every bbox extent: a millimetre to a metre
SCALE = (0.01, 10.0)
WEIGHT_G = (0.01, 100_000.0)  # grams: 10 mg to 100 kg
MAX_OBJECTS = 10  # the models' object slots (models.vocab.Vocab.max_objects) and the twin's labels
TEXT_MAX = 200  # longest string field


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
    w, _, _, z = q
    return 2.0 * math.atan2(z, w)


_isfinite = math.isfinite


def _bad(where: str, key: str, why: str) -> SceneError:
    return SceneError(f"{where} field {key!r} {why}")


def _number(v, where: str, key: str, lo: float | None = None, hi: float | None = None) -> float:
    """A finite JSON number (not a boolean), optionally within [lo, hi]."""
    t = type(v)
    if t is not float and t is not int:
        raise _bad(where, key, f"must be a number, not {_kind(v)}")
    if t is int and not -10**15 < v < 10**15:
        raise _bad(where, key, "is out of range")
    v = float(v)
    if not _isfinite(v):
        raise _bad(where, key, f"must be finite, not {v}")
    if lo is not None and not lo <= v <= hi:
        raise _bad(where, key, f"is {v:g}, outside {lo:g}..{hi:g}")
    return v


def _vector(v, where: str, key: str, n: int) -> tuple:
    if type(v) is list and len(v) == n:
        for e in v:  # the common case: numbers, finite and not absurd (NaN fails the comparison)
            if (type(e) is not float and type(e) is not int) or not -1e15 < e < 1e15:
                break
        else:
            return tuple(map(float, v))
    if type(v) not in (list, tuple) or len(v) != n:
        raise _bad(where, key, f"must be a list of {n} numbers, not {_kind(v)}")
    return tuple(_number(e, where, key) for e in v)


def _text(d: dict, key: str, default, where: str) -> str:
    v = d.get(key)
    if v is None:
        return default
    if type(v) is not str:
        raise _bad(where, key, f"must be a string, not {_kind(v)}")
    if len(v) > TEXT_MAX:
        raise _bad(where, key, f"is longer than {TEXT_MAX} characters")
    return v


_TEXT_KEYS = ("file", "shape_file", "name", "size", "material", "colour", "color", "movability", "shape", "weight")


def _get(d: dict, key: str, default):
    v = d.get(key)
    return default if v is None else v


def _flag(d: dict, key: str, default: bool, where: str) -> bool:
    v = d.get(key)
    if v is None:
        return bool(default)
    if type(v) is not bool:
        raise _bad(where, key, f"must be true or false, not {_kind(v)}")
    return v


def _kind(v) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "a boolean"
    if isinstance(v, (int, float)):
        return f"the number {v!r}" if len(repr(v)) <= 24 else "a number"
    if isinstance(v, str):
        return f"the string {v[:24]!r}"
    if isinstance(v, (list, tuple)):
        return f"a list of {len(v)}"
    return type(v).__name__ if not isinstance(v, dict) else "an object"


def _bbox(v, where: str) -> tuple:
    """Extents in metres: MuBlE's ``{"x": .., "y": .., "z": ..}`` or a list of three."""
    if type(v) is dict:
        missing = [k for k in ("x", "y", "z") if k not in v]
        if missing:
            raise _bad(where, "bbox", f"lacks {', '.join(missing)} (it is {{\"x\": .., \"y\": .., \"z\": ..}})")
        v = [v["x"], v["y"], v["z"]]
    lo, hi = EXTENT_M
    if type(v) is list and len(v) == 3:
        for e in v:
            if (type(e) is not float and type(e) is not int) or not lo <= e <= hi:
                break
        else:
            return tuple(map(float, v))
    if type(v) not in (list, tuple) or len(v) != 3:
        raise _bad(where, "bbox", f"must be three extents in metres, not {_kind(v)}")
    return tuple(_number(e, where, "bbox", lo, hi) for e in v)


def _object(catalogue, i: int, d: dict, generator: bool = False, where: str = "") -> SceneObject:
    """One object record, validated. ``generator``: the record comes from SHOP-VRB's or MuBlE's
    writer, whose ``weight_gt`` is the weight at the object's scale already."""
    where = f"{where}object {i}"
    if type(d) is not dict:
        raise SceneError(f"{where} is not a JSON object ({_kind(d)})")
    for key in _TEXT_KEYS:
        v = d.get(key)
        if v is not None and (type(v) is not str or len(v) > TEXT_MAX):
            _text(d, key, None, where)  # raises, naming the field
    raw_file = d.get("file", d.get("shape_file"))
    name_v = d.get("name")
    file = (_stem(raw_file) if raw_file else "") or (name_v or "").replace(" ", "_")
    inst = catalogue.instances.get(file, {})
    name = name_v if name_v is not None else inst.get("name", "")
    try:
        category = _category(catalogue, file, name)
    except SceneError as exc:
        raise SceneError(f"{where}: {exc}") from None
    if "3d_coords" not in d:
        raise SceneError(f"{where} ({file}) needs '3d_coords' as [x, y, z]")
    x, y, z = _vector(d["3d_coords"], where, "3d_coords", 3)
    if not (TABLE_X[0] <= x <= TABLE_X[1] and TABLE_Y[0] <= y <= TABLE_Y[1] and HEIGHT_Z[0] <= z <= HEIGHT_Z[1]):
        raise _bad(where, "3d_coords", f"({x:g}, {y:g}, {z:g}) is off the table (x {TABLE_X[0]}..{TABLE_X[1]}, "
                                       f"y {TABLE_Y[0]}..{TABLE_Y[1]}, z {HEIGHT_Z[0]}..{HEIGHT_Z[1]} m)")
    q = d.get("orientation")
    if q is None:
        rot = d.get("rotation")  # SHOP-VRB: a yaw in degrees only
        yaw = math.radians(_number(rot, where, "rotation", -1e4, 1e4)) if rot is not None else 0.0
    else:
        q = _vector(q, where, "orientation", 4)
        if abs(q[0]) + abs(q[3]) < 1e-9:
            raise _bad(where, "orientation", "has no yaw (w and z are both zero)")
        yaw = _yaw(q)
    size = _get(d, "size", "medium-sized")
    s = d.get("scale_factor")
    scale = catalogue.constants["scale_large"] if s is None else _number(s, where, "scale_factor", *SCALE)
    ext = inst.get("extents")
    if d.get("bbox") is not None:
        box = _bbox(d["bbox"], where)
    elif ext:
        box = tuple(e * scale for e in ext)
    else:
        raise SceneError(f"{where} ({file}) needs 'bbox' as three extents in metres")
    material = _get(d, "material", "")
    colour = _get(d, "colour", None)
    if colour is None:
        colour = _get(d, "color", "")
    movability = _get(d, "movability", inst.get("movability", "portable"))
    stackable = _flag(d, "stackable", inst.get("stackable", False), where)
    stack_base = _flag(d, "stack_base", inst.get("stack_base", False), where)
    pickupable = _flag(d, "pickupable", inst.get("pickupable", True), where)
    w = d.get("weight_gt")
    weight_gt = float(inst.get("weight_g", 100.0)) if w is None else _number(w, where, "weight_gt", *WEIGHT_G)
    k = catalogue.constants
    # The catalogue's weight is at full scale and derive() scales it; a generator's weight_gt is
    # already at the object's scale (MuBlE writes weight_gt_mean * scale_factor), so undo that.
    nominal = weight_gt / (scale / k["scale_large"]) ** k["mass_scaling_exponent"] \
        if generator and w is not None else weight_gt
    shape = _get(d, "shape", inst.get("shape", ""))
    weight = _get(d, "weight", inst.get("weight_class", ""))
    try:
        aff = _derive(catalogue, category, shape, material, colour, box,
                      movability, stackable, stack_base, nominal, scale, inst.get("opening_fraction"), pickupable)
    except CatalogueError as exc:
        raise SceneError(f"{where} ({file}): {exc}") from None
    return _scene_object(i, file, category, name, shape, size, colour, material, movability,
                         weight, weight_gt, x, y, z, yaw, box, scale, stackable, stack_base, pickupable, aff)


_FIELDS = tuple(f.name for f in fields(SceneObject))


def _scene_object(*values) -> SceneObject:
    """SceneObject(*values) without the frozen dataclass's one object.__setattr__ per
    field (half the cost of reading an object): the same instance dict, filled at once."""
    o = object.__new__(SceneObject)
    o.__dict__.update(zip(_FIELDS, values))
    return o


@lru_cache(maxsize=8192)
def _derive(catalogue, category, shape, material, colour, bbox, movability, stackable, stack_base,
            weight_gt, scale, opening_fraction=None, pickupable=True) -> Affordances:
    """catalogue.derive, memoised: a dataset repeats the same object variants many times.

    ``pickupable`` false (SHOP-VRB / MuBlE: the fingers cannot pick it up) leaves only suction:
    such an object is liftable only when its grip is ``attach``.
    """
    aff = cat_mod.derive(catalogue, category=category, shape=shape, material=material,
                         colour=colour, extents=bbox, movability=movability, stackable=stackable,
                         stack_base=stack_base, weight_g=weight_gt, scale=scale,
                         opening_fraction=opening_fraction)
    if not pickupable and aff.liftable and aff.grip != "attach":
        aff = dataclasses.replace(aff, liftable=False)
    return aff


def _relationships(rels, n: int, where: str):
    """A generator's ``relationships``: for each of the four relations, n lists of indices."""
    if type(rels) is not dict:
        raise SceneError(f"{where}field 'relationships' must be an object, not {_kind(rels)}")
    out = {}
    for r in RELATIONS:
        rows = rels.get(r)
        if type(rows) is not list or len(rows) != n:
            raise SceneError(f"{where}field 'relationships' needs {r!r} as {n} lists of object indices")
        fixed = []
        for i, row in enumerate(rows):
            if type(row) is not list or not all(type(j) is int and 0 <= j < n and j != i for j in row):
                raise SceneError(f"{where}field 'relationships' {r!r} row {i} must list other objects' "
                                 f"indices 0..{n - 1}")
            fixed.append(tuple(sorted(set(row))))
        out[r] = tuple(fixed)
    return out


def _instance_for(catalogue, d: dict, where: str) -> tuple:
    """(instance key, scale) of a SHOP-VRB object, which names no file: the catalogue instance of
    its category with its shape, and a variant of its material and size (else the closest)."""
    name = d.get("name")
    if type(name) is not str:
        raise _bad(where, "name", f"must be a SHOP-VRB object name, not {_kind(name)}")
    category = _category(catalogue, "", name[:TEXT_MAX])
    best = None
    for key, inst in catalogue.instances.items():
        if inst["category"] != category:
            continue
        for v in inst["variants"]:
            score = (inst["shape"] == d.get("shape")) * 4 + (v["material"] == d.get("material")) * 2 \
                + (v["size"] == d.get("size"))
            if best is None or score > best[0]:
                best = (score, key, catalogue.scale(v["scale"]))
    return best[1], best[2]


def _unit(v, where: str) -> tuple:
    x, y, _ = _vector(v, where, "directions", 3)
    n = math.hypot(x, y)
    if n < 1e-6:
        raise _bad(where, "directions", "must lie in the table plane")
    return x / n, y / n


def _shop_vrb_layout(catalogue, record: dict, where: str) -> list:
    """SHOP-VRB's writer scatters objects over a 7 m ground (x, y in -3.5..3.5, Blender units);
    the twin has a table. Objects keep their order along the file's camera ``front`` and ``right``
    directions (so every front / behind / left / right relation holds as written), are spread
    over x 0.25..0.70 by their front rank, and placed left to right as close as their footprints
    allow; the table must hold them, else a SceneError (docs/dataset.md)."""
    dirs = record.get("directions")
    if type(dirs) is not dict or "front" not in dirs or "right" not in dirs:
        raise SceneError(f"{where}field 'directions' needs 'front' and 'right' (SHOP-VRB's camera directions)")
    fx, fy = _unit(dirs["front"], f"{where}scene")
    rx, ry = _unit(dirs["right"], f"{where}scene")
    objs = []
    for i, d in enumerate(record["objects"]):
        w = f"{where}object {i}"
        if type(d) is not dict:
            raise SceneError(f"{w} is not a JSON object ({_kind(d)})")
        if "3d_coords" not in d:
            raise SceneError(f"{w} needs '3d_coords' as [x, y, z]")
        px, py, _ = _vector(d["3d_coords"], w, "3d_coords", 3)
        key, scale = _instance_for(catalogue, d, w)
        ext = catalogue.instances[key]["extents"]
        rot = d.get("rotation")
        yaw = math.radians(_number(rot, w, "rotation", -1e4, 1e4)) if rot is not None else 0.0
        yaw -= math.atan2(fy, fx)  # the file's yaw is in its world frame; ours has front along +x
        o = {k: v for k, v in d.items() if k not in ("3d_coords", "rotation", "color")}
        o.update(file=key, scale_factor=scale, bbox=[e * scale for e in ext],
                 orientation=[math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
        if "colour" not in d and "color" in d:
            o["colour"] = d["color"]
        r = 0.5 * math.hypot(ext[0] * scale, ext[1] * scale)
        objs.append((px * fx + py * fy, px * rx + py * ry, r, o))
    n = len(objs)
    by_front = sorted(range(n), key=lambda k: objs[k][0])
    xs = {k: 0.25 + 0.45 * (rank / (n - 1) if n > 1 else 0.5) for rank, k in enumerate(by_front)}
    placed = []  # (x, y, r)
    for k in sorted(range(n), key=lambda k: objs[k][1]):
        x, r = xs[k], objs[k][2]
        y = placed[-1][1] + 1e-3 if placed else 0.0
        for px, py, pr in placed:
            need = (r + pr + 0.01) ** 2 - (x - px) ** 2
            if need > 0:
                y = max(y, py + math.sqrt(need))
        placed.append((x, y, r))
        objs[k][3]["3d_coords"] = [x, y, 0.0]
    shift = (min(p[1] - p[2] for p in placed) + max(p[1] + p[2] for p in placed)) / 2
    for _, _, _, o in objs:
        o["3d_coords"][1] -= shift
    if any(abs(p[1] - shift) + p[2] > TABLE_Y[1] - 0.05 for p in placed):
        raise SceneError(f"{where}the SHOP-VRB objects do not fit side by side on the table")
    return [o for _, _, _, o in objs]


def _is_shop_vrb(record) -> bool:
    """SHOP-VRB's writer: camera directions at the top, objects without file, bbox or orientation."""
    objs = record.get("objects")
    return "directions" in record and type(objs) is list and bool(objs) and all(
        type(d) is dict and "bbox" not in d and "file" not in d and "orientation" not in d for d in objs)


def from_record(record, catalogue=None, where: str = "", max_objects: int | None = None) -> Scene:
    """Build a scene from a record: ``{"objects": [...]}`` or a bare list of objects.

    Every field is checked (type, finite, physical range); a bad one is a SceneError of one
    line naming ``where`` (e.g. "scene.json: "), the object and the field. ``max_objects``: the
    readers of files pass MAX_OBJECTS (what the models and the twin support); code that builds a
    scene of its own (the dataset's rule table holds every variant at once) passes none.
    """
    catalogue = catalogue or cat_mod.load()
    is_dict = type(record) is dict
    objs = record.get("objects") if is_dict else record
    if is_dict and _is_shop_vrb(record):
        objs = _shop_vrb_layout(catalogue, record, where)
    if type(objs) is not list or not objs:
        raise SceneError(f"{where}a scene needs a non-empty 'objects' list")
    if max_objects is not None and len(objs) > max_objects:
        raise SceneError(f"{where}the scene has {len(objs)} objects; at most {max_objects} are supported")
    name = ""
    generator = False
    if is_dict:
        name = record.get("image_filename", record.get("name", ""))
        if type(name) is not str:
            raise SceneError(f"{where}field 'image_filename' must be a string, not {_kind(name)}")
        generator = "directions" in record  # SHOP-VRB's and MuBlE's writers record the camera's directions
    objects = tuple(_object(catalogue, i, d, generator or (type(d) is dict and type(d.get("bbox")) is dict), where)
                    for i, d in enumerate(objs))
    rels = None
    if is_dict and record.get("relationships") not in (None, {}):  # checked in every record, used from generators
        rels = _relationships(record["relationships"], len(objects), where)
        if not generator:
            rels = None  # ours are derived from the coordinates: relate() recomputes them
    return Scene(objects, name, record if is_dict else {"objects": objs}, rels)


def read_json(path, what: str = "scene"):
    """A JSON file's value; SceneError with one line when it cannot be read.

    Nesting deeper than Python can parse is an error here; NaN and Infinity (not JSON, but what
    Python's json writes for them) are read, so the field check can name the field they are in."""
    try:
        text = Path(path).read_bytes().decode("utf-8-sig")
    except OSError as exc:
        raise SceneError(f"cannot read {what} {path}: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise SceneError(f"{what} {path} is not UTF-8 text") from None
    return loads(text, f"{what} {path}")


def loads(text: str, what: str):
    """json.loads with over-deep nesting and bad JSON as a SceneError naming ``what``."""
    try:
        return json.loads(text)
    except RecursionError:
        raise SceneError(f"{what} is nested too deeply") from None
    except ValueError as exc:
        raise SceneError(f"{what} is not JSON: {exc}") from None


def load(path, index: int | None = None) -> Scene:
    """Read one scene JSON file; SceneError with one line when it cannot.

    A combined file (MuBlE / SHOP-VRB ``{"info": .., "scenes": [...]}``) needs ``index``: the
    position of the scene in its ``scenes`` list."""
    record, _, where = select(read_json(path), path, index)
    return from_record(record, None, where, MAX_OBJECTS)


def select(record, path, index: int | None = None) -> tuple:
    """(scene record, catalogue None, where) of a file's value: itself, or scenes[index] of a combined file."""
    if type(record) is dict and "scenes" in record and "objects" not in record:
        scenes = record["scenes"]
        if type(scenes) is not list:
            raise SceneError(f"scene {path}: field 'scenes' must be a list, not {_kind(scenes)}")
        if index is None:
            if len(scenes) != 1:
                raise SceneError(f"scene {path} holds {len(scenes)} scenes; pick one with --index K "
                                 f"(0..{len(scenes) - 1})")
            index = 0
        if type(index) is not int or not 0 <= index < len(scenes):
            raise SceneError(f"scene {path} has no scene --index {index} (it holds {len(scenes)}: "
                             f"0..{len(scenes) - 1})")
        return scenes[index], None, f"{path} scene {index}: "
    if index not in (None, 0):
        raise SceneError(f"scene {path} holds one scene; --index {index} is out of range")
    return record, None, f"{path}: "
