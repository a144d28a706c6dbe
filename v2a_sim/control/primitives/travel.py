"""Controllers of the travel primitives: avoid, move_to, move_dir (travel; pushes in push.py), move_up, move_down.

Each is ``controller(rig, arg) -> dict`` (notes for the step record) and raises
:class:`~v2a_sim.control.errors.PhysFail` when the motion cannot be done or
went wrong physically.  Preconditions are read from the simulated state
(tcp height, contacts), never from the symbolic engine.
"""
from __future__ import annotations

import math

import numpy as np

from engine.scene import DIRECTIONS

from ..constants import STEP, in_workspace
from ..errors import FailCode, PhysFail
from ..motion.guards import check_held
from ..motion.rig import HELD_JOINT_SPEED, HOME, MIN_MOVE_S, POINT, SWEEP_STEP
from ..poses.held_rise import rise_top
from ..registry import controller
from ..twin import ik as ik_mod
from ..twin.ik import SMOOTH_PEAK
from .lower import lower_at, tilted_rise
from .place import lower_held
from .push import push

HELD_SPEED = 0.6  # m/s: travel with an object in the gripper
LID_CLEAR_M = 0.03  # m: a held part's bottom over the top of a standing open lid while travelling
QUARTER_FIRST = (0.0, math.pi / 2, -math.pi / 2, math.pi)
# the fingers are symmetric under a half turn about the vertical: for the empty hand and for a part
# between the pads (its footprint unchanged) a half turn is tried before a quarter
HALF_FIRST = (0.0, math.pi, math.pi / 2, -math.pi / 2)
# rad: a lean of the hand where pointing down is out of reach
REACH_LEANS = (0.05, -0.05, 0.1, -0.1, 0.15, -0.15, 0.2, -0.2)


def rise(rig, allowed, z: float | None = None) -> None:
    p = rig.ph.tcp_pos()
    z = rig.travel_z() if z is None else z
    if p[2] < z - 0.005:
        speed = 0.8 if rig.held < 0 else 0.3 if rig.rim else 0.45 if rig.grip == "attach" else 0.6
        if rig.tilt:  # lowered leaning (poses.tilt): keep the lean beside the obstacle, level on the way up
            tilted_rise(rig, allowed, z, min(speed, 0.45))
        elif rig.held >= 0 and rig.grip in ("soft", "hard"):
            # one smooth sweep peaking at 0.45 m/s: 8 cm stop-and-go steps slid a 5 cm glass 13 mm
            # along the 2 cm pads, one sweep peaking at 0.6 m/s 7-9 mm, at 0.45 m/s 3 mm
            rig.sweep_line(rise_top(rig, p, z, allowed), min(speed, 0.45), allowed)
        else:  # held: slanted off a standing open lid where straight up meets it (held_rise.py)
            rig.line(rise_top(rig, p, z, allowed) if rig.held >= 0 else [p[0], p[1], z], speed=speed,
                     allowed=allowed, step=0.08)


def held_travel_z(rig) -> float:
    """Travel height; a held part's bottom also passes LID_CLEAR_M over every standing open lid.

    An open lid stands up to about its width over its object's top (a 20 cm pot's reaches 29 cm):
    a soda can carried at the usual height met pot1's lid at the hinge side and knocked it shut
    before the part could be put in (hide_in then failed already_closed at its close)."""
    z = rig.travel_z()
    if rig.held >= 0:
        top = open_lid_top(rig.ph, rig.held)
        if top > 0.0:
            z = max(z, top + rig.hold_dz + LID_CLEAR_M)
    return z


def open_lid_top(ph, skip: int = -1) -> float:
    """The highest point (world z) of any open lid's colliding geoms but object ``skip``'s; 0 if none."""
    m, d, top = ph.model, ph.data, 0.0
    for i, o in enumerate(ph.twin.objects):
        if i == skip or not o.lid_hinge or ph.lid_angle(i) < 0.15:
            continue
        for g in np.nonzero(m.geom_bodyid == m.jnt_bodyid[m.joint(o.lid_hinge).id])[0]:
            if m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0:
                continue  # visual only
            r = d.geom_xmat[g].reshape(3, 3)
            c = d.geom_xpos[g] + r @ m.geom_aabb[g, :3]
            top = max(top, float(c[2] + np.abs(r[2]) @ m.geom_aabb[g, 3:]))
    return top


