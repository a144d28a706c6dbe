"""How the hand leaves a push and rises for the next move (for ``push``): the back-off along the
stroke before the rise, and the rise itself, levelled only at its top when the hand is pitched."""
from __future__ import annotations

import math

import numpy as np

from ..poses.push_pose import Pose
from ..poses.push_way import first_hit
from ..twin import ik as ik_mod
from .lower import tilted_rise

SPEED_IN = 0.15  # m/s: the hand's moves at push height out of contact (in to the face, back off)
BACK_OFF_M, BACK_MAX_M = 0.015, 0.1  # after the stroke the hand backs off at least and at most this far
PITCHED = math.radians(5)  # a hand this far off pointing down is pitched (_rise_pitched)


def back_off(rig, i: int, u, c0, pose: Pose, mat, allowed) -> None:
    """The hand backs off along the stroke it came by (clear: it just swept there) to where it came
    down, relative to the object (at least BACK_OFF_M), so the rise neither starts in contact nor
    swings a pitched hand, which it levels, into the object: beside a kettle it caught the lid's
    thumb lever, lifted the kettle 3 cm and turned it, and the next push shoved it 3.5 cm back.
    Not past the primitive's time; at the stroke's last (steered) yaw or the checked one, whichever
    the kinematic check finds clear, else not at all (a hand turned 13 degrees while pushing a fork
    met a pot backing off 2 cm). (Not called where an upright hand has an object leaning on it:
    a mug pushed at its rim stood 14 degrees over, and let go it fell back onto its handle.)"""
    ph = rig.ph
    p = ph.tcp_pos()
    back = float((p[:2] - ph.obj_pos(i)[:2]) @ u) - float((pose.drop - c0) @ u)
    back = min(max(BACK_OFF_M, back), BACK_MAX_M)
    if rig.budget_end is not None and ph.sim_time + back / SPEED_IN + 0.4 > rig.budget_end:
        back = BACK_OFF_M
    to = p - np.array([u[0], u[1], 0.0]) * back
    for m in [x for x in (mat, pose.mat) if x is not None]:  # the last (steered) yaw was checked where it ended
        if first_hit(rig, [(to, m, allowed)]) == 1:
            rig.line(to, speed=SPEED_IN, allowed=allowed, step=0.03, mat=m)
            return


def rise_from_push(rig, zt: float, allowed) -> None:
    """Straight up to zt (IK waypoints 6 cm apart), the hand pointing down at its yaw, else at the
    nearest yaw (15-degree steps, all round) at which IK reaches every waypoint (near the base or at the far
    corners a stroke can end where the arm reaches the table but not the way up at that yaw). A hand
    still pitched from the last push rises pitched first and levels at zt (``_rise_pitched``); one
    lowered leaning rises as ``travel.rise`` takes it (``leaning_rise``)."""
    if leaning_rise(rig, zt, allowed):
        return
    _rise_pitched(rig, zt, allowed)
    p0 = rig.ph.tcp_pos()
    n = max(1, int(math.ceil(abs(zt - p0[2]) / 0.06)))
    way = [(p0[0], p0[1], p0[2] + (zt - p0[2]) * k / n) for k in range(1, n + 1)]
    for k in sorted(range(-11, 13), key=abs):
        y = rig.yaw + k * math.pi / 12
        if all(rig.reaches(w, ik_mod.down_mat(y)) for w in way):
            rig.yaw = y
            break
    rig.line([p0[0], p0[1], zt], allowed=allowed, step=0.06)


def _rise_pitched(rig, zt: float, allowed) -> None:
    """A hand left pitched by the last push (its tcp axis more than PITCHED off vertical) rises to zt
    at that pitch where IK reaches the way: levelled on the way up from a chained push's back-off,
    joint-space interpolation swung the fingertips 2.3 cm forward into an 8 cm soda can and
    knocked it over (the levelling at zt swings them only about the tcp, above the object)."""
    mat = rig.ik.fk(rig.q)[1]
    p0 = rig.ph.tcp_pos()
    if mat[2, 2] < -math.cos(PITCHED) or zt <= p0[2] + 1e-3:
        return
    n = max(1, int(math.ceil((zt - p0[2]) / 0.03)))
    way = [(p0[0], p0[1], p0[2] + (zt - p0[2]) * k / n) for k in range(1, n + 1)]
    if all(rig.reaches(w, mat) for w in way):
        rig.line([p0[0], p0[1], zt], allowed=allowed, step=0.03, mat=mat)


def leaning_rise(rig, zt: float, allowed) -> bool:
    """A hand lowered leaning (the descent's tilted straddle, ``rig.tilt``) rises the way
    ``travel.rise`` takes it (``lower.tilted_rise``: the lean held beside the obstacle, levelled on
    the way up, the waypoints checked first); True when it did.  The push's own straight rise
    levels the hand at once: beside glass4 the levelling wrist swung into a thermos's lid lever
    15 cm up, which the leaning descent had cleared."""
    if not rig.tilt:
        return False
    tilted_rise(rig, allowed, zt, 0.45)
    return True
