"""Lowering the empty hand onto a container's rim (``move::down`` on a lidless portable container too wide
to straddle): the fingers open either side of the wall, at the rim point whose descent and closing
fingers the kinematic check of :mod:`.descent` keeps off what the lowering minds.
"""
from __future__ import annotations

import math

import numpy as np

from ..constants import FINGER_OPEN
from ..twin import geometry as geo
from ..twin import ik as ik_mod
from ..twin.kinematics import path_hits
from .descent import MARGINS, descent_clear, minded

# m: tcp below a rim-gripped container's top (1.2 cm: the inner pad rode the procedural bowls' curving inner wall and
# crushed them; 0.8 cm: pack bowl1 slipped)
RIM_DEPTH = 0.010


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


def clear_rim(rig, j: int, avoid, order, c, r: float, top: float) -> tuple:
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
                if descent_clear(rig, j, avoid, path, len(hi), yy, FINGER_OPEN, margin, sweep=False, bodies=True) \
                        and _rim_close_clear(rig, j, avoid, path[-1], yy, margin):
                    return a, yy
    return None, None


def _rim_close_clear(rig, j: int, avoid, p, yaw: float, margin: float) -> bool:
    """The fingers closing on the wall at the rim pose p keep off the others (a food box's lever
    stood between the outer finger and a bowl)."""
    mat = ik_mod.down_mat(yaw)
    end = rig.ik.solve(p, mat, rig.q)
    end = end if end.ok else rig.ik.solve(p, mat, ik_mod.REST)
    dont = minded(rig, j, avoid)[0]
    return all(path_hits(rig, [(p, mat, dont)], dont, fingers=w, q0=end.q, margin=margin, bodies=True) == set()
               for w in (0.05, 0.02))
