"""Controllers of ``open`` and ``close``: the lid turned on its hinge by the fingertips, through contact.

The hand keeps pointing down with its fingers closed (one 34 x 20 mm fingertip);
only the tcp position is commanded (IK at a fixed yaw), so the wrist never
runs out of range.  A pointing-down hand can press a lid only down or
sideways, so the twin's lid carries what such a hand can work
(``sim.objects``): a thumb lever beside each end of the hinge, behind it,
and a tab on the free edge.

- ``open``: the fingertips press the lever tip down round the hinge, in
  closed loop on the measured hinge angle (the commanded lever angle runs at
  most ``LAG`` ahead), past the vertical to ``OPEN_GOAL``; they hold it while
  the lid settles on its stop (1.70 rad), lift off and return over the object.
- ``close``: the fingertips come down behind the leaning lid and push the
  tab's tip back over the vertical to ``CLOSE_GOAL``; the lid falls shut on its
  damped hinge.

The verdicts are read from the hinge joint; the preconditions mirror the
engine's (hand lowered next to the object, gripper empty, a lid, not already
open / closed).  After either, the hand hovers over the object again, lowered.
docs/control.md (*Lids*) says why (suction turning the wrist, a knob pinch and
a tab pushed towards the hinge failed) and what was measured.

The lid's geometry and the hand's reach are in :mod:`..poses.lid`, the lever press's
pose search in :mod:`.lever`, a held part's yaw over an open lid in :mod:`.lid_clear`.
"""
from __future__ import annotations

import math

import numpy as np

from ...sim import objects as objects_mod
from ..constants import FINGER_HALF_OPEN, FINGER_OPEN
from ..errors import FailCode, PhysFail
from ..motion.guards import lowered_empty
from ..poses.descent import HOVER, open_lid_geoms
from ..poses.lever import lever_and_yaw
from ..poses.lid import (
    CLEAR,
    CLOSE_GOAL,
    CLOSED_RAD,
    OPEN_GOAL,
    OPEN_RAD,
    RISE_STEP,
    TIP_BELOW_TCP,
    Lid,
    inside,
    lid_of,
    lid_point,
    over_lid,
    reachable_yaw,
    reaches,
    rise_from,
    rod_on_lever,
    rod_tcp,
)
from ..registry import controller
from ..twin import ik as ik_mod
from ..twin.kinematics import path_hits
from .turns import turn_to

PRESS_STEPS = 3  # steps pressing before the fingertips move along the arc
STEP_RAD = 0.08  # the commanded angle's advance per control step (about 1 rad/s)
DEPTH = 0.002  # how far inside the pushed face the rod is commanded (the push)
COMPLIANCE = 0.3  # arm servo gain scale while turning a lid
LAG = 0.25  # rad the commanded lever angle may run ahead of the measured one
HAND_ABOVE_TCP = 0.046  # the hand body's underside above the tcp (its box spans 0.045-0.103 m)
FREE_SPEED = 0.8  # m/s of the hand's moves clear of the lid
PUSH_SPEED = 0.15  # m/s of the rod while it turns a lid
CLOSE_LAG = 0.15  # as LAG, for the push that closes a lid
SETTLE_STEPS = 40  # at most 40 x 4 ticks for a lid to fall shut
HOLD_TICKS = 12  # ticks the rod keeps the lever down at the end of an opening
MAX_PUSHES = 60  # closed-loop steps per turn (bounded; each about 40-70 ms)
# Past the vertical a lever pointing down is turned by pushing its tip sideways, which slides the
# object (a 20 cm pot slid 10 cm, and the rod, chasing the moving hinge, pushed the lid back shut):
# once the lid has been OVER_RAD past the vertical and the object slides SLIDE_M or the lid turns
# BACK_RAD back, the push stops there.
OVER_RAD, SLIDE_M, BACK_RAD = 0.05, 0.003, 0.02


def _setup(rig, i: int, z: float, yaw: float | None = None):
    """Up to tcp height ``z`` as the hand is (fingers around a part stay open), then fingers closed and
    the hand's long axis along the hinge (its 20 mm side faces the lid's arc).  What rests in the
    object (a part just released into it) may be touched on the way."""
    ph = rig.ph
    allowed = rig.allowed(i, *inside(ph, i))
    p = ph.tcp_pos()
    if p[2] < z:
        rig.line([p[0], p[1], z], speed=FREE_SPEED, allowed=allowed, step=0.06)
    ph.set_fingers(0.0)
    turn_to(rig, ph.obj_yaw(i) + math.pi / 2 if yaw is None else yaw, allowed, exact=yaw is not None)
    return allowed, ik_mod.down_mat(rig.yaw)


