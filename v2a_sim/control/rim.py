"""Lowering the empty hand onto a container's rim (``move::down`` on a lidless portable container too wide
to straddle): the fingers open either side of the wall, at the rim point whose descent and closing
fingers the kinematic check of :mod:`.descent` keeps off what the lowering minds.
"""
from __future__ import annotations

import math

import numpy as np

from . import geometry as geo
from .descent import MARGINS, _descent_clear, _minded
from .kinematics import path_hits

RIM_DEPTH = 0.010  # m: tcp below a rim-gripped container's top (1.2 cm: the inner pad rode the procedural bowls' curving inner wall and crushed them; 0.8 cm: pack bowl1 slipped)


def rim_grip(ph, j: int) -> bool:
    """A lidless portable container too wide to straddle, gripped by fingers: take it by its rim
    (an appliance such as the blender is not lifted, so the hand hovers over it)."""
    a = ph.scene.objects[j].aff
    return (a.container and a.liftable and not a.lid and a.grip in ("soft", "hard")
            and (not geo.straddles(ph, j) or _tight_straddle(ph, j)))


TIGHT_M = 0.07  # m: a lidless container wider than this is taken by its rim, not straddled


def _tight_straddle(ph, j: int) -> bool:
    """The open fingers (7.7 cm apart) pass a 7.4 cm bowl with 1.5 mm a side: a few mm off its centre a
    finger lands on the rim or inside, tips the bowl (fill: not_upright) or, lowered onto its inner
    curve, presses it with 42 N (crushed); so such a bowl is taken by its rim like the wider ones."""
    return min(ph.scene.objects[j].bbox[:2]) > TIGHT_M


def lower_at_rim(rig, j: int, avoid) -> dict:
    """Fingers open either side of the container's wall, on the rim point the hand can reach most freely."""
    ph = rig.ph
    c = ph.obj_pos(j)
    o = ph.scene.objects[j]
    r = min(o.bbox[0], o.bbox[1]) / 2.0
    mind = [k for k in range(ph.n) if k != j and geo.minded_near(ph, j, k, avoid)]

    def score(a):
        u = np.array([math.cos(a), math.sin(a)])
        spot = c[:2] + u * (r + 0.03)
        free = min((geo.footprint_gap_point(ph, k, spot) for k in mind), default=1.0)
        return (round(min(free, 0.05), 3), -abs(math.cos(a) - (-1.0)))  # clear first, then the robot's side

    order = sorted((math.pi + k * math.pi / 4 for k in range(8)), key=score, reverse=True)
    ph.set_fingers(0.04)
    top = c[2] + ph.height[j]
    from .lid_pose import open_lid_margin  # a neighbour's open lid with room for the lagging arm
    with open_lid_margin(ph):
        a, yaw = _clear_rim(rig, j, avoid, order, np.array(c[:2]), r, top)
    if yaw is None:  # none checks clear: the freest rim point by the footprints, as before
        a = order[0]
        rig.turn(a, allowed=rig.allowed())
    else:
        rig.turn(yaw, allowed=rig.allowed(), exact=True)
    u = np.array([math.cos(a), math.sin(a)])
    tcp = c[:2] + u * (r - 0.01)
    p = ph.tcp_pos()
    rig.go([tcp[0], tcp[1], p[2]], allowed=rig.allowed())
    rig.line([tcp[0], tcp[1], top + 0.04], speed=0.8, allowed=rig.allowed(), step=0.1)
    rig.line([tcp[0], tcp[1], top - RIM_DEPTH], allowed=rig.allowed(j), step=0.03)
    rig.rim = True
    return {"yaw": round(rig.yaw, 3), "rim": True}


def _clear_rim(rig, j: int, avoid, order, c, r: float, top: float) -> tuple:
    """(rim angle, finger yaw) of the first rim point of ``order`` whose descent (from the hand's
    height to RIM_DEPTH below the rim, fingers either side of the wall) keeps every link off what
    the lowering minds and IK reaches, first with CHECK_MARGIN to spare; (None, None) when none
    does.  The footprint score alone put the hand's 20 cm body on a pot's lever beside a bowl,
    or its tcp out of reach near the robot's base."""
    z0, above = rig.ph.tcp_pos()[2], top + 0.04
    near = rig.near_yaw
    for margin in MARGINS:
        for a in order:
            xy = c + np.array([math.cos(a), math.sin(a)]) * (r - 0.01)
            hi = list(np.linspace(z0, above, 2 + int((z0 - above) / 0.08))[:-1]) if z0 > above + 0.02 else []
            path = [(xy[0], xy[1], h) for h in [*hi, *np.linspace(above, top - RIM_DEPTH, 4)]]
            for yy in sorted((near(a), near(a + math.pi)), key=lambda y: abs(y - rig.yaw)):
                if _descent_clear(rig, j, avoid, path, len(hi), yy, 0.08, margin, sweep=False, bodies=True) \
                        and _rim_close_clear(rig, j, avoid, path[-1], yy, margin):
                    return a, yy
    return None, None


def _rim_close_clear(rig, j: int, avoid, p, yaw: float, margin: float) -> bool:
    """The fingers closing on the wall at the rim pose p keep off the others (a food box's lever
    stood between the outer finger and a bowl)."""
    from . import ik as ik_mod
    mat = ik_mod.down_mat(yaw)
    end = rig.ik.solve(p, mat, rig.q)
    end = end if end.ok else rig.ik.solve(p, mat, ik_mod.REST)
    dont = _minded(rig, j, avoid)[0]
    return all(path_hits(rig, [(p, mat, dont)], dont, fingers=w, q0=end.q, margin=margin, bodies=True) == set()
               for w in (0.05, 0.02))
