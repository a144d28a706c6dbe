"""Scene files as MuBlE's generator writes them, for tests: not built from our own records.

The structure follows ``scene_generation/render_images.py`` of the public MuBlE repository
(michaal94/MuBlE), read through the search tool; each field notes where it comes from there:

- ``render_scene``: the top level ``split``, ``image_index``, ``image_filename``
  ('%s_%s_%06d.png' % (filename_prefix, split, index)), ``objects``, ``directions`` (six
  axis-aligned unit vectors of the table plane from the active camera, ``tuple(...)``, so
  JSON lists), ``camera_params`` (``position``, ``rotation`` in degrees, ``rotation_mode``
  'EulerXYZ'), ``lamp_params`` (Lamp_Key / Lamp_Back / Lamp_Fill positions) and
  ``relationships`` (``compute_all_relationships`` with eps 0.0).
- ``add_random_objects``: per object ``file`` (the shape file, e.g. "mug1"), ``name``,
  ``shape``, ``size`` (size1 or size2), ``material``, ``3d_coords`` (``tuple(obj.location)``),
  ``orientation`` (``tuple(obj.rotation_quaternion)``, w x y z), ``rotation`` (theta, degrees,
  ``180.0 * random.random()``), ``pixel_coords`` (``utils.get_camera_coords``: x, y, depth),
  ``colour``, ``weight_gt`` (``weight_gt_mean * r`` jittered by +-weight_range and rounded to
  0.1 g), ``weight`` (None), ``movability``, ``bbox`` (``{'x', 'y', 'z'}`` from
  ``obj.dimensions``: metres at the object's scale), ``scale_factor`` (r), ``stackable``,
  ``stack_base``, ``pickupable``; then ``mask`` (a COCO RLE: ``size`` [h, w] and ``counts`` as a
  string); at the top ``table`` and ``robot`` each with a ``mask``.
- ``main``: the combined file ``{'info': {date, version, split, license}, 'scenes': [...]}``.

Placement: x uniform 0.3..0.7, y -0.25..0.25 (active_cam 0), as the writer draws them; the
writer rejects intersecting placements (BVH), we reject overlapping footprints the same way.
Per-instance values (name, shape, sizes, material, colour, movability, weight_gt_mean, flags)
are MuBlE's ``object_properties`` entries (the same file the SHOP-VRB pack carries as
``object_properties_with_weights.json``); ``sizes`` are ``{"bigger": 0.6, "smaller": 0.45}``
(its ``properties.json``); ``obj.dimensions`` are the mesh extents (catalogue ``extents``) times r.
"""
from __future__ import annotations

import math
import random

SIZES = {"bigger": 0.6, "smaller": 0.45}
# MuBlE object_properties entries (the fields the writer reads), for the instances the tests use.
PROPS = {
    "mug1": dict(name="mug", shape="cylindrical", size1="medium-sized", size2="small", material1="ceramic",
                 color1="all like plastic", change_color1=True, change_size=True, movability="portable",
                 weight_gt_mean=140, stackable=True, stack_base=False, pickupable=True),
    "pot1": dict(name="pot", shape="cylindrical", size1="large", size2="medium-sized", material1="metal",
                 color1="metallic", change_color1=False, change_size=True, movability="portable",
                 weight_gt_mean=1100, stackable=False, stack_base=False, pickupable=False),
    "bowl2": dict(name="bowl", shape="hemisphere", size1="medium-sized", size2="small", material1="ceramic",
                  color1="white", change_color1=False, change_size=True, movability="portable",
                  weight_gt_mean=300, stackable=True, stack_base=True, pickupable=True),
    "baking_tray1": dict(name="baking tray", shape="flat", size1="large", size2="-", material1="metal",
                         color1="gray", change_color1=False, change_size=False, movability="portable",
                         weight_gt_mean=600, stackable=False, stack_base=True, pickupable=False),
    "kettle1": dict(name="kettle", shape="irregularly shaped", size1="large", size2="-", material1="metal",
                    color1="all like plastic", change_color1=True, change_size=False, movability="movable",
                    weight_gt_mean=2400, stackable=False, stack_base=False, pickupable=False),
    "fork1": dict(name="fork", shape="long and thin shaped", size1="small", size2="-", material1="metal",
                  color1="metallic", change_color1=False, change_size=False, movability="portable",
                  weight_gt_mean=70, stackable=False, stack_base=False, pickupable=True),
    "glass3": dict(name="glass", shape="cylindrical", size1="medium-sized", size2="small", material1="glass",
                   color1="transparent", change_color1=False, change_size=True, movability="portable",
                   weight_gt_mean=100, stackable=True, stack_base=False, pickupable=True),
}
COLOURS = ("gray", "red", "blue", "green", "brown", "purple", "cyan", "yellow", "white", "black")
# cam0 faces the robot from across the table: behind -x, front +x, left -y, right +y (table plane).
DIRECTIONS = {"behind": [-1.0, 0.0, 0.0], "front": [1.0, 0.0, 0.0], "left": [0.0, -1.0, 0.0],
              "right": [0.0, 1.0, 0.0], "above": [0.0, 0.0, 1.0], "below": [0.0, 0.0, -1.0]}