def travel(rig, xy, allowed) -> None:
    z = held_travel_z(rig)
    rise(rig, allowed, z)
    # a held object swings on the pads' torsional friction: a rim grip travels gently, any other
    # at half the free speed (a smoothstep of 40 cm at 1.2 m/s peaks near 2 g, flinging tall glasses)
    speed = 1.2 if rig.held < 0 else 0.4 if rig.rim else HELD_SPEED
    # a straight line at the hand's orientation (a joint-space move tilts the hand on the way)
    if rig.held >= 0 and rig.grip in ("soft", "hard"):
        if not _turning_sweep(rig, [xy[0], xy[1], z], speed, allowed):
            rig.sweep_line([xy[0], xy[1], z], speed, allowed, tol=0.008)
    else:
        rig.yaw = _reachable_travel_yaw(rig, [xy[0], xy[1], z], HALF_FIRST if rig.held < 0 else QUARTER_FIRST)
        rig.go([xy[0], xy[1], z], mat=_reach_lean(rig, [xy[0], xy[1], z]), speed=speed, allowed=allowed, tol=0.008)
    rig.xy = tuple(xy)



def _turning_sweep(rig, pos, speed: float, allowed) -> bool:
    """A finger-held part carried to ``pos`` where the hand's own yaw is out of IK's reach (joint 7
    at its limit: glass3 held at yaw 1.83 and carried to x 0.47, y -0.17 needed q7 beyond -2.90,
    val-0001595): one smooth sweep that turns the hand by a half turn (the pads' footprint is the
    same), else a quarter, on the way, the yaw laid along the IK chain.  False (nothing moved) when
    the hand's yaw reaches ``pos`` or no turn does."""
    if rig.reaches(pos, ik_mod.down_mat(rig.yaw)):
        return False
    p0, pos = rig.ph.tcp_pos(), np.asarray(pos, float)
    dist = float(np.linalg.norm(pos - p0))
    for dyaw in (math.pi, -math.pi, math.pi / 2, -math.pi / 2):
        n = max(1, int(math.ceil(dist / SWEEP_STEP)), int(math.ceil(abs(dyaw) / 0.15)))
        qs = [rig.q.copy()]
        for k in range(1, n + 1):
            r = rig.ik.solve(p0 + (pos - p0) * k / n, ik_mod.down_mat(rig.yaw + dyaw * k / n), qs[-1])
            if not r.ok:
                break
            qs.append(r.q)
        else:
            span = float(np.max(np.sum(np.abs(np.diff(np.asarray(qs), axis=0)), axis=0)))
            rig.notes.append(f"the hand turned {math.degrees(dyaw):+.0f} deg on the way to reach the destination; "
                             f"object {rig.held} turned with it")
            duration = max(SMOOTH_PEAK * dist / speed, SMOOTH_PEAK * span / HELD_JOINT_SPEED, MIN_MOVE_S)
            for _ in rig.sweep(qs, duration, allowed):
                pass
            rig.yaw = rig.yaw + dyaw
            rig.tick(2, allowed)
            rig.converge(pos, allowed, True, 0.008)
            return True
    return False


def _reachable_travel_yaw(rig, pos, turns=QUARTER_FIRST) -> float:
    """The hand's yaw for carrying a part to ``pos``: its own where IK reaches it pointing down,
    else the nearest quarter turn that does (the move turns the hand on the way; the part turns
    with it).  Carrying fork1 on the cup to x 0.64 at its grasp yaw needed a wrist beyond joint 7's
    range (val-0000250); turned a quarter, the pose is in reach."""
    for dyaw in turns:
        mat = ik_mod.down_mat(rig.yaw + dyaw)
        if rig.reaches(pos, mat):
            # the engine keeps the part's yaw: said in the step, so a later footprint reads true
            if dyaw and rig.held >= 0:
                rig.notes.append(f"the hand turned {math.degrees(dyaw):+.0f} deg to reach the destination; "
                                 f"object {rig.held} turned with it")
            return rig.yaw + dyaw
    return rig.yaw


