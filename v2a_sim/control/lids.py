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
  the lid settles on its stop (1.85 rad), lift off and return over the object.
- ``close``: the fingertips come down behind the leaning lid and push the
  tab's tip back over the vertical to ``CLOSE_GOAL``; the lid falls shut on its
  damped hinge.

The verdicts are read from the hinge joint; the preconditions mirror the
engine's (hand lowered next to the object, gripper empty, a lid, not already
open / closed).  After either, the hand hovers over the object again, lowered.
docs/control.md (*Lids*) says why (suction turning the wrist, a knob pinch and
a tab pushed towards the hinge failed) and what was measured.
"""
from __future__ import annotations

import math
from contextlib import contextmanager
from typing import NamedTuple

import numpy as np

from v2a_sim.sim import objects as objects_mod

from . import ik as ik_mod
from .hands import _lowered_empty
from .descent import HOVER
from .moves import controller
from .rig import PhysFail

OPEN_RAD, CLOSED_RAD = 1.0, 0.15  # hinge angle past which a lid counts as open / closed
OPEN_GOAL, CLOSE_GOAL = 1.78, 1.30  # push until the hinge reads this (the open stop is 1.85)
PRESS_STEPS = 3  # steps pressing before the fingertips move along the arc
STEP_RAD = 0.08  # the commanded angle's advance per control step (about 1 rad/s)
DEPTH = 0.002  # how far inside the pushed face the rod is commanded (the push)
COMPLIANCE = 0.3  # arm servo gain scale while turning a lid
ROD_HALF = 0.010  # half thickness of the closed fingers along the hand's x axis
ROD_LONG = 0.017  # half length of the closed finger pair along the closing axis
LEVER_OVERLAP = 0.010  # the fingertips reach this far past the lever tip, towards the hinge
LAG = 0.25  # rad the commanded lever angle may run ahead of the measured one
TIP_BELOW_TCP = 0.009  # fingertips below the tcp
HAND_ABOVE_TCP = 0.046  # the hand body's underside above the tcp (its box spans 0.045-0.103 m)
FREE_SPEED = 0.8  # m/s of the hand's moves clear of the lid
CLEAR = 0.03  # the rod's clearance above the lid and tab when it moves over them
PUSH_SPEED = 0.15  # m/s of the rod while it turns a lid
CLOSE_LAG = 0.15  # as LAG, for the push that closes a lid
SETTLE_STEPS = 40  # at most 40 x 4 ticks for a lid to fall shut
HOLD_TICKS = 12  # ticks the rod keeps the lever down at the end of an opening
LID_MARGIN_M = 0.012  # m: what a kinematic check keeps the arm off an open lid (open_lid_margin)
MAX_PUSHES = 60  # closed-loop steps per turn (bounded; each about 40-70 ms)
# Past the vertical a lever pointing down is turned by pushing its tip sideways, which slides the
# object (a 20 cm pot slid 10 cm, and the rod, chasing the moving hinge, pushed the lid back shut):
# once the lid has been OVER_RAD past the vertical and the object slides SLIDE_M or the lid turns
# BACK_RAD back, the push stops there.
OVER_RAD, SLIDE_M, BACK_RAD = 0.05, 0.003, 0.02
TURN_RAD = math.pi / 6  # rad the hand may turn off the lid's axis over the lever tip (its 20 cm away from a neighbour)
TILT_RAD = 0.35  # rad the hand may lean about its fingers when pressing a lever (the wrist out beside the lid)
# (lean, axis, turn) of the hand pressing a lever, in the order tried: upright; leaning about the fingers
# (the wrist out beside a tall lid); pitched along them (one end of the 20 cm hand up over a neighbour's
# top edge); turned over the lever tip; both
LEAN_CANDIDATES = ((0.0, "y", 0.0), (TILT_RAD, "y", 0.0), (-TILT_RAD, "y", 0.0),
                   *((p, "x", 0.0) for p in (0.15, -0.15, 0.3, -0.3, 0.45, -0.45)),
                   *((t, "y", u) for u in (TURN_RAD, -TURN_RAD) for t in (0.0, TILT_RAD, -TILT_RAD)))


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
    geoms = [g for i, o in enumerate(ph.twin.objects) if o.lid_hinge and ph.lid_angle(i) > OPEN_RAD
             for g in np.nonzero(m.geom_bodyid == m.jnt_bodyid[m.joint(o.lid_hinge).id])[0]]
    saved = m.geom_margin[geoms].copy()
    m.geom_margin[geoms] = saved + margin
    try:
        yield
    finally:
        m.geom_margin[geoms] = saved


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
    from . import geometry as geo
    return [k for k in range(ph.n) if k != i and geo.inside_footprint(ph, i, ph.obj_pos(k)[:2])]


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


def reachable_yaw(rig, yaw: float, points, strict: bool = False):
    """``yaw`` or ``yaw + pi`` (the closed fingers are the same either way): the first whose
    pointing-down poses at ``points`` IK reaches, else ``yaw`` (None when ``strict``)."""
    for y in (yaw, yaw + math.pi):
        mat = ik_mod.down_mat(y)
        if all(any(rig.ik.solve(p, mat, seed).ok for seed in (rig.q, ik_mod.REST)) for p in points):
            return y
    return None if strict else yaw


def turn_to(rig, yaw: float, allowed, exact: bool = False) -> bool:
    """Turn the hand (pointing down, where it is) to finger yaw ``yaw`` or ``yaw + pi``, whichever
    IK reaches, the nearer first (``yaw`` first when ``exact``); stays as it is (False) when
    neither does."""
    p = rig.ph.tcp_pos()
    cands = [yaw, yaw + math.pi]
    if not exact:
        cands.sort(key=lambda y: abs((y - rig.yaw + math.pi) % (2 * math.pi) - math.pi))
    for y in cands:
        y = rig.near_yaw(y) if not exact else y
        mat = ik_mod.down_mat(y)
        if any(rig.ik.solve(p, mat, seed).ok for seed in (rig.q, ik_mod.REST)):
            rig.turn(y, allowed=allowed, exact=True)
            return True
    return False


def _follow(rig, i: int, goal: float, target, mat, allowed, lag: float) -> float:
    """The rod to ``target(lid, a)`` (a point DEPTH inside the face it pushes) with ``a`` ramped towards
    ``goal`` by STEP_RAD a step, never more than ``lag`` ahead of the measured hinge angle: the rod
    slides along the face as it presses, and its friction helps turn the lid.  Returns the angle."""
    ph = rig.ph
    th = ph.lid_angle(i)
    sign = 1.0 if goal > th else -1.0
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
    pts = [[p[0], p[1], max(p[2], high)], [c[0], c[1], high]]
    k = first_reachable(rig, pts, [mat, ik_mod.down_mat(rig.yaw), ik_mod.down_mat(rig.yaw + math.pi)])
    mat, rig.yaw = (mat, rig.yaw) if k == 0 else (ik_mod.down_mat(rig.yaw + math.pi * (k == 2)),
                                                   rig.yaw + math.pi * (k == 2))
    if p[2] < high:
        rig.line([p[0], p[1], high], speed=FREE_SPEED, allowed=allowed, step=0.06, mat=mat)
    rig.go([c[0], c[1], high], mat, allowed=allowed)
    turn_to(rig, _hover_yaw(rig, i, allowed, [[c[0], c[1], zz] for zz in np.linspace(high, z, 3)], yaw), allowed,
            exact=True)
    ph.set_fingers(0.04)
    rig.line([c[0], c[1], z], speed=FREE_SPEED, allowed=allowed, step=0.06, mat=ik_mod.down_mat(rig.yaw))


def _hover_yaw(rig, i: int, allowed, path, yaw: float) -> float:
    """``yaw``, or else the finger yaw along the hinge, whichever keeps the open fingers coming down
    ``path`` off the lid when it stands open (on a thermos the fingers across the hinge came down on
    its leaning lid and tipped the tall body over); ``yaw`` when neither does."""
    from .descent import open_lid_geoms
    from .kinematics import path_hits
    forbid = open_lid_geoms(rig.ph, i)
    if not forbid:
        return yaw
    for y in (yaw, rig.ph.obj_yaw(i) + math.pi / 2):
        y = rig.near_yaw(y)
        for yy in (y, y + math.pi if y < rig.yaw else y - math.pi):
            if path_hits(rig, [(p, ik_mod.down_mat(yy)) for p in path], allowed, fingers=0.08, forbid=forbid) == set():
                return yy
    return yaw


def lever_tip(lid: Lid, theta: float, side: float) -> np.ndarray:
    """World point on the top of the thumb lever's tip (side +1: the object's +y end of the hinge)."""
    c, s = math.cos(objects_mod.LEVER_RAD), math.sin(objects_mod.LEVER_RAD)
    u, w = -c * lid.lever_len + 0.002 * s, s * lid.lever_len + 0.002 * c
    return lid_point(lid, theta, u, w) + side * lid.lever_y * _ey(lid)


def _ey(lid: Lid) -> np.ndarray:
    return np.array([-lid.ex[1], lid.ex[0], 0.0])


def _lever_and_yaw(rig, i: int, lid: Lid, high: float) -> tuple:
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
    from .kinematics import path_hits
    if not all(any(rig.ik.solve(p, mat, seed).ok for seed in (rig.q, ik_mod.REST)) for p in path):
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
    from .kinematics import _POSE_DATA
    ph = rig.ph
    m, d = ph.model, _POSE_DATA[ph]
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
    from . import geometry as geo
    ph = rig.ph
    others = [k for k in range(ph.n) if k != i and k not in inside(ph, i)]

    def room(side):
        p = lever_tip(lid, 0.0, side)[:2]
        bar = [p + t * lid.ex[:2] for t in np.linspace(-geo.HAND_HALF_LEN, geo.HAND_HALF_LEN, 9)]
        free = min((geo.footprint_gap_point(ph, k, q) for k in others for q in bar), default=1.0) - 0.025
        return (round(min(free, 0.05), 2), -float(np.linalg.norm(p)))
    return max((1.0, -1.0), key=room)


def rod_on_lever(lid: Lid, theta: float, side: float, mat=None) -> np.ndarray:
    """tcp pressing the lever tip with the closed fingers' bottom face (their long side along the lid;
    ``mat``: the hand's orientation, when tilted about the fingers the tips stand off the tcp sideways)."""
    tip = lever_tip(lid, theta, side)
    overlap = min(LEVER_OVERLAP, 0.3 * lid.lever_len)  # the fingertips stay behind the hinge
    below = np.array([0.0, 0.0, TIP_BELOW_TCP]) if mat is None else -TIP_BELOW_TCP * np.asarray(mat)[:, 2]
    return tip + (ROD_LONG - overlap) * -lid.ex + below