def _follow(rig, i: int, goal: float, target, mat, allowed, lag: float, sign: float) -> float:
    """The rod to ``target(lid, a)`` (a point DEPTH inside the face it pushes) with ``a`` ramped towards
    ``goal`` by STEP_RAD a step, never more than ``lag`` ahead of the measured hinge angle: the rod
    slides along the face as it presses, and its friction helps turn the lid.  ``sign``: the way it
    turns the lid (+1 opening, -1 closing), fixed by the primitive: a lid that fell shut while the
    hand came round reads below CLOSE_GOAL, and a direction taken from the angle then pushed the
    tab of the shut lid open for 60 steps (the primitive ran past 6 s).  Returns the angle."""
    ph = rig.ph
    th = ph.lid_angle(i)
    a = th
    start, best = ph.obj_pos(i)[:2], sign * th
    ph.set_arm_stiffness(COMPLIANCE)  # DEPTH then presses with about 1 N, not the stiff arm's 30
    try:
        for k in range(MAX_PUSHES):
            th = ph.lid_angle(i)
            if sign * (th - goal) >= 0:
                break
            best = max(best, sign * th)
            if best - sign * math.pi / 2 > OVER_RAD and (np.linalg.norm(ph.obj_pos(i)[:2] - start) > SLIDE_M
                                                         or sign * th < best - BACK_RAD):
                break  # past the vertical the lid's weight carries it; pressing on only slides the object
            slow = 0.5 if abs(th - math.pi / 2) < 0.35 else 1.0  # gently over the vertical
            a = a + sign * STEP_RAD * slow * (k >= PRESS_STEPS)  # press first, then carry the lid along
            a = th + sign * min(max(sign * (a - th), 0.0), lag)
            rig.go(target(lid_of(ph, i), a), mat, speed=PUSH_SPEED, allowed=allowed, settle=1, tol=None)
    finally:
        ph.set_arm_stiffness(1.0)
    return ph.lid_angle(i)


def _hover(rig, i: int, allowed, high: float, yaw: float, mat=None) -> None:
    """Up to ``high``, back over the object's centre at finger yaw ``yaw`` (the one move::down chose)
    with the fingers open, lowered to where move::down leaves an empty hand, or higher, so that the
    hand passes over a lid standing open at the hinge."""
    ph = rig.ph
    c = ph.obj_pos(i)
    lid = lid_of(ph, i)
    z = c[2] + ph.height[i] + HOVER
    if ph.lid_angle(i) > OPEN_RAD:
        z = max(z, lid.hinge[2] + lid.length + 0.01 - HAND_ABOVE_TCP)
    p = ph.tcp_pos()
    mat = ik_mod.down_mat(rig.yaw) if mat is None else mat  # a tilted hand rises tilted, then turns upright
    # else upright, at either yaw: a hand pitched over a lever near the robot base could not rise
    # tilted (7 mm short), and one over a kettle at 34 cm not at the yaw it pressed at
    k, q = rise_from(rig, i, p, c, high, [mat, ik_mod.down_mat(rig.yaw), ik_mod.down_mat(rig.yaw + math.pi)],
                      allowed)
    mat, rig.yaw = (mat, rig.yaw) if k == 0 else (ik_mod.down_mat(rig.yaw + math.pi * (k == 2)),
                                                   rig.yaw + math.pi * (k == 2))
    if q is not p:
        rig.line(q, speed=0.2, allowed=allowed, step=0.03, mat=mat)
        p = q
    if p[2] < high:
        rig.line([p[0], p[1], high], speed=FREE_SPEED, allowed=allowed, step=RISE_STEP, mat=mat)
    rig.go([c[0], c[1], high], mat, allowed=allowed)
    turn_to(rig, _hover_yaw(rig, i, allowed, [[c[0], c[1], zz] for zz in np.linspace(high, z, 3)], yaw), allowed,
            exact=True)
    ph.set_fingers(FINGER_HALF_OPEN)
    rig.line([c[0], c[1], z], speed=FREE_SPEED, allowed=allowed, step=0.06, mat=ik_mod.down_mat(rig.yaw))