WEIGHT_RANGE = 0.1  # config.weight_range


def _rle(rng) -> dict:
    return {"size": [480, 640], "counts": "".join(rng.choice("0123456789:;<=>?@ABCDEFGHIJ") for _ in range(40))}


def _extents(key: str) -> list:
    from engine import catalogue
    return catalogue.load().instances[key]["extents"]


def _footprint(x, y, yaw, ex, ey):
    from engine import geometry
    return geometry.rect(x, y, yaw, ex, ey)


def make_object(rng: random.Random, key: str, size: str | None = None) -> dict:
    """One object dict, field for field as add_random_objects appends it (before placement)."""
    p = PROPS[key]
    if p["change_size"]:
        size_name = size or rng.choice(list(SIZES))
        r = SIZES[size_name]
        size_name = p["size1"] if size_name == "bigger" else p["size2"]
    else:
        size_name, r = p["size1"], SIZES["bigger"]
    colour = rng.choice(COLOURS) if p["change_color1"] else p["color1"]
    weight = p["weight_gt_mean"] * r
    weight_out = round((1 + rng.uniform(-WEIGHT_RANGE, WEIGHT_RANGE)) * weight, 1)
    x, y, z = (e * r for e in _extents(key))
    return {"file": key, "name": p["name"], "shape": p["shape"], "size": size_name, "material": p["material1"],
            "3d_coords": None, "orientation": None, "rotation": None, "pixel_coords": None,
            "colour": colour, "weight_gt": weight_out, "weight": None, "movability": p["movability"],
            "bbox": {"x": x, "y": y, "z": z}, "scale_factor": r, "stackable": p["stackable"],
            "stack_base": p["stack_base"], "pickupable": p["pickupable"]}


def relationships(objects, directions=DIRECTIONS, eps: float = 0.0) -> dict:
    """compute_all_relationships as MuBlE writes it (eps 0.0; above / below skipped)."""
    out = {}
    for name, vec in directions.items():
        if name in ("above", "below"):
            continue
        out[name] = []
        for a in objects:
            rel = set()
            for j, b in enumerate(objects):
                if a is b:
                    continue
                dot = sum((b["3d_coords"][k] - a["3d_coords"][k]) * vec[k] for k in range(3))
                if dot > eps:
                    rel.add(j)
            out[name].append(sorted(rel))
    return out