def _reach_lean(rig, pos):
    """None where the pointing-down hand reaches ``pos`` at its yaw, else the least lean that does.

    Pointing down, the arm reaches x 0.73 at y -0.28 and nothing at y -0.40 at travel height, inside
    the engine's workspace rectangle: scissors on the cup 2.2 cm off their centre, carried one step
    front to x 0.753, were out of reach (test-0006847); leaning the hand 0.05-0.2 rad reaches it."""
    if rig.reaches(pos, ik_mod.down_mat(rig.yaw)):
        return None
    for tilt in REACH_LEANS:
        for axis in ("x", "y"):
            mat = ik_mod.down_mat(rig.yaw, tilt, axis)
            if rig.reaches(pos, mat):
                rig.notes.append(f"the hand leans {tilt:+.2f} rad about its {axis} axis to reach "
                                 f"{np.round(pos, 3).tolist()}")
                return mat
    return None


# ---------------------------------------------------------------- avoid / travel
@controller("avoid")
def avoid(rig, i: int) -> dict:
    rig.avoid = rig.avoid | {i}
    return {}


@controller("move_to")
def move_to(rig, i: int) -> dict:
    if rig.lowered():
        raise PhysFail(FailCode.ARM_DOWN, "the hand is lowered; a horizontal travel would sweep the table")
    if i == rig.held and rig.held_now(i):
        raise PhysFail(FailCode.IS_HELD, f"object {i} is in the gripper")
    allowed = rig.allowed()
    travel(rig, rig.ph.obj_pos(i)[:2], allowed)
    check_held(rig, "travel")
    rig.where, rig.avoid = i, frozenset()
    return {"tcp": np.round(rig.ph.tcp_pos(), 3).tolist()}


@controller("move_dir")
def move_dir(rig, d: str) -> dict:
    u = np.array(DIRECTIONS[d], float)
    if rig.lowered():
        return push(rig, d, u)
    # the workspace bounds the hand's point, which move::i set over object i's centre; the tcp sits off
    # it by the grasp (a suction spot 2.2 cm along scissors, a rim grip 4 cm off a bowl), so the point is
    # the controller's commanded one (rig.xy) and the tcp moves one step from where it is
    point = np.asarray(rig.xy, float) + STEP * u
    if not in_workspace(point):
        raise PhysFail(FailCode.OUT_OF_REACH, f"one step {d} leaves the arm's workspace")
    travel(rig, np.asarray(rig.ph.tcp_pos()[:2]) + STEP * u, rig.allowed())
    rig.xy = tuple(point)
    check_held(rig, "travel")
    rig.where, rig.avoid = POINT, frozenset()
    return {"tcp": np.round(rig.ph.tcp_pos(), 3).tolist()}


@controller("move_up")
def move_up(rig, _=None) -> dict:
    if not rig.lowered():
        raise PhysFail(FailCode.ARM_UP, "the hand is already at travel height")
    rise(rig, rig.allowed(rig.where))
    rig.tick(10, rig.allowed(rig.where))
    check_held(rig, "lifting")
    rig.avoid = frozenset()
    if rig.held >= 0:
        lift = rig.ph.obj_pos(rig.held)[2] - rig.start[rig.held][2]
        if lift < 0.05:
            raise PhysFail(FailCode.SLIP, f"object {rig.held} did not rise with the hand ({lift * 100:.1f} cm)")
    return {}


# ---------------------------------------------------------------- lowering
@controller("move_down")
def move_down(rig, _=None) -> dict:
    if rig.lowered():
        raise PhysFail(FailCode.ARM_DOWN, "the hand is already lowered")
    if rig.where == HOME:
        raise PhysFail(FailCode.NO_OBJECT, "the arm is at home; move over an object first")
    j = rig.where if rig.where >= 0 else -1
    avoid, rig.avoid = rig.avoid, frozenset()
    rig.descent_avoid = avoid  # what the held part's descent (lid_clear.clear_of_lid) may not touch
    if rig.held >= 0:
        z = lower_held(rig, j)
        return {"bottom_z": round(z, 4)}
    if j < 0:
        p = rig.ph.tcp_pos()
        rig.line([p[0], p[1], 0.04], allowed=rig.allowed(), step=0.06)
        return {}
    return lower_at(rig, j, avoid)