def _hover_yaw(rig, i: int, allowed, path, yaw: float) -> float:
    """``yaw``, or else the finger yaw along the hinge, whichever keeps the open fingers coming down
    ``path`` off the lid when it stands open (on a thermos the fingers across the hinge came down on
    its leaning lid and tipped the tall body over); ``yaw`` when neither does."""
    forbid = open_lid_geoms(rig.ph, i)
    if not forbid:
        return yaw
    for y in (yaw, rig.ph.obj_yaw(i) + math.pi / 2):
        y = rig.near_yaw(y)
        for yy in (y, y + math.pi if y < rig.yaw else y - math.pi):
            poses = [(p, ik_mod.down_mat(yy)) for p in path]
            if path_hits(rig, poses, allowed, fingers=FINGER_OPEN, forbid=forbid) == set():
                return yy
    return yaw


def push_open(rig, i: int) -> float:
    """The fingertips press a thumb lever's tip down round the hinge until the lid passes OPEN_GOAL."""
    ph = rig.ph
    yaw0 = rig.yaw
    lid = lid_of(ph, i)
    high = lid.hinge[2] + lid.lever_len + lid.thick + lid.tab_h + CLEAR + TIP_BELOW_TCP
    side, yaw, (tilt, axis) = lever_and_yaw(rig, i, lid, high)
    th0 = ph.lid_angle(i)
    allowed, _ = _setup(rig, i, high, yaw)
    mat = ik_mod.down_mat(rig.yaw, tilt, axis)
    over = rod_on_lever(lid, th0, side, mat)
    rig.go([over[0], over[1], high], mat, allowed=allowed)
    rig.line(over + [0.0, 0.0, 0.01], allowed=allowed, step=0.04, mat=mat)
    th = _follow(rig, i, OPEN_GOAL, lambda lid, a: rod_on_lever(lid, a, side, mat) - [0.0, 0.0, DEPTH],
                 mat, allowed, LAG, 1.0)
    rig.tick(HOLD_TICKS, allowed)  # the rod holds the lever down while the lid settles on its stop
    p = ph.tcp_pos()
    # off the lever: straight up, else also 2 cm away from the robot's base (a hand pitched over a
    # pot's lever 27 cm from the base could not rise straight: 7 mm short), as it is or upright
    out = np.array([p[0], p[1], 0.0]) / max(float(np.linalg.norm(p[:2])), 1e-6)
    lifts = [(m, p + [0.0, 0.0, 0.03] + d * out) for d in (0.0, 0.02) for m in (mat, ik_mod.down_mat(rig.yaw))]
    mat, up = next((c for c in lifts if reaches(rig, [c[1]], c[0])), lifts[0])
    rig.line(up, speed=0.2, allowed=allowed, step=0.03, mat=mat)
    _hover(rig, i, allowed, over_lid(lid), yaw0, mat)
    return th


def push_closed(rig, i: int) -> float:
    """The fingertips behind the leaning lid's tab tip push it back over the vertical to CLOSE_GOAL;
    the lid falls shut on the (damped) hinge.  A lid already past the vertical and falling (a part
    lowered in knocked it off its stop) is not pushed: the hand waits for it."""
    ph = rig.ph
    yaw0 = rig.yaw
    lid = lid_of(ph, i)
    th = ph.lid_angle(i)
    high = over_lid(lid)
    if _falling_shut(ph, i):
        allowed = rig.allowed(i, *inside(ph, i))
    else:
        allowed, th = _push_back(rig, i, lid, high)
    _settle(rig, i, allowed)
    _hover(rig, i, allowed, high, yaw0)
    return th


def _falling_shut(ph, i: int) -> bool:
    """The lid below CLOSE_GOAL, or past the vertical towards shut and turning that way."""
    th = ph.lid_angle(i)
    return th <= CLOSE_GOAL or (th < math.pi / 2 and _hinge_vel(ph, i) < -0.05)


def _hinge_vel(ph, i: int) -> float:
    m = ph.model
    return float(ph.data.qvel[m.jnt_dofadr[m.joint(ph.twin.objects[i].lid_hinge).id]])