def scene(seed: int = 0, keys=("mug1", "pot1", "bowl2", "fork1"), index: int = 0, split: str = "train",
          sizes=None) -> dict:
    """One scene file's dict, as render_scene dumps it."""
    rng = random.Random(seed)
    objects, polys = [], []
    for n, key in enumerate(keys):
        o = make_object(rng, key, (sizes or {}).get(n))
        for _ in range(2000):
            x, y = rng.uniform(0.3, 0.7), rng.uniform(-0.25, 0.25)
            theta = 180.0 * rng.random()
            yaw = math.radians(theta)
            poly = _footprint(x, y, yaw, o["bbox"]["x"], o["bbox"]["y"])
            from engine import geometry
            if all(geometry.gap(poly, q) > 0.02 for q in polys):
                break
        else:
            raise RuntimeError("cannot place the objects")
        polys.append(poly)
        o["3d_coords"] = [x, y, 0.0]
        o["orientation"] = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
        o["rotation"] = theta
        o["pixel_coords"] = [int(320 + 400 * y), int(240 + 300 * (x - 0.5)), 1.1 - x]
        objects.append(o)
    for o in objects:
        o["mask"] = _rle(rng)
    return {"split": split, "image_index": index, "image_filename": f"MuBlE_{split}_{index:06d}.png",
            "objects": objects, "directions": {k: list(v) for k, v in DIRECTIONS.items()},
            "camera_params": {"position": [1.3, 0.0, 0.9], "rotation": [55.0, 0.0, 90.0],
                              "rotation_mode": "EulerXYZ"},
            "lamp_params": {"Lamp_Key": [0.8, -0.9, 1.6], "Lamp_Back": [-0.4, 0.9, 1.4],
                            "Lamp_Fill": [0.9, 1.0, 1.1]},
            "table": {"mask": _rle(rng)}, "robot": {"mask": _rle(rng)},
            "relationships": relationships(objects)}


def combined(scenes, split: str = "train") -> dict:
    """The combined file main() writes after rendering."""
    return {"info": {"date": "12/25/2026", "version": "1.0", "split": split,
                     "license": "Creative Commons Attribution (CC-BY 4.0)"}, "scenes": list(scenes)}


# ---------------------------------------------------------------- SHOP-VRB
# SHOP-VRB's writer (michaal94/shop-vrb-gen, image_generation/render_images.py) is CLEVR's: the
# top level holds split, image_index, image_filename, objects, directions (from its Blender camera,
# not aligned with any table) and relationships (compute_all_relationships with eps 0.2); each
# object holds name, shape, size, material, 3d_coords (x, y uniform in -3.5..3.5 on a ground
# plane), rotation (theta = 180 * random() - 120, degrees), pixel_coords, color (US spelling),
# weight (the class: "light", ...), movability, and then mask. No file, bbox, orientation,
# scale_factor or weight_gt.
SHOP_DIRECTIONS = {"behind": [-0.7544, 0.6564, 0.0], "front": [0.7544, -0.6564, 0.0],
                   "left": [-0.6564, -0.7544, 0.0], "right": [0.6564, 0.7544, 0.0],
                   "above": [0.0, 0.0, 1.0], "below": [0.0, 0.0, -1.0]}
SHOP_WEIGHT = {"mug1": "medium-weight", "pot1": "heavy", "bowl2": "medium-weight", "baking_tray1": "light",
               "kettle1": "heavy", "fork1": "light", "glass3": "light"}


def shop_vrb_scene(seed: int = 0, keys=("mug1", "pot1", "bowl2", "fork1"), index: int = 0,
                   split: str = "train") -> dict:
    rng = random.Random(seed)
    objects, pos = [], []
    for key in keys:
        p = PROPS[key]
        if p["change_size"]:
            size_name = rng.choice(list(SIZES))
            size_name = p["size1"] if size_name == "bigger" else p["size2"]
        else:
            size_name = p["size1"]
        for _ in range(1000):
            x, y = rng.uniform(-3.5, 3.5), rng.uniform(-3.5, 3.5)
            if all(math.hypot(x - a, y - b) > 1.0 for a, b in pos):  # args.min_dist on its boxes
                break
        pos.append((x, y))
        objects.append({"name": p["name"], "shape": p["shape"], "size": size_name, "material": p["material1"],
                        "3d_coords": [x, y, 0.0], "rotation": 180.0 * rng.random() - 120.0,
                        "pixel_coords": [int(240 + 40 * x), int(160 + 30 * y), 10.0 + y],
                        "color": rng.choice(COLOURS) if p["change_color1"] else p["color1"],
                        "weight": SHOP_WEIGHT[key], "movability": p["movability"]})
    for o in objects:
        o["mask"] = _rle(rng)
    return {"split": split, "image_index": index, "image_filename": f"SHOP_VRB_{split}_{index:06d}.png",
            "objects": objects, "directions": {k: list(v) for k, v in SHOP_DIRECTIONS.items()},
            "relationships": relationships(objects, SHOP_DIRECTIONS, eps=0.2)}
