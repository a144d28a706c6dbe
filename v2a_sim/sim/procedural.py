"""Procedural meshes for every SHOP-VRB category, sized to an object's bbox.

Each builder returns convex pieces ``[(vertices, faces), ...]`` in the body
frame (origin at the bottom centre, z up) that together fill the bbox
``(ex, ey, ez)`` in metres.  Containers are physically open: walls are a ring of
convex segments on a floor, so objects can be put inside.  Lidded categories
stop their walls ``lid_thickness(ez)`` below the top; the lid itself is a
separate hinged body added by the scene builder.
"""
from __future__ import annotations

import math

import numpy as np

LIDDED = frozenset({"food_box", "kettle", "pot", "thermos"})


def lid_thickness(ez: float) -> float:
    return float(np.clip(0.06 * ez, 0.004, 0.01))


def wall_thickness(r: float) -> float:
    return float(max(0.003, 0.06 * r))


def _hull(points):
    import trimesh
    m = trimesh.convex.convex_hull(np.asarray(points, dtype=np.float64))
    return np.asarray(m.vertices, dtype=np.float64), np.asarray(m.faces, dtype=np.int32)


def box(x0, x1, y0, y1, z0, z1):
    return _hull([(x, y, z) for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)])


def _ellipse(cx, cy, rx, ry, z, n, a0=0.0, a1=2 * math.pi):
    a = np.linspace(a0, a1, n, endpoint=a1 - a0 < 2 * math.pi - 1e-9)
    return np.stack([cx + rx * np.cos(a), cy + ry * np.sin(a), np.full_like(a, z)], 1)


def cylinder(cx, cy, rx, ry, z0, z1, n=20):
    return _hull(np.vstack([_ellipse(cx, cy, rx, ry, z, n) for z in (z0, z1)]))


def ring(cx, cy, r0, r1, t, z0, z1, nseg=12, aspect=1.0):
    """An open wall from radius r0 at z0 to r1 at z1, in nseg convex segments."""
    out = []
    for k in range(nseg):
        a0, a1 = 2 * math.pi * k / nseg, 2 * math.pi * (k + 1) / nseg
        pts = [_ellipse(cx, cy, r, r * aspect, z, 3, a0, a1)
               for r, z in ((r0, z0), (r1, z1), (r0 - t, z0), (r1 - t, z1))]
        out.append(_hull(np.vstack(pts)))
    return out


def open_cylinder(cx, cy, r, z0, z1, floor, aspect=1.0, nseg=12):
    t = wall_thickness(r)
    return [cylinder(cx, cy, r, r * aspect, z0, z0 + floor)] + \
        ring(cx, cy, r, r, t, z0 + floor * 0.5, z1, nseg, aspect)


def _bowl(ex, ey, ez):
    r, base = min(ex, ey) / 2, 0.5
    t = wall_thickness(r)
    prof = [(z, r * (base + (1 - base) * math.sin(math.pi / 2 * z / ez))) for z in np.linspace(0, ez, 4)]
    parts = [cylinder(0, 0, r * base, r * base * ey / ex, 0, t)]
    for (z0, r0), (z1, r1) in zip(prof, prof[1:]):
        parts += ring(0, 0, r0, r1, t, max(z0, t * 0.5), z1, 10, ey / ex)
    return parts


def _glass(ex, ey, ez):
    return open_cylinder(0, 0, ex / 2, 0, ez, 0.06 * ez, ey / ex)


def _thermos(ex, ey, ez):
    return open_cylinder(0, 0, ex / 2, 0, ez - lid_thickness(ez), 0.05 * ez, ey / ex)


def _pot(ex, ey, ez):
    r = min(ex, ey) / 2
    parts = open_cylinder(0, 0, r, 0, ez - lid_thickness(ez), 0.05 * ez)
    if ex > 2 * r + 0.01:  # side handles out to the bbox
        for s in (-1, 1):
            parts.append(box(*sorted((s * (r - 0.002), s * ex / 2)), -0.015, 0.015, 0.7 * ez, 0.8 * ez))
    return parts


def _handle(x0, x1, ez, w=0.008):
    """A C-shaped handle between x0 (at the body) and x1 (the bbox edge)."""
    s, bar = (1 if x1 > x0 else -1), 0.1 * abs(x1 - x0) + 0.006
    xs = sorted((x0, x1))
    return [box(*xs, -w, w, 0.2 * ez, 0.3 * ez), box(*xs, -w, w, 0.7 * ez, 0.8 * ez),
            box(*sorted((x1 - s * bar, x1)), -w, w, 0.2 * ez, 0.8 * ez)]


def _mug(ex, ey, ez):
    r = min(ex, ey) / 2
    cx = -ex / 2 + r
    return open_cylinder(cx, 0, r, 0, ez, 0.06 * ez) + _handle(cx + r - 0.003, ex / 2, ez)