def _push_back(rig, i: int, lid: Lid, high: float) -> tuple:
    """(allowed, pushed angle): the rod comes down behind the tab's tip and pushes it to CLOSE_GOAL,
    then backs off; when the lid falls shut while the hand turns to its yaw, it stops there."""
    ph = rig.ph
    w = lid.thick + lid.tab_h

    def target(lid, a):  # the rod's pushing face DEPTH into the tab's tip face, its bottom 8 mm below
        t = lid_point(lid, a, lid.length - objects_mod.TAB_T / 2, w - DEPTH)
        return rod_tcp(lid, t + np.array([0.0, 0.0, -0.008]), 1.0)
    th0 = ph.lid_angle(i)
    start = target(lid, th0) - 0.015 * lid.ex
    yaw0_ = ph.obj_yaw(i) + math.pi / 2
    over = _over_start(rig, lid, th0, start, high, yaw0_)
    yaw = reachable_yaw(rig, yaw0_, [start, target(lid, CLOSE_GOAL), [*start[:2], over]])
    allowed, mat = _setup(rig, i, high, yaw)
    if _falling_shut(ph, i):
        return allowed, ph.lid_angle(i)
    rig.go([start[0], start[1], over], mat, allowed=allowed)
    rig.line(start, allowed=allowed, step=0.04, mat=mat)
    th = _follow(rig, i, CLOSE_GOAL, target, mat, allowed, CLOSE_LAG, -1.0)
    p = ph.tcp_pos()
    rig.line(p - 0.03 * lid.ex + [0.0, 0.0, 0.02], allowed=allowed, step=0.05, mat=mat)  # back off; it falls
    return allowed, th


def _settle(rig, i: int, allowed) -> None:
    """Wait (at most SETTLE_STEPS x 4 ticks) until the lid is down and still."""
    ph = rig.ph
    for _ in range(SETTLE_STEPS):
        rig.tick(4, allowed)
        if ph.lid_angle(i) < CLOSED_RAD and abs(_hinge_vel(ph, i)) < 0.05:
            break


def _over_start(rig, lid: Lid, th: float, start, high: float, yaw: float) -> float:
    """tcp height from which the rod goes over the leaning lid to ``start`` behind it: ``high`` (clear
    of the lid at any angle), else the highest reachable one in 1 cm steps down to half CLEAR over
    the lid's top as it leans at ``th`` (a kettle 79 cm out from the robot: 34 cm was 11 mm out of
    reach, 30 cm was not)."""
    top = max(lid_point(lid, th, u, w)[2] for u in (0.0, lid.length) for w in (0.0, lid.thick + lid.tab_h))
    floor = top + CLEAR / 2 + TIP_BELOW_TCP
    for z in [high, *np.arange(high - 0.01, floor, -0.01)]:
        if any(reaches(rig, [[start[0], start[1], z], start], ik_mod.down_mat(y)) for y in (yaw, yaw + math.pi)):
            return float(z)
    return high


def _lid(rig) -> int:
    i = lowered_empty(rig)
    if not rig.ph.twin.objects[i].lid_hinge:
        raise PhysFail(FailCode.NO_LID, f"object {i} has no lid")
    return i


@controller("open")
def open_(rig, _=None) -> dict:
    i = _lid(rig)
    if rig.ph.lid_angle(i) > OPEN_RAD:
        raise PhysFail(FailCode.ALREADY_OPEN, f"object {i} is already open")
    pushed = push_open(rig, i)
    a = rig.ph.lid_angle(i)
    if a < OPEN_RAD:
        raise PhysFail(FailCode.LID_STUCK, f"the lid of object {i} fell back to {a:.2f} rad (pushed to {pushed:.2f})")
    return {"hinge_rad": round(a, 3), "pushed_rad": round(pushed, 3)}


@controller("close")
def close(rig, _=None) -> dict:
    i = _lid(rig)
    if rig.ph.lid_angle(i) < CLOSED_RAD:
        raise PhysFail(FailCode.ALREADY_CLOSED, f"object {i} is already closed")
    pushed = push_closed(rig, i)
    a = rig.ph.lid_angle(i)
    if a > CLOSED_RAD:
        raise PhysFail(FailCode.LID_STUCK, f"the lid of object {i} stopped at {a:.2f} rad (pushed to {pushed:.2f})")
    return {"hinge_rad": round(a, 3), "pushed_rad": round(pushed, 3)}
