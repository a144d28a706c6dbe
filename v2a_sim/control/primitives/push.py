"""The push controller: ``move::<dir>`` with the hand lowered next to an object.

The closed fingers come down behind the object and push it one engine step along the direction
in a closed loop that steers through the object's centre back onto the line; the yaw, height and
tilt of the hand and where it comes down are chosen so that every link stays clear of the other
objects along the stroke (a kinematic check on a scratch state) and the object does not tip.

The pose search is in :mod:`.push_pose`, the heights and pitches that would tip the object in
:mod:`.tipping`, the back-off and the rise in :mod:`.push_lift`; this module has the stroke, its
steering and the verdict.
"""
from __future__ import annotations

import math

import numpy as np

from ..constants import STEP, in_workspace
from ..errors import FailCode, PhysFail
from ..poses.descent import CHECK_MARGIN
from ..poses.push_pose import PUSH_GAP, Pose, find_push_pose, hand_mat
from ..poses.push_way import first_hit
from ..poses.tipping import base_lever, flat, slender
from ..twin import geometry as geo
from .push_lift import SPEED_IN, back_off, rise_from_push

SPEED_PUSH = 0.08  # m/s in contact (SPEED_IN: to just short of the face)
SPEED_SLENDER, NARROW_FOOT = 0.03, 0.02  # m/s in contact with a slender part whose foot reaches less than 2 cm
# ahead of its centre of mass (glass3 pushed on a free table at 4 yaws, 3 sizes, 4 ways: upright 29/48 at 8 cm/s,
# 43 at 6, 47 at 3)
STROKE_SLOW_M, TIME_RESERVE_S = 0.13, 0.4  # the slow stroke's length and the time kept for the settle after it
CENTRE_GAIN, CENTRE_MAX = 0.5, 0.004  # per closed-loop step: that share of the hand's offset, at most 4 mm
GOAL_ALONG, GOAL_ASIDE, AT_M = 0.03, 0.015, 0.03  # ``push_aim``: a step's start moved at most this far to the
# last push's target, which must lie within AT_M (facts.AT_M: a push lands within 3 cm of its step)
LEANING_UP = math.cos(math.radians(3))  # no back-off with an upright object leaning on the hand more than this
SEG_S = 0.1  # seconds per closed-loop step (the object is read, the hand re-aimed)
TIPPED_UP = 0.9  # the up axis' z below this (26 deg): fallen over, as fill's not_upright has it
LOOK = 0.04  # steer at the push line this far ahead of the object
TURN_MAX = math.radians(15)  # the hand turns at most this much off its checked yaw while steering
STROKE_MAX = PUSH_GAP + STEP + 0.05  # the hand goes at most this far past the start, or
ENGAGED_M, STROKE_ON = 0.003, STEP + 0.03  # this far past where the object had first moved 3 mm (the fingers
# passed over a pan's 15 cm handle and met its body where 1.5 cm of the stroke were left)


def riders(ph, i: int) -> set:
    """Objects resting on or in object i (off the table, over its footprint)."""
    return {k for k in range(ph.n) if k != i and ph.obj_pos(k)[2] > 0.004
            and geo.inside_footprint(ph, i, ph.obj_pos(k)[:2])}


def _glide(rig, q, ticks: int, allowed) -> None:
    """Joint targets along a straight line to ``q`` at constant speed, led by the servos' lag (so
    consecutive glides make one continuous motion, not a stop at every waypoint)."""
    ph, q0 = rig.ph, rig.q.copy()
    lead = np.minimum(rig.servo_lag / (ticks * ph.dt_tick), 0.5)
    for k in range(1, ticks + 1):
        ph.set_arm_ctrl(q0 + (q - q0) * (k / ticks + lead))
        rig.tick(1, allowed)
    rig.q = np.asarray(q, float).copy()


