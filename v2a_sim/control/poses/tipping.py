"""The push's heights and hand pitches, and which of them would tip the pushed object (for ``push``).

A push along u tips an object over its leading edge instead of sliding it when the friction force
times the contact height exceeds its weight times the lever (half its width, or for a slender part
the centre of mass's distance to the front edge of its foot): ``tip_height``.  ``contact_height`` says
where an upright or pitched hand meets the object at a tcp height; ``push_heights`` and ``push_tilts`` give
the candidates, best first, that stay below the tipping height.
"""
from __future__ import annotations

import math
import weakref

import numpy as np

from ..twin import geometry as geo

TALL_M, PUSH_TILT = 0.075, math.radians(30)  # pushes of taller objects pitch the hand (see push_tilts)
TIP_RATIO = 1.5  # ... when they are also this many times taller than wide (a toaster is not)
TILTS = (PUSH_TILT, math.radians(20))  # 20 degrees still puts the hand body 4 mm behind the fingertips
Z_LOW = 0.0105  # the lowest push height (tcp): the fingertips 1.5 mm above the table
Z_LOW_TILT = 0.0165  # ... with the hand pitched, whose pads' edges dip 4.5 mm lower (at 1.3 cm they
# scraped the table and wedged under a mug's foot, tipping it)
THIN_M, Z_THIN = 0.005, 0.0097  # parts thinner than this are pushed with the pads 0.7 mm above the table
BODY_DZ, TIP_DZ = 0.045, 0.009  # the hand body starts this far above the tcp; the fingertips end below it
FACE_BAND = 0.02  # trailing: the closed fingers' 17 mm half width across a push, and 3 mm
FACE_TIE, FACE_HALF, PROFILE_DZ = 0.0005, 0.025, 0.001  # face_contact: points this near the first one meet it
# too; the hand's half width; the outline's height step


def tip_height(ph, i: int, u) -> float:
    """Contact height above which a push along u tips object i over its leading edge instead of
    sliding it (the friction force mu m g times the height against m g times the lever): for a tall
    narrow part (``slender``) the lever is the centre of mass's distance to the leading edge of the
    foot it stands on (a glass flaring out from a foot half as wide tipped where its bounding box
    said it would slide), else the bounding box's reach (a mug whose foot sits off its centre
    slides upright at 3.5 cm, and low pitched pushes, all its foot would allow, tipped it)."""
    c = ph.obj_pos(i)[:2]
    r = base_lever(ph, i, u) if slender(ph, i) else geo.radius_towards(ph, i, c + u)
    return r / max(float(ph.scene.objects[i].aff.roughness), 0.05)


def trailing(ph, i: int, c, u, o: float = 0.0) -> float:
    """How far behind its centre c along u object i reaches within FACE_BAND of the line through
    c + o * (u turned left): the farthest point the fingers' face (34 mm) meets, on the footprint
    rectangle cut to that band and on the collision outline, whichever lies farther (the ray along
    the line alone is short for a slanted part: a baking tray turned 24 degrees reached 7.7 cm
    behind its centre on the line and 10.4 cm at its corner, 5.8 cm off it). Where strokes off the
    centre line start (``push_pose.deeper_start``); the centred stroke keeps the ray's start (behind a
    slanted spoon's end its face met the spoon's side, turned it and slid it 3.5 cm aside)."""
    u = np.asarray(u, float)
    n = np.array([-u[1], u[0]])
    ex, ey = ph.scene.objects[i].bbox[:2]
    yaw = ph.obj_yaw(i)
    ax, ay = np.array([math.cos(yaw), math.sin(yaw)]), np.array([-math.sin(yaw), math.cos(yaw)])
    q = np.array([ax * sx * ex / 2 + ay * sy * ey / 2 for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1))])
    q = q + (ph.obj_pos(i)[:2] - np.asarray(c, float))
    lat, back = q @ n - o, -(q @ u)
    cand = [b for w, b in zip(lat, back) if abs(w) <= FACE_BAND]
    for k in range(4):
        l0, l1, b0, b1 = lat[k], lat[(k + 1) % 4], back[k], back[(k + 1) % 4]
        for line in (-FACE_BAND, FACE_BAND):
            if (l0 - line) * (l1 - line) <= 0 and abs(l1 - l0) > 1e-12:
                cand.append(b0 + (line - l0) / (l1 - l0) * (b1 - b0))
    p = geo.body_points(ph, i)
    if len(p):
        d = p[:, :2] - np.asarray(c, float)
        near = np.abs(d @ n - o) <= FACE_BAND
        cand += (-(d[near] @ u)).tolist()
    return float(max(cand)) if cand else geo.radius_towards(ph, i, np.asarray(c, float) - u)


