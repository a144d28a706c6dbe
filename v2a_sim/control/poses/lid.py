"""A hinged lid's geometry and the reach of the pointing-down hand that turns it (for ``lids``).

The twin's lid (``sim.objects``) read back as a :class:`Lid` (hinge, axis, length, thickness, tab and
thumb levers), world points on it at a hinge angle, the closed fingers' tcp on a lever tip or a tab, the
hinge angles a lid counts as open or closed at, and which finger yaws IK reaches from where the hand is.
"""
from __future__ import annotations

import math
from contextlib import contextmanager
from typing import NamedTuple

import numpy as np

from ...sim import objects as objects_mod
from ..twin import geometry as geo
from ..twin import ik as ik_mod
from ..twin.kinematics import path_hits
from .descent import open_lid_geoms

OPEN_RAD, CLOSED_RAD = 1.0, 0.15  # hinge angle past which a lid counts as open / closed
OPEN_GOAL, CLOSE_GOAL = 1.66, 1.30  # push until the hinge reads this (the open stop is 1.70, sim.objects.LID_OPEN_RAD)
ROD_HALF = 0.010  # half thickness of the closed fingers along the hand's x axis
ROD_LONG = 0.017  # half length of the closed finger pair along the closing axis
LEVER_OVERLAP = 0.010  # the fingertips reach this far past the lever tip, towards the hinge
TIP_BELOW_TCP = 0.009  # fingertips below the tcp
CLEAR = 0.03  # the rod's clearance above the lid and tab when it moves over them
RISE_STEP = 0.06  # m between the IK waypoints of the rise off a lid back over the object
LID_MARGIN_M = 0.012  # m: what a kinematic check keeps the arm off an open lid (open_lid_margin)


class Lid(NamedTuple):
    hinge: np.ndarray  # world position of the hinge axis (the lid body's origin)
    ex: np.ndarray  # the object's horizontal x axis (hinge -> free edge when closed)
    length: float  # hinge to free edge
    thick: float  # lid thickness
    tab_h: float  # tab height above the lid's top face
    lever_y: float  # the thumb levers' distance from the hinge's middle, along the hinge
    lever_len: float  # their length


@contextmanager
def open_lid_margin(ph, margin: float = LID_MARGIN_M):
    """Within it, the geoms of every open lid have a collision margin ``margin`` wider: a kinematic
    check then keeps the arm that far off them.  The arm lags its target on a fast descent (0.12 rad
    on the shoulder) and the far end of the 20 cm hand, checked clear, grazed a pot lid standing open
    next to a bowl by 0.6 mm.  The model's margins are restored exactly on leaving."""
    m = ph.model
    bodies = [int(m.jnt_bodyid[m.joint(o.lid_hinge).id]) for i, o in enumerate(ph.twin.objects)
              if o.lid_hinge and ph.lid_angle(i) > OPEN_RAD]
    if not bodies or margin <= 0.0:
        yield
        return
    geoms = np.nonzero(np.isin(m.geom_bodyid, bodies))[0]
    saved, saved_b = m.geom_margin[geoms].copy(), m.body_margin[bodies].copy()
    m.geom_margin[geoms] = saved + margin
    m.body_margin[bodies] = saved_b + margin  # MuJoCo prunes pairs by the bodies' margins first
    try:
        yield
    finally:
        m.geom_margin[geoms] = saved
        m.body_margin[bodies] = saved_b


def lid_of(ph, i: int) -> Lid:
    m = ph.model
    name = ph.twin.objects[i].body
    g = m.geom(f"{name}_lid_collision").id
    cyl = m.geom_type[g] == 5
    length = 2.0 * float(m.geom_size[g][0])
    thick = 2.0 * float(m.geom_size[g][1] if cyl else m.geom_size[g][2])
    tab = m.geom(f"{name}_lid_tab_collision").id
    hinge = ph.data.xpos[m.body(f"{name}_lid").id].copy()
    lever = m.geom(f"{name}_lid_lever_l_collision").id
    return Lid(hinge, ph.obj_mat(i)[:, 0].copy(), length, thick, 2.0 * float(m.geom_size[tab][2]),
               float(abs(m.geom_pos[lever][1])), 2.0 * float(m.geom_size[lever][0]))


def lid_point(lid: Lid, theta: float, u: float, w: float) -> np.ndarray:
    """World point at (u along the lid from the hinge, w above its bottom face) with the hinge at theta."""
    c, s = math.cos(theta), math.sin(theta)
    z = np.array([0.0, 0.0, 1.0])
    return lid.hinge + u * (c * lid.ex + s * z) + w * (-s * lid.ex + c * z)


def rod_tcp(lid: Lid, corner, side: float) -> np.ndarray:
    """tcp that puts the rod's bottom edge facing ``side`` (-1 the hinge, +1 the free edge) at ``corner``."""
    return np.asarray(corner) - side * ROD_HALF * lid.ex + np.array([0.0, 0.0, TIP_BELOW_TCP])


