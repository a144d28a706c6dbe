"""A held part's rise beside a standing open lid: where the rise goes (``rise_top``).

An open lid stands at its 1.70 rad stop, leaning 7 degrees back over its hinge, beyond the
container's footprint: bowl1 held by its rim 2.5 cm from a food box's hinge rose straight up, its
rim caught the lid's tab 17 cm up, pushed the lid back over the vertical and it fell shut (hide_in
then failed already_closed at its close, test-0004744).  The straight rise is checked first (a
kinematic check on a scratch copy of the state: every arm link, and the held part carried along
with the hand, against the other objects, the open lids kept ``LID_GAP_M`` off); when it meets
something, the rise slants away from the nearest lid's hinge (``SHIFTS_M`` across, turned up to
60 degrees either way), the first slant that checks clear; else straight up as before.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np

from ..twin import ik as ik_mod
from ..twin.kinematics import scratch_data
from .lid import OPEN_RAD, inside, lid_of, open_lid_margin

LID_GAP_M = 0.005  # m: what the check keeps the held part and the arm off an open lid
CHECK_STEP_M = 0.015  # m between the checked poses of a rise
SHIFTS_M = (0.02, 0.04, 0.06)  # m: how far across a slanted rise ends
TURNS = (0.0, math.pi / 6, -math.pi / 6, math.pi / 3, -math.pi / 3)  # off straight away from the hinge


def standing_lids(ph, held: int) -> list:
    """Objects other than ``held`` (and what it holds) whose lid stands open."""
    skip = {held, *inside(ph, held)}
    return [i for i, o in enumerate(ph.twin.objects)
            if i not in skip and o.lid_hinge and ph.lid_angle(i) > OPEN_RAD]


def rise_top(rig, p, z: float, allowed=frozenset()) -> np.ndarray:
    """Where a rise with a held part from ``p`` to height ``z`` ends: straight over ``p``, unless that
    path meets something beside an open lid and a slanted one does not (said in the step's notes);
    ``allowed``: objects the arm (not the held part) may touch."""
    top = np.array([p[0], p[1], z], float)
    lids = standing_lids(rig.ph, rig.held)
    if not lids or not rise_hits(rig, p, top, allowed):
        return top
    c = rig.ph.obj_pos(rig.held)[:2]
    hinge = min((lid_of(rig.ph, j).hinge[:2] for j in lids), key=lambda h: float(np.linalg.norm(h - c)))
    away = math.atan2(c[1] - hinge[1], c[0] - hinge[0])
    for d in SHIFTS_M:
        for t in TURNS:
            q = top + d * np.array([math.cos(away + t), math.sin(away + t), 0.0])
            if not rise_hits(rig, p, q, allowed):
                rig.notes.append(f"the rise straight up met an open lid or a neighbour with object {rig.held} "
                                 f"held; it slants {d * 100:.0f} cm across to {np.round(q, 3).tolist()}")
                return q
    rig.notes.append("no slanted rise checks clear of the open lids; rising straight up")
    return top


def rise_hits(rig, p, q, allowed) -> bool:
    """The line from ``p`` to ``q`` at the hand's orientation meets another object: any arm link
    outside what it may touch, or the held part (moved with the tcp) against any other object; the
    open lids counted ``LID_GAP_M`` wider; contacts already there at ``p`` do not count; a pose out
    of IK's reach counts as a hit."""
    ph = rig.ph
    d = scratch_data(ph)
    p, q = np.asarray(p, float), np.asarray(q, float)
    n = max(1, int(math.ceil(float(np.linalg.norm(q - p)) / CHECK_STEP_M)))
    mat, qa = ik_mod.down_mat(rig.yaw), np.asarray(rig.q, float)
    a = ph.free_qadr[rig.held]
    d.qpos[:] = ph.data.qpos
    x0 = ph.data.qpos[a:a + 3].copy()
    mine = frozenset({rig.held, *inside(ph, rig.held)})
    with open_lid_margin(ph, LID_GAP_M):
        mujoco.mj_fwdPosition(ph.model, d)
        before = _pairs(ph, d, mine, allowed)
        for k in range(1, n + 1):
            pt = p + (q - p) * k / n
            r = rig.ik.solve(pt, mat, qa)
            if not r.ok:
                return True
            qa = r.q
            d.qpos[ph.arm_qadr] = qa
            d.qpos[a:a + 3] = x0 + (pt - p)
            mujoco.mj_fwdPosition(ph.model, d)
            if _pairs(ph, d, mine, allowed) - before:
                return True
    return False


def _pairs(ph, d, mine, allowed) -> set:
    """(geom, geom) pairs in contact where an arm geom meets an object outside ``mine`` and
    ``allowed``, or a geom of the held part (and what it holds: ``mine``) meets another object."""
    own, arm, out = ph.owner_l, ph.arm_geom, set()
    for g1, g2 in d.contact.geom[:d.ncon].tolist():
        o1, o2 = own[g1], own[g2]
        for a, b, ob in ((g1, g2, o2), (g2, g1, o1)):
            if ob < 0 or ob in mine or arm[b]:
                continue
            if (arm[a] and ob not in allowed) or (not arm[a] and own[a] in mine):
                out.add((g1, g2))
    return out