def _kettle(ex, ey, ez):
    r = min(ex, ey) / 2
    parts = open_cylinder(0, 0, r, 0, ez - lid_thickness(ez), 0.05 * ez)
    if ex > 2 * r + 0.01:
        parts.append(_hull([(r - 0.005, -0.012, 0.25 * ez), (r - 0.005, 0.012, 0.25 * ez),
                            (r - 0.005, -0.012, 0.5 * ez), (r - 0.005, 0.012, 0.5 * ez),
                            (ex / 2, -0.008, 0.7 * ez), (ex / 2, 0.008, 0.7 * ez),
                            (ex / 2, -0.008, 0.78 * ez), (ex / 2, 0.008, 0.78 * ez)]))
        parts += _handle(-r + 0.003, -ex / 2, ez)
    return parts


def _wine_glass(ex, ey, ez):
    r = min(ex, ey) / 2
    return [cylinder(0, 0, 0.85 * r, 0.85 * r, 0, 0.03 * ez),
            cylinder(0, 0, 0.1 * r + 0.002, 0.1 * r + 0.002, 0.03 * ez, 0.6 * ez, 10)] + \
        open_cylinder(0, 0, r, 0.6 * ez, ez, 0.03 * ez)


def blender_jar(ex, ey) -> tuple:
    """(centre y, outer radius) of the procedural blender's jar: at the base's -y end, so the button
    at its +y end (surface.button_pos) has room for a fingertip beside the jar (centred, the jar
    stood 2.1 cm from the button and the 5 cm thick hand met it on every press)."""
    r = 0.45 * min(ex, ey)
    return -max(ey / 2 - r, 0.0), r


def _blender(ex, ey, ez):
    cy, r = blender_jar(ex, ey)
    return [box(-ex / 2, ex / 2, -ey / 2, ey / 2, 0, 0.3 * ez)] + \
        ring(0, cy, r, r, wall_thickness(r), 0.3 * ez, ez, 12)


def _coffee_maker(ex, ey, ez):
    return [box(-ex / 2, ex / 2, -ey / 2, ey / 2, 0, 0.1 * ez),
            box(-ex / 2, -ex / 2 + 0.4 * ex, -ey / 2, ey / 2, 0.1 * ez, 0.8 * ez),
            box(-ex / 2, ex / 2, -ey / 2, ey / 2, 0.8 * ez, ez)]


def _food_box(ex, ey, ez):
    t, top = max(0.003, 0.03 * min(ex, ey)), ez - lid_thickness(ez)
    hx, hy = ex / 2, ey / 2
    return [box(-hx, hx, -hy, hy, 0, t), box(-hx, -hx + t, -hy, hy, 0, top), box(hx - t, hx, -hy, hy, 0, top),
            box(-hx, hx, -hy, -hy + t, 0, top), box(-hx, hx, hy - t, hy, 0, top)]


def _solid_box(ex, ey, ez):
    return [box(-ex / 2, ex / 2, -ey / 2, ey / 2, 0, ez)]


def _disc(ex, ey, ez):
    return [cylinder(0, 0, ex / 2, ey / 2, 0, ez, 28)]


def _pan(ex, ey, ez):
    r = min(ex, ey) / 2
    cx = -ex / 2 + r
    return [cylinder(cx, 0, r, r, 0, 0.7 * ez, 24),
            box(cx + r - 0.005, ex / 2, -0.012, 0.012, 0.4 * ez, ez)]


def _cutlery(ex, ey, ez):
    if ex > ey:  # long along x: build along y and swap
        return [(v[:, [1, 0, 2]], f[:, ::-1].copy()) for v, f in _cutlery(ey, ex, ez)]
    split = -ey / 2 + 0.6 * ey
    return [box(-0.25 * ex, 0.25 * ex, -ey / 2, split, 0, ez),
            box(-ex / 2, ex / 2, split - 0.002, ey / 2, 0, ez)]


def _scissors(ex, ey, ez):
    w = 0.12 * min(ex, ey) + 0.002
    hx, hy = ex / 2 - w, ey / 2 - w
    return [_hull([(sx * hx + dx, sy * hy + dy, z) for sx, sy in ((-1, -s), (1, s))
                   for dx in (-w, w) for dy in (-w, w) for z in (0, ez)]) for s in (1, -1)]


BUILDERS = {
    "bowl": _bowl, "glass": _glass, "mug": _mug, "pot": _pot, "kettle": _kettle,
    "thermos": _thermos, "wine_glass": _wine_glass, "blender": _blender,
    "coffee_maker": _coffee_maker, "toaster": _solid_box, "food_box": _food_box,
    "soda_can": _disc, "plate": _disc, "baking_tray": _solid_box, "chopping_board": _solid_box,
    "pan": _pan, "fork": _cutlery, "knife": _cutlery, "spoon": _cutlery, "scissors": _scissors,
}


def build(category: str, bbox, shape: str = "") -> list:
    """Convex pieces of one object of ``category`` (and SHOP-VRB ``shape``) filling ``bbox``."""
    ex, ey, ez = (float(v) for v in bbox)
    if category == "food_box" and shape == "cylindrical":
        return _thermos(ex, ey, ez)  # a round tin: open cylinder under a round lid
    return BUILDERS.get(category, _solid_box)(ex, ey, ez)


def concatenate(parts):
    verts, faces, off = [], [], 0
    for v, f in parts:
        verts.append(v)
        faces.append(f + off)
        off += len(v)
    return np.vstack(verts), np.vstack(faces).astype(np.int32)