def flat(ph, i: int) -> bool:
    """Lower than it is wide (a fork, a tray): leaning on the fingers it lies with one end raised on
    them (a pushed fork lay 13 degrees over on the pads, its centre 1.4 cm up, to the end of the
    step) and drops back flat when they leave, where a tall part leaning on them falls over."""
    return ph.height[i] < min(ph.scene.objects[i].bbox[:2])


def slender(ph, i: int) -> bool:
    """Taller than TIP_RATIO times its narrow width (a glass, a can, a thermos; not a mug)."""
    return ph.height[i] >= TIP_RATIO * min(ph.scene.objects[i].bbox[:2])


def base_lever(ph, i: int, u) -> float:
    """How far the leading edge of object i's standing base (its collision points within 3 mm of
    its bottom) lies ahead of its centre of mass along u: a glass that flares out stands on a foot
    half as wide as its rim (glass3: 3.4 of 6.5 cm); at most the bounding box's reach."""
    c = ph.obj_pos(i)[:2]
    r = geo.radius_towards(ph, i, c + u)
    p = geo.body_points(ph, i)
    if len(p) == 0:
        return r
    foot = p[p[:, 2] <= p[:, 2].min() + 0.003][:, :2]
    com = ph.data.xipos[ph.body_of[i]][:2]
    return float(min(r, max(0.0, float(np.max((foot - com) @ u)))))


def contact_height(h: float, z: float, tilt: float) -> float:
    """Where the hand meets a vertical wall of height h with the tcp at z: a tilted hand leads
    with its fingertips; an upright one with the hand body when the object reaches it (it stands
    1.5 cm ahead of the fingers), else along the fingers' face (its middle)."""
    if tilt:
        return max(z - TIP_DZ, 0.0)
    if h > z + BODY_DZ:
        return z + BODY_DZ
    return (max(z - TIP_DZ, 0.0) + min(h, z + BODY_DZ)) / 2.0


def face_contact(ph, i: int, u, z: float, tilt: float) -> float:
    """Where a pitched hand's face meets object i's outline pushed along u with the tcp at z: the
    highest of the points that meet the face first (within FACE_TIE of the first), or
    ``contact_height`` if that is higher (upright: ``contact_height``). A wine glass's bowl stands
    out over its stem: the face pitched 20 degrees met the stem at 2.6 cm and the bowl at 7 cm at
    once, and tipped it (the fingertips were taken for the contact). The face recedes with height
    by tan(pitch); only the object's points within FACE_HALF of the push line count."""
    h = ph.height[i]
    low = contact_height(h, z, tilt)
    if not tilt:  # upright: the fingers' and the body's vertical faces, as contact_height has them
        return low
    zp, back = _profile(ph, i, u)
    tip = z - TIP_DZ
    keep = zp >= tip
    if not keep.any():
        return low
    zp, back = zp[keep], back[keep]
    lead = back - (zp - tip) * math.tan(abs(tilt))  # how far ahead of the face's foot each point meets it
    first = zp[lead >= lead.max() - FACE_TIE]
    return max(low, float(first.max()))


def _profile(ph, i: int, u) -> tuple:
    """(heights, distances behind the centre along u) along object i's outline within FACE_HALF of
    the push line, every PROFILE_DZ up each of its convex collision pieces: a piece's reach at a
    height is at least the interpolation of its vertices' (a can's mesh has vertices only at its
    rims). One pose search reads it many times: cached per Physics for the state it was read in."""
    key = (getattr(ph, "time_steps", 0), i, round(float(u[0]), 9), round(float(u[1]), 9))
    hit = _PROFILE.get(ph)
    if hit is not None and hit[0] == key:
        return hit[1]
    zs, bs = [np.zeros(0)], [np.zeros(0)]
    c, n = ph.obj_pos(i)[:2] if hasattr(ph, "data") else None, np.array([-u[1], u[0]])
    for p in (geo.body_pieces(ph, i) if c is not None else []):
        d = p[:, :2] - c
        near = np.abs(d @ n) <= FACE_HALF
        if near.sum() >= 2:
            z, b = _upper(p[near, 2], -(d[near] @ np.asarray(u, float)))
            zz = np.arange(z[0], z[-1] + 1e-9, PROFILE_DZ)
            zs.append(zz)
            bs.append(np.interp(zz, z, b))
    out = (np.concatenate(zs), np.concatenate(bs))
    _PROFILE[ph] = (key, out)
    return out


