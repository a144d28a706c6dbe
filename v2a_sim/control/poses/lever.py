"""Where the closed fingertips press a lid's thumb lever (for ``open``): the lever end, finger yaw and
hand lean whose press arc keeps the arm off the other objects and off the turning lid.

Each candidate of LEAN_CANDIDATES (upright, leaning about the fingers, pitched along them, turned over
the lever tip) is checked kinematically before the hand moves: IK reaches the whole arc and, on a
scratch copy of the state with the lid turned along, no arm geom meets anything but the pressed lever.
"""
from __future__ import annotations

import math

import numpy as np

from ..twin import geometry as geo
from ..twin import ik as ik_mod
from ..twin.kinematics import path_hits, scratch_data
from .lid import OPEN_GOAL, Lid, inside, lever_tip, reachable_yaw, reaches, rod_on_lever

TURN_RAD = math.pi / 6  # rad the hand may turn off the lid's axis over the lever tip (its 20 cm away from a neighbour)
TILT_RAD = 0.35  # rad the hand may lean about its fingers when pressing a lever (the wrist out beside the lid)
# last resort: the hand turned 60 degrees over the tip and pitched along its fingers, one end up: the
# hand's 20 cm then leaves the lever beside the rising lid, not along it (a pot's far lever stood
# in a wine glass beside it, its near one 23 cm from the robot base: every other pose either met
# the glass, was out of reach, or swept the hand body into the rising lid at 0.6-0.9 rad)
WIDE_TURN_RAD, WIDE_PITCHES = math.pi / 3, (0.4, -0.4, 0.6, -0.6)
# (lean, axis, turn) of the hand pressing a lever, in the order tried: upright; leaning about the fingers
# (the wrist out beside a tall lid); pitched along them (one end of the 20 cm hand up over a neighbour's
# top edge); turned over the lever tip; both
LEAN_CANDIDATES = ((0.0, "y", 0.0), (TILT_RAD, "y", 0.0), (-TILT_RAD, "y", 0.0),
                   *((p, "x", 0.0) for p in (0.15, -0.15, 0.3, -0.3, 0.45, -0.45)),
                   *((t, "y", u) for u in (TURN_RAD, -TURN_RAD) for t in (0.0, TILT_RAD, -TILT_RAD)),
                   *((p, "x", u) for u in (WIDE_TURN_RAD, -WIDE_TURN_RAD) for p in WIDE_PITCHES))


def lever_and_yaw(rig, i: int, lid: Lid, high: float) -> tuple:
    """(lever end, finger yaw, (lean, axis)): the end with the most room, then the other, at a yaw of
    the two along the lid, whose press arc keeps the arm off the other objects and off the turning
    lid, for each hand lean of LEAN_CANDIDATES in turn (the wrist, 8.8 cm off the flange axis towards
    the robot, met a 20 cm lid at the far end of the hinge: leaning about the fingers it stays beside
    the lid); else the first end whose path IK reaches, upright, else the roomier one as it is."""
    first = _lever_side(rig, i, lid)
    th = rig.ph.lid_angle(i)
    angles = [th, th, *np.arange(0.0, OPEN_GOAL, 0.15)[1:], OPEN_GOAL]
    y0 = rig.ph.obj_yaw(i)
    p = rig.ph.tcp_pos()
    turn_at = [p[0], p[1], max(p[2], high)]  # where _setup turns the hand (upright) to the yaw
    for tilt, axis, turn in LEAN_CANDIDATES:
        for side in (first, -first):
            for yaw in (y0 + turn, y0 + turn + math.pi):
                if not reaches(rig, [turn_at], ik_mod.down_mat(yaw)):
                    continue  # _setup would turn to yaw + pi, a press this check never saw (a thermos tipped)
                mat = ik_mod.down_mat(yaw, tilt, axis)
                over = rod_on_lever(lid, th, side, mat)
                path = [[over[0], over[1], high], over + [0.0, 0.0, 0.01]] + \
                    [rod_on_lever(lid, a, side, mat) for a in angles[2:]]
                if _press_clear(rig, i, path, mat, angles, side):
                    return side, yaw, (tilt, axis)
    for side in (first, -first):
        over = rod_on_lever(lid, th, side)
        path = [[over[0], over[1], high], over + [0.0, 0.0, 0.01], rod_on_lever(lid, 0.9, side),
                rod_on_lever(lid, OPEN_GOAL, side)]
        yaw = reachable_yaw(rig, rig.ph.obj_yaw(i), path, strict=True)
        if yaw is not None:
            return side, yaw, (0.0, "y")
    return first, rig.ph.obj_yaw(i), (0.0, "y")