def push_open(rig, i: int) -> float:
    """The fingertips press a thumb lever's tip down round the hinge until the lid passes OPEN_GOAL."""
    ph = rig.ph
    yaw0 = rig.yaw
    lid = lid_of(ph, i)
    high = lid.hinge[2] + lid.lever_len + lid.thick + lid.tab_h + CLEAR + TIP_BELOW_TCP
    side, yaw, (tilt, axis) = _lever_and_yaw(rig, i, lid, high)
    th0 = ph.lid_angle(i)
    allowed, _ = _setup(rig, i, high, yaw)
    mat = ik_mod.down_mat(rig.yaw, tilt, axis)
    over = rod_on_lever(lid, th0, side, mat)
    rig.go([over[0], over[1], high], mat, allowed=allowed)
    rig.line(over + [0.0, 0.0, 0.01], allowed=allowed, step=0.04, mat=mat)
    th = _follow(rig, i, OPEN_GOAL, lambda lid, a: rod_on_lever(lid, a, side, mat) - [0.0, 0.0, DEPTH],
                 mat, allowed, LAG)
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


def first_reachable(rig, points, mats) -> int:
    """Index of the first orientation of ``mats`` that :func:`reaches` ``points``; 0 when none does."""
    return next((k for k, mat in enumerate(mats) if reaches(rig, points, mat)), 0)