def _upper(z, b) -> tuple:
    """The upper hull of the points (z, b), by increasing z: a convex piece's reach b against height."""
    o = np.lexsort((b, z))
    hull = []
    for p in zip(z[o].tolist(), b[o].tolist()):
        while len(hull) >= 2 and ((hull[-1][0] - hull[-2][0]) * (p[1] - hull[-2][1])
                                  - (hull[-1][1] - hull[-2][1]) * (p[0] - hull[-2][0])) >= 0:
            hull.pop()
        hull.append(p)
    h = np.array(hull)
    return h[:, 0], h[:, 1]


_PROFILE = weakref.WeakKeyDictionary()


def _push_tilt(yaw: float, u) -> float:
    """Pitch about the finger axis that points the fingertips along the push (0 when the fingers
    lie along it: the tilt would turn them sideways)."""
    xu = -math.sin(yaw) * u[0] + math.cos(yaw) * u[1]  # the hand's x axis against the push
    return math.copysign(PUSH_TILT, xu) if abs(xu) > 0.7 else 0.0


def push_tilts(ph, i: int, yaw: float, u, z: float, zmax: float) -> list:
    """Hand pitches to try at (yaw, z), best first, those that do not tip the object.

    The hand body is 5 cm wide, 1.5 cm wider than the closed fingers, and starts 4.5 cm above the
    tcp: on an object taller than ``TALL_M`` (and ``TIP_RATIO`` times its width) it would push the
    upper part and tip a glass over. There the hand pitches about the finger axis, fingertips
    forward, which puts the hand body behind the fingers' face.
    """
    h = ph.height[i]
    sign = _push_tilt(yaw, u)
    tall = h >= TALL_M and h >= TIP_RATIO * min(ph.scene.objects[i].bbox[:2])
    tilted = [math.copysign(t, sign) for t in TILTS] if sign else []
    order = tilted + [0.0] if tall else [0.0] + tilted
    return [t for t in order if (z >= Z_LOW_TILT - 1e-9 or not t) and face_contact(ph, i, u, z, t) <= zmax]


def lean_tilts(ph, i: int, yaw: float, u, z: float, zmax: float) -> list:
    """Pitches leaning the hand body forward over the object, fingertips back (a fallback for a
    neighbour behind the object: the body 2 cm farther from it); the fingers' slanted face meets
    the object with its upper end, at most the body's height, which must not tip it."""
    sign = _push_tilt(yaw, u)
    if not sign or min(ph.height[i], z + BODY_DZ) > zmax:
        return []
    return [-sign * PUSH_TILT]


def push_heights(ph, i: int) -> list:
    """Push heights (tcp): half the object's height (1.05-3.5 cm; thin parts: fingertips just above
    the table), the height where the hand body passes over the object's top, one 3 cm higher (the
    hand body over low neighbours), and last, for slender parts, a pitched push 1.65 cm up (the
    lowest contact: a glass on a narrow foot that the others would tip) and the fingertips just
    above the table."""
    h = ph.height[i]
    if h < THIN_M:  # scissors, knives: 1.5 mm of clearance let the pads ride over a 2 mm blade
        return [Z_THIN]
    zp = max(Z_LOW, min(h / 2.0, 0.035))
    out = [zp]
    over = h - BODY_DZ + 0.006
    if zp + 0.005 < over < zp + 0.03:
        out.append(over)
    if h - 0.008 > zp + 0.01:
        out.append(min(h - 0.008, zp + 0.03))
    if zp > Z_LOW_TILT + 0.005 and slender(ph, i):
        out.append(Z_LOW_TILT)
    if zp > Z_LOW + 0.005:
        out.append(Z_LOW)
    return out