def _steer_yaw(yaw0: float, u, a) -> float:
    """The hand yaw that turns its leading flat face square to the aim a (a flat face pushes along its
    normal, wherever it meets a round part): the fingers across the push or along it; within
    TURN_MAX of the chosen yaw (its clearance was checked); a hand at a slant leads with an edge
    and keeps its yaw."""
    c = abs(math.cos(yaw0) * u[0] + math.sin(yaw0) * u[1])  # finger axis against the push
    if c < 0.5:
        want = math.atan2(a[1], a[0]) + math.pi / 2
    elif c > 0.85:
        want = math.atan2(a[1], a[0])
    else:
        return yaw0
    d = (want - yaw0 + math.pi / 2) % math.pi - math.pi / 2
    return yaw0 + max(-TURN_MAX, min(TURN_MAX, d))


def run_stroke(rig, i: int, c0, u, start, pose: Pose, allowed, ride, aim0) -> np.ndarray:
    """Closed loop: every SEG_S the object is read, and the hand moves on towards a point LOOK
    ahead on the push line with its face turned square to that aim (a flat face pushes along its
    normal: a drifted object is steered back) and moved across onto the line through the object's
    centre along that aim (a wine glass drifting aside slid off the face's end while the hand
    went on straight), the fingers' leading point on that line (``_lead_offset``), until the object
    has gone one step from ``aim0`` (``push_aim``) or the hand its whole stroke (counted on from where
    the object first moved). The hand glides at a constant speed in contact (stop-and-go shoved light
    glasses over)."""
    ph = rig.ph
    n, mat = np.array([-u[1], u[0]]), pose.mat
    hand = start + u * (PUSH_GAP - 0.012)
    e0 = float((start - c0) @ n)  # a stroke off the centre line keeps its offset
    rig.line([hand[0], hand[1], pose.z], speed=SPEED_IN, allowed=allowed, step=0.03, mat=pose.mat)
    ticks = max(1, int(round(SEG_S / ph.dt_tick)))
    left = math.inf if rig.budget_end is None else rig.budget_end - ph.sim_time - TIME_RESERVE_S
    speed, engaged = _stroke_speed(ph, i, u, left), False
    pts = geo.body_points(ph, i)
    extra = max(0.0, float((aim0 - c0) @ u))  # the step's target lies this much farther than one step
    limit = STROKE_MAX + extra
    reach = float(np.max(np.linalg.norm(pts[:, :2] - c0, axis=1))) if len(pts) else 0.05
    for k in range(40 if speed == SPEED_PUSH else max(1, int(min(left, 6.0) / SEG_S))):
        c = ph.obj_pos(i)[:2]
        if not engaged and float(np.linalg.norm(c - c0)) >= ENGAGED_M:
            engaged, limit = True, max(limit, float((hand - start) @ u) + STROKE_ON + extra)
        if float((c - aim0) @ u) >= STEP - 0.004 or float((hand - start) @ u) >= limit - 1e-9:
            break
        _check_blocked(ph, i, ride)
        a = u * LOOK - n * float((c - aim0) @ n)
        a /= np.linalg.norm(a)
        m = np.array([-a[1], a[0]])
        lead = _lead_offset(ph, a, m, c, ph.obj_pos(i)[2] + ph.height[i], reach)
        e = float((hand - c) @ m) + lead - e0  # the hand's leading point off the object's line along the aim
        hand = hand - m * max(-CENTRE_MAX, min(CENTRE_MAX, CENTRE_GAIN * e))
        hand = hand + a * speed * SEG_S * min(1.0, (k + 1) / 3)  # speed ramped up over three steps
        hand = start + u * min(float((hand - start) @ u), limit) + n * float((hand - start) @ n)
        p, m_next = steer_pose(rig, hand, start, u, a, pose, allowed)
        if p is None:  # every next pose would touch a neighbour: the push ends here, judged by how far it went
            break
        hand = np.asarray(p[:2])
        try:
            q = rig.solve(p, m_next)
        except PhysFail:  # out of the arm's reach: the push ends here, judged by how far the object went
            break
        _glide(rig, q, ticks, allowed)
        mat = m_next
    ph.set_arm_ctrl(rig.q)
    _check_blocked(ph, i, ride)
    return mat