def reachable_turn(rig, point, allowed) -> None:
    """Before the hand (pointing down, where it is) goes to ``point``: when IK does not reach it at
    the hand's yaw, turn in place to the nearest of yaw + pi, yaw +- pi/2 that reaches both this
    place and ``point`` and whose turn and move keep the arm off the other objects (a kinematic
    check); as it is when none does."""
    from .kinematics import path_hits
    p = rig.ph.tcp_pos()
    if reaches(rig, [p, point], ik_mod.down_mat(rig.yaw)):
        return
    for y in (rig.yaw + math.pi, rig.yaw + math.pi / 2, rig.yaw - math.pi / 2):
        mat = ik_mod.down_mat(y)
        if reaches(rig, [p, point], mat) and path_hits(rig, [(p, mat), (point, mat)], allowed) == set():
            rig.turn(y, allowed=allowed, exact=True)
            return


def over_lid(lid: Lid) -> float:
    """A tcp height from which the rod clears the lid at any angle."""
    return lid.hinge[2] + lid.length + lid.thick + lid.tab_h + CLEAR + TIP_BELOW_TCP


def push_closed(rig, i: int) -> float:
    """The fingertips behind the leaning lid's tab tip push it back over the vertical to CLOSE_GOAL;
    the lid falls shut on the (damped) hinge."""
    ph = rig.ph
    yaw0 = rig.yaw
    lid = lid_of(ph, i)
    th0 = ph.lid_angle(i)
    w = lid.thick + lid.tab_h
    high = over_lid(lid)

    def target(lid, a):  # the rod's pushing face DEPTH into the tab's tip face, its bottom 8 mm below
        t = lid_point(lid, a, lid.length - objects_mod.TAB_T / 2, w - DEPTH)
        return rod_tcp(lid, t + np.array([0.0, 0.0, -0.008]), 1.0)
    start = target(lid, th0) - 0.015 * lid.ex
    yaw0_ = ph.obj_yaw(i) + math.pi / 2
    over = _over_start(rig, lid, th0, start, high, yaw0_)
    yaw = reachable_yaw(rig, yaw0_, [start, target(lid, CLOSE_GOAL), [*start[:2], over]])
    allowed, mat = _setup(rig, i, high, yaw)
    rig.go([start[0], start[1], over], mat, allowed=allowed)
    rig.line(start, allowed=allowed, step=0.04, mat=mat)
    th = _follow(rig, i, CLOSE_GOAL, target, mat, allowed, CLOSE_LAG)
    p = ph.tcp_pos()
    rig.line(p - 0.03 * lid.ex + [0.0, 0.0, 0.02], allowed=allowed, step=0.05, mat=mat)  # back off; it falls
    for _ in range(SETTLE_STEPS):  # until the lid is down and still
        rig.tick(4, allowed)
        if ph.lid_angle(i) < CLOSED_RAD and abs(ph.data.qvel[ph.model.jnt_dofadr[ph.model.joint(
                ph.twin.objects[i].lid_hinge).id]]) < 0.05:
            break
    _hover(rig, i, allowed, high, yaw0)
    return th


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