def _press_clear(rig, i: int, path, mat, angles=None, side: float = 0.0) -> bool:
    """The closed hand in orientation ``mat`` reaches every point of ``path`` (from the current or
    the rest posture) and, through them, touches nothing but object i and what stands in it; with
    the lid set to ``angles`` (one a point), none of its geoms but the pressed lever either (the
    wrist met a 20 cm pot lid rising past 1.3 rad, which then stalled and fell back)."""
    if not all(rig.reaches(p, mat) for p in path):
        return False
    allowed = rig.allowed(i, *inside(rig.ph, i))
    if path_hits(rig, [(p, mat) for p in path], allowed, fingers=0.0) != set():
        return False
    return angles is None or not _lid_hits(rig, i, path, mat, angles, side)


def _lid_hits(rig, i: int, path, mat, angles, side: float) -> bool:
    """Whether the arm, through ``path`` (IK from the current target, else the rest posture, as the
    rig solves) with object i's lid turned to ``angles``, meets a lid geom other than the lever it
    presses: a kinematic check on path_hits' scratch copy, joint paths sampled every 0.25 rad."""
    import mujoco
    ph = rig.ph
    m, d = ph.model, scratch_data(ph)
    body = m.jnt_bodyid[m.joint(ph.twin.objects[i].lid_hinge).id]
    lever = m.geom(f"{ph.twin.objects[i].body}_lid_lever_{'l' if side > 0 else 'r'}_collision").id
    lid = set(np.nonzero(m.geom_bodyid == body)[0].tolist()) - {lever}
    arm = ph.arm_geom
    d.qpos[:] = ph.data.qpos
    d.qpos[ph.finger_qadr] = 0.0
    q, a0, qa = np.asarray(rig.q, float), ph.lid_angle(i), ph.lid_qadr[i]
    for p, a in zip(path, angles):
        r = rig.ik.solve(p, mat, q)
        r = r if r.ok else rig.ik.solve(p, mat, ik_mod.REST)
        n = max(1, int(math.ceil(float(np.max(np.abs(r.q - q))) / 0.25)))
        for t in np.arange(1, n + 1) / n:
            d.qpos[ph.arm_qadr] = q + (r.q - q) * t
            d.qpos[qa] = a0 + (a - a0) * t
            mujoco.mj_fwdPosition(m, d)
            for g1, g2 in d.contact.geom[:d.ncon].tolist():
                if (g1 in lid and arm[g2]) or (g2 in lid and arm[g1]):
                    return True
        q, a0 = np.asarray(r.q, float), a
    return False


def _lever_side(rig, i: int, lid: Lid) -> float:
    """The lever end where the hand (a 20 x 5 cm bar along the lid, over the lever tip) keeps farthest
    from the other objects' footprints (the robot's side on a tie)."""
    ph = rig.ph
    others = [k for k in range(ph.n) if k != i and k not in inside(ph, i)]

    def room(side):
        p = lever_tip(lid, 0.0, side)[:2]
        bar = [p + t * lid.ex[:2] for t in np.linspace(-geo.HAND_HALF_LEN, geo.HAND_HALF_LEN, 9)]
        free = min((geo.footprint_gap_point(ph, k, q) for k in others for q in bar), default=1.0) - 0.025
        return (round(min(free, 0.05), 2), -float(np.linalg.norm(p)))
    return max((1.0, -1.0), key=room)