def push_aim(rig, i: int, c0, u) -> np.ndarray:
    """Where this step starts from: where the last push of object i meant to leave it (the engine's
    position of it), moved at most GOAL_ALONG along u and GOAL_ASIDE across from its simulated
    position c0, or c0 itself when that lies farther than AT_M off (something else moved it).
    Each push lands within a few millimetres along and up to 2 cm aside of its own target; aimed
    from its simulated start, the errors of a chain of pushes add up (a spoon pushed right, behind,
    behind stood 2.7 cm nearer the workspace's edge than the engine had it, and the third push
    would have left the workspace)."""
    last = rig.push_goals.get(i)
    if last is None or float(np.linalg.norm(np.asarray(last) - c0)) > AT_M:
        return np.asarray(c0, float).copy()
    n, off = np.array([-u[1], u[0]]), np.asarray(last) - c0
    along = max(-GOAL_ALONG, min(GOAL_ALONG, float(off @ u)))
    aside = max(-GOAL_ASIDE, min(GOAL_ASIDE, float(off @ n)))
    return c0 + u * along + n * aside


def _stroke_speed(ph, i: int, u, left: float) -> float:
    """SPEED_PUSH, or for a slender part on a narrow foot SPEED_SLENDER, faster where the primitive's
    time left (s) would not hold the whole stroke at that speed."""
    if not (slender(ph, i) and base_lever(ph, i, u) < NARROW_FOOT):
        return SPEED_PUSH
    return min(SPEED_PUSH, max(SPEED_SLENDER, STROKE_SLOW_M / max(left, 1e-3)))


def _lead_offset(ph, a, m, c, ztop: float, reach: float) -> float:
    """Lateral offset (along m) from the tcp of the closed fingers' leading point along the aim a,
    below the object's top and within its reach of the line through its centre c: the middle of the
    leading edge of a hand square to the aim, the leading corner of a slanted one (a glass pushed by
    a slanted face slides along it, away from that corner, off the face's end, and fell over); 0 (the
    tcp) where the hand body leads there (the body's face pushes: a blender steered onto a finger
    corner turned 4.6 cm aside)."""
    import mujoco
    d, mdl, tcp = ph.data, ph.model, ph.tcp_pos()[:2]

    def near(p):
        p = p[p[:, 2] <= ztop][:, :2]
        return p[np.abs((p - c) @ m) <= reach] - tcp
    gs = [g for g in np.nonzero(ph.finger_side)[0] if mdl.geom_contype[g] and mdl.geom_type[g] == 6]
    p = near(np.concatenate([_box_corners(mdl, d, g) for g in gs]))
    if len(p) == 0:
        return 0.0
    ahead = p @ a
    body = near(_box_corners(mdl, d, mujoco.mj_name2id(mdl, mujoco.mjtObj.mjOBJ_GEOM, "hand_collision")))
    if len(body) and float(np.max(body @ a)) >= ahead.max() - 0.002:
        return 0.0
    lat = p[ahead >= ahead.max() - 0.002] @ m
    return float((lat.min() + lat.max()) / 2.0)


def _box_corners(mdl, d, g: int) -> np.ndarray:
    v = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * mdl.geom_size[g]
    return d.geom_xpos[g] + v @ d.geom_xmat[g].reshape(3, 3).T


def steer_pose(rig, hand, start, u, a, pose: Pose, allowed) -> tuple:
    """The next stroke pose: the steered point with the hand turned to the aim, else with the
    checked yaw, else back on the checked push line with the checked yaw (a hand steering aside
    after a drifting box swept its end into a wine glass beside the line); each checked
    kinematically against the neighbours first."""
    line = start + u * float((hand - start) @ u)
    cands = [((hand[0], hand[1], pose.z), hand_mat(_steer_yaw(pose.yaw, u, a), pose.tilt, pose.roll)),
             ((hand[0], hand[1], pose.z), pose.mat), ((line[0], line[1], pose.z), pose.mat)]
    tries = [(c, m) for m in (CHECK_MARGIN, 0.0) for c in cands[:2]] + [(cands[2], CHECK_MARGIN)]
    for (p, mat), m in tries:  # steered CHECK_MARGIN clear first (servo lag), then clear
        if first_hit(rig, [(p, mat, allowed)], margin=m) == 1:
            return p, mat
    if first_hit(rig, [(*cands[-1], allowed)]) == 0:  # not even the checked line is clear (the stroke ran past
        return None, None  # the pose search's 15 cm: a knife turning broadside; or no pose was clear)
    return cands[-1]