def clear_of_lid(rig, j: int) -> None:
    """Before lowering a held part over j: keep the hand's yaw when the kinematic check of the
    descent (every link, the fingers open as for the release) keeps off the objects it minds and
    off j's lid standing open, else the first clear yaw in 15-degree steps either way up to a
    quarter turn; when none is, the lid rule of :func:`_lid_rule`."""
    from .descent import _minded, open_lid_geoms
    from .kinematics import path_hits
    from .place import placement_bottom
    ph = rig.ph
    dont = _minded(rig, j, rig.descent_avoid)[0] | frozenset(inside(ph, j))  # and what j holds
    p = ph.tcp_pos()
    goal = placement_bottom(rig, j) + rig.hold_dz
    zs = np.linspace(p[2], goal, 2 + int(max(p[2] - goal, 0.0) / 0.06))[1:]
    forbid = open_lid_geoms(ph, j)

    def clear(yaw):
        xy = held_turned(rig, yaw)
        return path_hits(rig, [((xy[0], xy[1], z), ik_mod.down_mat(yaw)) for z in zs], dont, fingers=0.08,
                         forbid=forbid) == set()
    if clear(rig.yaw):
        return
    for k in (1, -1, 2, -2, 3, -3, 4, -4, 5, -5, 6):
        yaw = rig.yaw + k * math.pi / 12
        if clear(yaw):
            turn_held(rig, yaw)
            return
    _lid_rule(rig, j)