def inside(ph, i: int) -> list:
    """Objects standing over object i's footprint (in it or on it)."""
    return [k for k in range(ph.n) if k != i and geo.inside_footprint(ph, i, ph.obj_pos(k)[:2])]


def reachable_yaw(rig, yaw: float, points, strict: bool = False):
    """``yaw`` or ``yaw + pi`` (the closed fingers are the same either way): the first whose
    pointing-down poses at ``points`` IK reaches, else ``yaw`` (None when ``strict``)."""
    for y in (yaw, yaw + math.pi):
        mat = ik_mod.down_mat(y)
        if all(rig.reaches(p, mat) for p in points):
            return y
    return None if strict else yaw


def lever_tip(lid: Lid, theta: float, side: float) -> np.ndarray:
    """World point on the top of the thumb lever's tip (side +1: the object's +y end of the hinge)."""
    c, s = math.cos(objects_mod.LEVER_RAD), math.sin(objects_mod.LEVER_RAD)
    u, w = -c * lid.lever_len + 0.002 * s, s * lid.lever_len + 0.002 * c
    return lid_point(lid, theta, u, w) + side * lid.lever_y * _ey(lid)


def _ey(lid: Lid) -> np.ndarray:
    return np.array([-lid.ex[1], lid.ex[0], 0.0])


def rod_on_lever(lid: Lid, theta: float, side: float, mat=None) -> np.ndarray:
    """tcp pressing the lever tip with the closed fingers' bottom face (their long side along the lid;
    ``mat``: the hand's orientation, when tilted about the fingers the tips stand off the tcp sideways)."""
    tip = lever_tip(lid, theta, side)
    overlap = min(LEVER_OVERLAP, 0.3 * lid.lever_len)  # the fingertips stay behind the hinge
    below = np.array([0.0, 0.0, TIP_BELOW_TCP]) if mat is None else -TIP_BELOW_TCP * np.asarray(mat)[:, 2]
    return tip + (ROD_LONG - overlap) * -lid.ex + below


def reaches(rig, points, mat) -> bool:
    """IK reaches every point in orientation ``mat``, each from the last one's solution (from the
    current target first, else the rest posture, as the rig solves)."""
    q = rig.q
    for p in points:
        r = rig.ik.solve(p, mat, q)
        r = r if r.ok else rig.ik.solve(p, mat, ik_mod.REST)
        if not r.ok:
            return False
        q = r.q
    return True


def rise_from(rig, i: int, p, c, high: float, mats, allowed) -> tuple:
    """(index into ``mats``, where the rise starts): straight up from ``p`` in the first orientation IK
    reaches all the way (every waypoint of the line, as ``rig.line`` solves them) and over the object;
    else first 3 or 6 cm across at this height (away from the robot's base, from the hinge's middle, or
    between the two), a way checked clear of the other objects and the standing lid (pitched over a
    food box's lever 24 cm from the base, the hand could not rise straight: both ends reached, a
    waypoint 5 cm up was 12 mm out; 3 cm out from the base met the lid); else (0, p) as it is."""
    top = [c[0], c[1], high]
    up = [*waypoints(p, [p[0], p[1], max(p[2], high)], RISE_STEP), top]
    k = next((k for k, mat in enumerate(mats) if reaches(rig, up, mat)), None)
    if k is not None:
        return k, p
    for q in rise_starts(p, lid_of(rig.ph, i).hinge):
        pts = [*waypoints(p, q, 0.03), *waypoints(q, [q[0], q[1], max(q[2], high)], RISE_STEP), top]
        for k, mat in enumerate(mats):
            if path_hits(rig, [(p, mats[0]), *((x, mat) for x in pts)], allowed, fingers=0.0,
                         forbid=open_lid_geoms(rig.ph, i)) == set():
                return k, q
    return 0, p


def rise_starts(p, hinge) -> list:
    """Points 3 and 6 cm from ``p`` (the hand over a lever) away from the robot's base, away from the
    hinge's middle (the lever's side of the lid), and between the two."""
    def unit(v):
        return v / max(float(np.linalg.norm(v)), 1e-6)
    out, away = unit(np.array([p[0], p[1], 0.0])), unit(np.array([p[0] - hinge[0], p[1] - hinge[1], 0.0]))
    return [p + d * v for v in (out, away, unit(out + away)) for d in (0.03, 0.06)]


def waypoints(a, b, step: float) -> list:
    """The IK waypoints of ``rig.line`` from ``a`` to ``b``."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    n = max(1, int(math.ceil(np.linalg.norm(b - a) / step)))
    return [a + (b - a) * k / n for k in range(1, n + 1)]


def over_lid(lid: Lid) -> float:
    """A tcp height from which the rod clears the lid at any angle."""
    return lid.hinge[2] + lid.length + lid.thick + lid.tab_h + CLEAR + TIP_BELOW_TCP
