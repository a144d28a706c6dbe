"""Where a held part goes when lowered: into an open container it fits, onto what stands below, or
the table; and the heights its guarded descent keeps to (pure reads of the simulated state)."""
from __future__ import annotations

import math

import mujoco
import numpy as np

from engine.world import fit_width

from ...sim.procedural import lid_thickness
from ..twin import geometry as geo


def goes_into(ph, h: int, j: int) -> bool:
    """j is a container, open, whose opening h passes (the engine's fit rule)."""
    if j < 0:
        return False
    a, o = ph.scene.objects[j].aff, ph.scene.objects[h]
    return bool(a.container and fit_width(o.bbox, o.shape) <= a.opening and (not a.lid or ph.lid_angle(j) > 1.0))


PALM_ABOVE_TCP = 0.045  # m: the hand body's lower face above the tcp (panda.xml: 0.1034 - 0.058)


def placement_bottom(rig, j: int, reach: bool = True) -> float:
    """Where the held object's bottom should go over j (cavity floor when it is open), or the table.

    Into a container, no deeper than the hand can go (``reach``): the 20 x 5 cm hand body spans
    every opening, so the tcp stays ``PALM_ABOVE_TCP`` (less 2 mm) below the top of its walls;
    aimed at the floor, the guarded descent pressed the palm onto a pot's rim at 170-190 N."""
    ph = rig.ph
    if j < 0:
        return 0.003
    if goes_into(ph, rig.held, j):
        _, _, floor, rim = geo.cavity(ph, j)
        if not reach:
            return floor + 0.005
        if ph.scene.objects[j].aff.lid:  # open, its walls end a lid's thickness below the top
            rim -= lid_thickness(ph.scene.objects[j].bbox[2])
        return max(floor + 0.005, rim - PALM_ABOVE_TCP + 0.002 - rig.hold_dz)
    return ph.obj_pos(j)[2] + ph.height[j] + 0.005


def caught_on_wall(rig, j: int, bottom: float) -> bool:
    """A part on the suction cup, inside j's opening and still more than 2 cm above where it goes,
    caught on the opening's wall, not on a support: a 14.7 cm plate in a pot's 14.8 cm opening
    rests on a rim hull 0.1 mm inside it and passes with one more step; held there and let go,
    it slid off and fell 8-9 cm (1.3-1.4 m/s: broken).  The cup's lip takes the push; a finger
    grip pushed on slides up the pads and drops the part (glass3 into mug2), so not for them."""
    ph = rig.ph
    z = float(ph.obj_pos(rig.held)[2])
    return (rig.grip == "attach" and goes_into(ph, rig.held, j)
            and bottom + 0.02 < z < geo.cavity(ph, j)[3] - 0.005)


def fingers_floor(rig, j: int) -> float:
    """The lowest tcp height at which the fingers, as they hold the part, stay above j's walls when
    they do not pass its opening: each finger box's lower corners against the twin's wall, found by
    a ray from the cavity's centre just under the rim towards the corner.  A rim pinch holds a bowl
    with one finger outside its wall: lowered into a pot the finger came down on the pot's rim
    (170 N) and the bowl was torn out of the pinch.  -inf when the fingers pass."""
    ph = rig.ph
    if rig.grip not in ("soft", "hard") or not goes_into(ph, rig.held, j):
        return -math.inf
    m, d = ph.model, ph.data
    c, _, _, rim = geo.cavity(ph, j)
    if ph.scene.objects[j].aff.lid:
        rim -= lid_thickness(ph.scene.objects[j].bbox[2])
    groups = np.array([0, 0, 0, 1, 0, 0], dtype=np.uint8)
    gid, low, hit = np.zeros(1, dtype=np.int32), math.inf, False
    start = np.array([c[0], c[1], rim - 0.004])
    for g in set().union(*ph.finger_geoms):
        size, mat = m.geom_size[g], d.geom_xmat[g].reshape(3, 3)
        for sx in (-1, 1):
            for sy in (-1, 1):
                q = d.geom_xpos[g] + mat @ (size * np.array([sx, sy, 1.0]))
                q = q if q[2] < d.geom_xpos[g][2] else d.geom_xpos[g] + mat @ (size * np.array([sx, sy, -1.0]))
                low = min(low, float(q[2]))
                v = np.array([q[0] - c[0], q[1] - c[1], 0.0])
                r = float(np.linalg.norm(v))
                if r < 1e-6:
                    continue
                w = mujoco.mj_ray(m, d, start, v / r, groups, 0, ph.body_of[rig.held], gid)
                hit = hit or (w >= 0 and ph.owner[gid[0]] == j and r > w - 0.001)
    return rim + (float(ph.tcp_pos()[2]) - low) + 0.003 if hit else -math.inf