def held_turned(rig, yaw: float) -> np.ndarray:
    """The tcp's xy that keeps the held part's centre where it is when the hand turns to ``yaw``: a rim
    grip holds a bowl 4 cm off the tcp, and a turn about the tcp carried it off the cavity (it was put
    in 5.7 cm off a food box's centre, tilted on the rim, and the lid closed onto it)."""
    ph = rig.ph
    c, p = ph.obj_pos(rig.held)[:2], ph.tcp_pos()[:2]
    t = yaw - rig.yaw
    rot = np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])
    return c + rot @ (p - c)


def turn_held(rig, yaw: float) -> None:
    """Turn the hand to finger yaw ``yaw`` about the held part's centre (one move, at this height)."""
    xy, z = held_turned(rig, yaw), rig.ph.tcp_pos()[2]
    rig.yaw = yaw
    rig.go([xy[0], xy[1], z], ik_mod.down_mat(yaw), allowed=rig.allowed())


def _lid_rule(rig, j: int) -> None:
    """Over container j with its lid open, turn the hand (20 cm along the fingers' closing axis)
    parallel to the hinge when its bar would reach over the hinge line (into the lid standing
    there) and the turned bar keeps 3 cm from the other objects' footprints."""
    from . import geometry as geo
    ph = rig.ph
    if not ph.twin.objects[j].lid_hinge or ph.lid_angle(j) < OPEN_RAD:
        return
    lid = lid_of(ph, j)
    c = ph.tcp_pos()[:2]
    reach = float(np.dot(c - lid.hinge[:2], lid.ex[:2]))  # tcp to the hinge line
    u = np.array([math.cos(rig.yaw), math.sin(rig.yaw)])
    if geo.HAND_HALF_LEN * abs(float(u @ lid.ex[:2])) < reach - 0.01:
        return
    yaw = ph.obj_yaw(j) + math.pi / 2
    v = np.array([math.cos(yaw), math.sin(yaw)])
    bar = [c + t * v for t in np.linspace(-geo.HAND_HALF_LEN, geo.HAND_HALF_LEN, 9)]
    others = [k for k in range(ph.n) if k != j and k != rig.held and k not in inside(ph, j)]
    if min((geo.footprint_gap_point(ph, k, q) for k in others for q in bar), default=1.0) > 0.03:
        if rig.rim:  # about the held bowl's centre, the nearer of the two yaws
            turn_held(rig, rig.yaw + (yaw - rig.yaw + math.pi / 2) % math.pi - math.pi / 2)
        else:
            turn_to(rig, yaw, rig.allowed())


def _lid(rig) -> int:
    i = _lowered_empty(rig)
    if not rig.ph.twin.objects[i].lid_hinge:
        raise PhysFail("no_lid", f"object {i} has no lid")
    return i


@controller("open")
def open_(rig, _=None) -> dict:
    i = _lid(rig)
    if rig.ph.lid_angle(i) > OPEN_RAD:
        raise PhysFail("already_open", f"object {i} is already open")
    pushed = push_open(rig, i)
    a = rig.ph.lid_angle(i)
    if a < OPEN_RAD:
        raise PhysFail("lid_stuck", f"the lid of object {i} fell back to {a:.2f} rad (pushed to {pushed:.2f})")
    return {"hinge_rad": round(a, 3), "pushed_rad": round(pushed, 3)}


@controller("close")
def close(rig, _=None) -> dict:
    i = _lid(rig)
    if rig.ph.lid_angle(i) < CLOSED_RAD:
        raise PhysFail("already_closed", f"object {i} is already closed")
    pushed = push_closed(rig, i)
    a = rig.ph.lid_angle(i)
    if a > CLOSED_RAD:
        raise PhysFail("lid_stuck", f"the lid of object {i} stopped at {a:.2f} rad (pushed to {pushed:.2f})")
    return {"hinge_rad": round(a, 3), "pushed_rad": round(pushed, 3)}
