"""Controllers of the held-object motions: shake, rotate, flip.

Each starts from a part held up at travel height and checks it is still held after the motion
(``slip``).  A flip's pose is searched before moving: a height (and, over nothing, a shift towards the
table centre) where IK reaches the whole half turn and the kinematic check keeps every link off the
other objects; liquid spills while the object's up axis points down.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import FailCode, PhysFail
from ..motion.guards import check_held, holding_up
from ..motion.rig import HELD_JOINT_SPEED
from ..registry import controller
from ..twin import geometry as geo
from ..twin import ik as ik_mod
from ..twin.ik import SMOOTH_PEAK
from ..twin.kinematics import path_hits, raised_margins
from .appliances import spill

FLIP_HALF_S = {"attach": 0.8, "fingers": 1.5}  # s per half turn (over and back)
FLIP_SAG = 0.01  # m: the half turn's kinematic check also 1 cm lower
FLIP_TRIES = 16  # reachable flip poses tried for one whose path is clear of the other objects
# m: a flip pose clear by this much is taken before one clear only by a hair: the inverted wrist swung
# 1-2 cm off the checked path (servo lag of a 1.5 s half turn) and met a coffee maker's top that a
# check with no margin passed (test-0005490); raised on the arm bodies too, so MuJoCo counts it
FLIP_MARGIN = 0.01
FLIP_JOINT_SPEED = HELD_JOINT_SPEED  # rad/s: the peak of the half turn's fastest joint (travel's JOINT_SPEED is 6)


@controller("shake")
def shake(rig, _=None) -> dict:
    i = holding_up(rig)
    ph = rig.ph
    over = rig.over()
    p = ph.tcp_pos()
    mat = ik_mod.down_mat(rig.yaw)
    qa, qb = rig.solve(p + [0, 0.03, 0], mat), rig.solve(p - [0, 0.03, 0], mat)
    q0 = rig.q.copy()
    fz = []
    n = int(round(0.3 / ph.dt_tick))  # one cycle of 0.3 s
    for _cycle in range(2):
        for k in range(n):
            s = math.sin(2 * math.pi * k / n)
            ph.set_arm_ctrl(q0 + (qa - q0) * max(s, 0) + (qb - q0) * max(-s, 0))
            rig.tick(1, rig.allowed())
            fz.append(ph.wrist_force())
    ph.set_arm_ctrl(q0)
    rig.tick(10, rig.allowed())
    check_held(rig, "shaking")
    rig.events.append(("shaken", i, over))
    f = np.asarray(fz)
    return {"over": over, "force_std_n": round(float(f[:, :2].std()), 3)}


@controller("rotate")
def rotate(rig, _=None) -> dict:
    i = holding_up(rig)
    ph = rig.ph
    y0 = ph.obj_yaw(i)
    q = rig.q.copy()
    q[6] += math.pi / 2 if q[6] + math.pi / 2 < ik_mod.LIMITS[6, 1] else -math.pi / 2
    rig.joint_move(q, 0.6, rig.allowed())
    rig.tick(10, rig.allowed())
    rig.yaw = rig.yaw_of(ph.tcp_mat())
    check_held(rig, "rotating")
    turned = abs((ph.obj_yaw(i) - y0 + math.pi) % (2 * math.pi) - math.pi)
    if abs(turned - math.pi / 2) > math.radians(20):
        raise PhysFail(FailCode.SLIP, f"object {i} turned {math.degrees(turned):.0f} deg instead of 90")
    rig.events.append(("rotated", i))
    return {"turned_deg": round(math.degrees(turned), 1)}


@controller("flip")
def flip(rig, _=None) -> dict:
    i = holding_up(rig)
    ph = rig.ph
    over = rig.over()
    tilts = list(np.linspace(0.52, math.pi, 6)) + list(np.linspace(math.pi - 0.52, 0.0, 6))
    p, sign, yaw = _flip_plan(rig, tilts, over)
    rig.line(p, allowed=rig.allowed(), step=0.06)
    if yaw != rig.yaw:  # the wrist half turn is reachable only with the hand turned about the vertical
        rig.yaw = yaw
        rig.go(p, ik_mod.down_mat(yaw), allowed=rig.allowed())
    least = 1.0
    # about the hand's x axis (the pads' friction carries the turn, not their torsion; y for a rim
    # grip, _flip_axis), over and back as two smooth sweeps: 12 stop-and-go steps of 30 deg
    # (~9 rad/s peaks) flung glasses out; finger grips turn slower (a pinched rim pivots under
    # fast turns), the suction cup faster (a sealed part creeps on the lip the longer it hangs)
    for half in (tilts[:len(tilts) // 2], tilts[len(tilts) // 2:]):
        qs = [rig.q.copy()]
        for tilt in half:  # the IK chain, each pose seeded by the last (from where the hand is now)
            r = rig.ik.solve(p, ik_mod.down_mat(rig.yaw, sign * tilt, _flip_axis(rig)), qs[-1])
            if not r.ok:  # never send the servos a pose IK did not reach
                raise PhysFail(FailCode.UNREACHABLE, f"the flip's pose at {math.degrees(tilt):.0f} deg is out of reach "
                               f"(residual {r.pos_err * 1000:.0f} mm)")
            qs.append(r.q)
        for _ in rig.sweep(qs, half_turn_s(rig, qs), rig.allowed(), by_travel=True):
            least = min(least, ph.obj_up(i))
            if ph.obj_up(i) < 0.0:
                spill(rig, i)
    rig.tick(10, rig.allowed())
    check_held(rig, "flipping")
    if least > -0.5:
        raise PhysFail(FailCode.SLIP, f"object {i} turned only to up-axis {least:.2f}")
    rig.events.append(("flipped", i, over))
    return {"over": over, "least_up": round(least, 3)}


def half_turn_s(rig, qs) -> float:
    """The half turn's duration: FLIP_HALF_S for the grip, longer where its fastest joint would
    otherwise peak above FLIP_JOINT_SPEED.  The sweep goes ``by_travel`` (each waypoint segment gets
    time in proportion to its largest joint step), so no joint outruns 1.5 x the path's travel (the
    sum of those steps) over the duration.  Where the wrist's IK chain swings a joint 3.7 rad in a
    half turn (scissors sealed off-centre, val-0000432), 0.8 s asked 7 rad/s of it: the servos
    lagged, the tcp swung 13 cm off its point, and the part was flung off the cup; spent evenly on
    the segments, one carrying most of joint 5's travel ran it at 5-7 rad/s (test-0001120), and
    bounding that by a longer half turn ran flips past the primitive's 6 s."""
    travel = float(np.abs(np.diff(np.asarray(qs), axis=0)).max(axis=1).sum())
    return max(FLIP_HALF_S["attach" if rig.grip == "attach" else "fingers"], SMOOTH_PEAK * travel / FLIP_JOINT_SPEED)