def _check_blocked(ph, i: int, ride) -> None:
    hit = ph.object_touches(i) - {-2} - ride
    if hit:
        raise PhysFail(FailCode.BLOCKED, f"pushed object {i} ran into object(s) {sorted(hit)}")


def push(rig, d: str, u: np.ndarray) -> dict:
    ph = rig.ph
    if rig.held >= 0:
        raise PhysFail(FailCode.GRIPPER_FULL, f"the gripper holds object {rig.held}; pushing would drag it")
    i = rig.where
    if i < 0:
        raise PhysFail(FailCode.NO_OBJECT, "the hand is not next to an object")
    c0, up0 = ph.obj_pos(i), ph.obj_up(i)
    if c0[2] > 0.01:
        raise PhysFail(FailCode.NOT_ON_TABLE, f"object {i} does not stand on the table")
    aim0 = push_aim(rig, i, c0[:2], u)
    if not in_workspace(aim0 + STEP * u):
        raise PhysFail(FailCode.OUT_OF_REACH, f"pushing object {i} {d} leaves the workspace")
    rig.avoid = frozenset()
    ride = riders(ph, i)
    allowed = rig.allowed(i, *ride)
    back = geo.radius_towards(ph, i, c0[:2] - u) + PUSH_GAP
    start = c0[:2] - u * back
    zt = max(c0[2] + ph.height[i] + 0.05, ph.tcp_pos()[2])  # 3 cm: a thermos's top met the pitching hand
    rise_from_push(rig, zt, allowed)
    ph.set_fingers(0.0)
    pose = find_push_pose(rig, i, start, u, ride, allowed, zt)
    if not pose.clear:
        rig.notes.append("no push pose with a clear path; the one that goes farthest")
    if pose.travel > zt + 1e-6:  # over a tall neighbour: up first (push_pose.travel_z)
        zt = pose.travel
        rise_from_push(rig, zt, allowed)
    rig.yaw, rig.tilt = pose.yaw, pose.roll  # a side lean is kept up to the rise (push_way.side_leans)
    ph.set_fingers(pose.fingers)
    rig.go(ph.tcp_pos(), pose.mat, allowed=allowed)  # turn and pitch up here, clear of the object
    rig.line([pose.drop[0], pose.drop[1], zt], allowed=allowed, step=0.06, mat=pose.mat)
    rig.line([pose.drop[0], pose.drop[1], pose.z], allowed=allowed, step=0.06, mat=pose.mat)
    start = pose.start
    # from the side: in at push height (the checked way)
    if abs(float((pose.drop - start) @ np.array([-u[1], u[0]]))) > 1e-6:
        rig.line([start[0], start[1], pose.z], speed=SPEED_IN, allowed=allowed, step=0.03, mat=pose.mat)
    mat = run_stroke(rig, i, c0[:2], u, start - u * pose.close, pose, allowed, ride, aim0)  # close-in: as from PUSH_GAP
    if pose.tilt or ph.obj_up(i) >= LEANING_UP or flat(ph, i):
        back_off(rig, i, u, c0[:2], pose, mat, allowed)
    rig.tick(15, allowed)
    moved = ph.obj_pos(i)[:2] - c0[:2]
    along, side = float(moved @ u), float(abs(moved @ np.array([-u[1], u[0]])))
    rig.xy = tuple(ph.obj_pos(i)[:2])
    if not (0.06 <= along <= 0.14 and side <= 0.04):
        raise PhysFail(FailCode.PUSH_FAILED,
                       f"object {i} moved {along * 100:.1f} cm along {d}, {side * 100:.1f} cm aside")
    if ph.obj_up(i) < min(TIPPED_UP, up0 - 0.05):  # slid, the spec says; one that fell over did not
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, ph.obj_up(i)))))
        raise PhysFail(FailCode.PUSH_FAILED, f"object {i} tipped over ({tilt:.0f} deg from upright) while pushed {d}")
    rig.push_goals[i] = tuple(aim0 + STEP * u)
    out = {"moved_m": [round(along, 4), round(side, 4)], "push": [round(math.degrees(pose.tilt)), round(pose.z, 4)]}
    if pose.fingers:
        out["straddle_m"] = round(2 * pose.fingers, 3)  # the fingers' opening round a handle
    return out