def _flip_axis(rig) -> str:
    """The hand axis a flip turns about: x (across the fingers: the pads' friction carries the
    turn) for a straddling grip; y (along the fingers) for a rim grip, whose container hangs
    beside the pads along the finger axis: about x that offset levered the wall out of the
    pinch, about y it stays on the axis and the load is the one the grip already carries."""
    return "y" if rig.rim else "x"


def _flip_plan(rig, tilts, over: int) -> tuple:
    """(tcp point, tilt sign) where the whole half turn is reachable: IK checked before moving.

    Heights first; when the hand is over nothing it may also shift up to 10 cm
    towards the table centre (the arm reaches an inverted hand better there).
    """
    ph = rig.ph
    p0 = ph.tcp_pos()
    shifts, found, bare = [np.zeros(3)], [], None
    if over < 0:
        toward = np.array([0.45, 0.0]) - p0[:2]
        n = float(np.linalg.norm(toward))
        if n > 1e-6:
            shifts += [np.array([*(toward / n * min(d, n)), 0.0]) for d in (0.05, 0.1)]
    for shift in shifts:
        p1 = p0 + shift
        if over < 0 and shift.any() and _over_xy(ph, p1[:2], rig.held) >= 0:
            continue
        # turned over, hand and wrist reach 24 cm below the tcp: keep them 2 cm above what stands near
        near = [ph.obj_pos(j)[2] + ph.height[j] for j in range(ph.n) if j != rig.held
                and np.linalg.norm(ph.obj_pos(j)[:2] - p1[:2]) < 0.2]
        zmin = max(near, default=0.0) + 0.26
        for dz in sorted((0.0, 0.03, 0.06, 0.09, 0.12, 0.15, 0.2), key=lambda v: (p1[2] + v < zmin, v)):
            for dyaw in (0.0, math.pi / 2, -math.pi / 2):
                for sign in (1.0, -1.0):
                    p, yaw = p1 + [0, 0, dz], rig.yaw + dyaw
                    if _reachable(rig, p, tilts, sign, yaw):
                        found.append((p, sign, yaw))
                        if _flip_clear(rig, p0, p, tilts, sign, yaw, FLIP_MARGIN):
                            return found[-1]
                        if bare is None and _flip_clear(rig, p0, p, tilts, sign, yaw):
                            bare = found[-1]
                        if len(found) >= FLIP_TRIES:
                            return bare or found[0]
    if found:
        return bare or found[0]
    raise PhysFail(FailCode.UNREACHABLE, f"no pose near {np.round(p0, 2).tolist()} allows a wrist half turn")


def _flip_clear(rig, p0, p, tilts, sign, yaw, margin: float = 0.0) -> bool:
    """The rise to ``p``, the turn to ``yaw`` and the half turn keep every link off the other
    objects (a kinematic check of the IK path; the held object itself is not checked), by
    ``margin`` (the arm's geom and body margins raised for the check)."""
    if margin > 0.0:
        with raised_margins(rig.ph, margin, bodies=True):
            return _flip_clear(rig, p0, p, tilts, sign, yaw)
    down = ik_mod.down_mat(rig.yaw)
    poses = [(p0 + (p - p0) * t, down) for t in (0.5, 1.0)] + [(p, ik_mod.down_mat(yaw))]
    poses += [(p, ik_mod.down_mat(yaw, sign * t, _flip_axis(rig))) for t in tilts]
    # and FLIP_SAG lower: the inverted arm reaches its pose (it sags and swings a little) where
    # the stop-and-go turn never did, so a path clear by a hair touched a kettle's lid knob
    poses += [(p - [0, 0, FLIP_SAG], ik_mod.down_mat(yaw, sign * t, _flip_axis(rig))) for t in tilts if t > math.pi / 2]
    return path_hits(rig, poses, rig.allowed()) == set()


def _reachable(rig, p, tilts, sign, yaw) -> bool:
    q = rig.q
    for tilt in tilts:
        r = rig.ik.solve(p, ik_mod.down_mat(yaw, sign * tilt, _flip_axis(rig)), q)
        if not r.ok:
            return False
        q = r.q
    return True


def _over_xy(ph, xy, held: int) -> int:
    for j in range(ph.n):
        if j != held and geo.inside_footprint(ph, j, xy):
            return j
    return -1
