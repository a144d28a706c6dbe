"""Controllers of the grip primitives, grasp and release, and the checks every hand primitive shares.

Physical models, each read from the simulated state:
- grips: soft closes with ``SOFT_N`` per finger, hard with ``HARD_N``; an
  object is held when both finger pads press it (friction does the holding);
  attach extends the suction cup until it touches and turns the adhesion on.
- fragility: a glass or ceramic object breaks when a pad presses it harder than
  ``CRUSH_N`` (the net force of a finger, ``Physics.press_forces``) or when it hits
  something faster than ``IMPACT_MPS``.
- release: over an open container a part is lowered in before it is let go; the
  squeeze eases off before the fingers open.

The held motions (shake, rotate, flip) are in :mod:`.held`, the appliance and liquid
primitives (press_button, fill) in :mod:`.appliances`, the measurements in :mod:`.measure`.
"""
from __future__ import annotations

import numpy as np

from ...sim.suction import SUCTION_N
from ..constants import FINGER_HALF_OPEN, FINGER_OPEN
from ..errors import FailCode, PhysFail
from ..motion.guards import lowered_empty, shatter
from ..poses.descent import open_lid_geoms
from ..poses.placement import goes_into, placement_bottom
from ..registry import controller
from ..twin import geometry as geo
from ..twin import ik as ik_mod
from ..twin.kinematics import path_hits
from ..twin.physics import CUP_EXT_M, G
from ..twin.setup import FINGER_CLOSE
from .lid_clear import clear_of_lid
from .lower import lower_at
from .place import lower_held
from .travel import rise

SOFT_N, HARD_N = 18.0, 70.0
# a soft pinch on a bowl's rim: the bowl hangs 4 cm beside the pads, and turned over in a flip its
# weight rocks the pinch (a moment the pads' normal force carries over their 1 cm half height); at
# 18 N the 280-300 g bowls pivoted out (bowl1, bowl2), at 25 N they hold, 10 N below CRUSH_N
RIM_SOFT_N = 25.0
CRUSH_N = 35.0
# ... but only just: the pinch's moment capacity is about N x RIM_ARM (the pads reach 1 cm down the
# wall and press over part of it); bowl1 (280 g, its centre 3.9 cm off the tcp: 0.11 N m) settles
# 15 degrees tilted in the pinch when lifted (at 25 or 30 N alike) and at 25 N it fell out of the
# pinch in the flip (val-0003095; at 28 N it held).  So the soft rim pinch squeezes RIM_MARGIN x the
# moment of the container's catalogue weight over RIM_ARM, at least RIM_SOFT_N, at most RIM_MAX_N
# (5 N below CRUSH_N, which stays the limit a glass bowl breaks at)
RIM_MARGIN, RIM_MAX_N, RIM_ARM = 1.5, 30.0, 0.005
WEIGHT_TOL = 0.05
HOLD_X, HOLD_RAMP = 20.0, 10  # pull once sealed: HOLD_X x the weight, at most the cup's SUCTION_N, over 10 ticks


# ---------------------------------------------------------------- grasp / release
def _reapproach(rig, i: int) -> None:
    """After a push the hand stands behind the object, fingers closed: come back over it and lower again."""
    ph = rig.ph
    p = ph.tcp_pos()
    c = ph.obj_pos(i)
    rig.line([p[0], p[1], max(p[2], c[2] + ph.height[i] + 0.04)], allowed=rig.allowed(i), step=0.05)
    lower_at(rig, i, frozenset())


def _at_spot(rig, i: int) -> bool:
    """The hand stands where move::down lowered it over i (an off-centre flat patch along a knife,
    where the cup seals as well as over the middle) and still over i's footprint."""
    spot = rig.spot
    return (spot is not None and spot[0] == i and rig.over() == i
            and float(np.linalg.norm(rig.ph.tcp_pos()[:2] - np.asarray(spot[1]))) < 0.01)


@controller("grasp")
def grasp(rig, grip: str) -> dict:
    i = lowered_empty(rig)
    ph = rig.ph
    if np.linalg.norm(ph.tcp_pos()[:2] - ph.obj_pos(i)[:2]) > 0.03 + (0.06 if rig.rim else 0.0) \
            and not (grip == "attach" and _at_spot(rig, i)):
        _reapproach(rig, i)
    rig.grip = grip
    if grip == "attach":
        ph.set_suction(CUP_EXT_M, on=False)
        rig.tick(8, rig.allowed(i))
        p = ph.tcp_pos()
        for k in range(1, 16):  # guarded descent until the cup meets the surface
            if ph.cup_touches(i):
                break
            rig.go([p[0], p[1], p[2] - 0.003 * k], speed=0.1, allowed=rig.allowed(i), settle=2, tol=None)
        # vacuum regulated to 8x the object's catalogue weight (a full 36 N pull flings light parts)
        weight = G * ph.scene.objects[i].aff.mass_g / 1000.0
        weak = max(4.0, 8.0 * weight)
        hold = min(SUCTION_N, max(weak, HOLD_X * weight))
        ph.set_suction(CUP_EXT_M, on=True, force=weak)
        rig.tick(15, rig.allowed(i))
        for k in range(1, HOLD_RAMP + 1):  # sealed and settled: the pump runs up to its full hold
            if not ph.cup_touches(i):
                break
            ph.set_suction(CUP_EXT_M, on=True, force=weak + (hold - weak) * k / HOLD_RAMP)
            rig.tick(1, rig.allowed(i))
        if not ph.cup_touches(i):
            ph.set_suction(0.0, on=False)
            rig.grip = ""
            raise PhysFail(FailCode.NO_GRIP, f"the suction cup found no surface of object {i}")
    else:
        force = HARD_N if grip == "hard" else _rim_soft_n(rig, i) if rig.rim else SOFT_N
        start = ph.finger_opening() / 2
        for k in range(1, 16):  # close over 0.12 s so the pads meet the object gently
            ph.set_fingers(start + (FINGER_CLOSE - start) * k / 15, force)
            rig.tick(1, rig.allowed(i))
        held = []
        for _ in range(15):
            rig.tick(1, rig.allowed(i))
            held.append(max(ph.press_forces(i)))
        peak = float(np.mean(held[-8:]))
        if ph.scene.objects[i].aff.fragile and peak > CRUSH_N:
            shatter(rig, i, f"pad force {peak:.0f} N")
            raise PhysFail(FailCode.CRUSHED, f"object {i} broke under a {peak:.0f} N grip")
        if not rig.held_now(i):
            ph.set_fingers(FINGER_HALF_OPEN)
            rig.grip = ""
            raise PhysFail(FailCode.NO_GRIP, f"the fingers closed without holding object {i}")
    rig.held = i
    rig.hold_dz = float(ph.tcp_pos()[2] - ph.obj_pos(i)[2])
    return {"grip": grip, "pad_n": [round(f, 1) for f in ph.press_forces(i)]}


def _rim_soft_n(rig, i: int) -> float:
    """The soft rim pinch's squeeze: RIM_MARGIN x the moment of the container's catalogue weight
    about the pads (its centre's horizontal distance from the tcp) over RIM_ARM, clipped to
    [RIM_SOFT_N, RIM_MAX_N]."""
    ph = rig.ph
    moment = G * ph.scene.objects[i].aff.mass_g / 1000.0 * float(np.linalg.norm(ph.tcp_pos()[:2] - ph.obj_pos(i)[:2]))
    return min(RIM_MAX_N, max(RIM_SOFT_N, RIM_MARGIN * moment / RIM_ARM))


@controller("release")
def release(rig, _=None) -> dict:
    h = rig.held
    ph = rig.ph
    if h < 0 or not rig.held_now(h):
        raise PhysFail(FailCode.GRIPPER_EMPTY, "nothing is held")
    raised = not rig.lowered()
    if raised:
        _aim_drop(rig, h)
    _let_go(rig, h)
    ph.set_fingers(FINGER_HALF_OPEN)
    ph.set_suction(0.0, on=False)
    rig.held, rig.grip = -1, ""
    allowed = rig.allowed(h, rig.where)
    rig.tick(15, allowed)
    for _ in range(100):  # wait for a dropped object to land and settle
        rig.tick(2, allowed)
        if ph.obj_speed(h) < 0.02:
            break
    if raised:
        rig.notes.append(f"object {h} dropped from {ph.tcp_pos()[2]:.2f} m")
        rise(rig, rig.allowed(h, rig.where))
    return {"rest": np.round(ph.obj_pos(h), 3).tolist(), "upright": round(ph.obj_up(h), 3)}


DROP_ABOVE = 0.03  # m: a part dropped into an open container is let go with its bottom this far above the rim


def _aim_drop(rig, h: int) -> None:
    """Let go over an open container: the held part is lowered into it first, as ``move::down`` would.

    Dropped as it hung from travel height, parts missed or went through: the grasp holds a part
    up to a centimetre off the tcp (move::j brings the tcp, not the part, over j), and a 2.9 cm
    glass fell beside a 4.2 cm opening; 4 mm scissors met a box's 3.6 mm floor at 1.3-2.1 m/s
    (2-4 mm per 2 ms step, on the plastic's 16 ms contact) and came out under it.  So the hand
    brings the part's centre over the cavity, goes down to ``DROP_ABOVE`` over the rim when that
    path is clear of the other objects, and then makes the guarded descent of ``lower_held``
    into the cavity.  A fragile part is only aimed: dropped from travel height it breaks, as
    the engine says (a raised fragile release shatters).
    """
    ph, j = rig.ph, rig.where
    if not goes_into(ph, h, j):
        return
    p = ph.tcp_pos()
    c = geo.cavity(ph, j)
    xy = c[0] + (p[:2] - ph.obj_pos(h)[:2])
    rig.go([xy[0], xy[1], p[2]], speed=0.2, allowed=rig.allowed(), tol=0.002)
    z = c[3] + DROP_ABOVE + (p[2] - ph.obj_pos(h)[2])
    if ph.scene.objects[h].aff.fragile or z > p[2] - 0.03:
        rig.tick(6, rig.allowed())
        return
    # the engine lowers nothing here: the lowering is the controller's own, so it minds every other
    # object, a close neighbour too (kettle1's twin 4 cm away was met by the hand body, val-0001715)
    rig.descent_avoid = frozenset(range(ph.n)) - {h, j}
    clear_of_lid(rig, j)
    path = [(np.array([xy[0], xy[1], p[2] + (z - p[2]) * k / 4]), ik_mod.down_mat(rig.yaw)) for k in range(1, 5)]
    if path_hits(rig, path, rig.allowed(j), forbid=open_lid_geoms(ph, j)) != set():
        rig.tick(6, rig.allowed())
        return
    rig.line([xy[0], xy[1], z], allowed=rig.allowed(), step=0.05)
    if _twist_clear(rig, j, xy, z):
        lower_held(rig, j)


TWIST_RAD = 0.04  # rad: the hand's yaw either way of the checked one in the raised release's own descent


def _twist_clear(rig, j: int, xy, z: float) -> bool:
    """The raised release's descent into j from ``z`` (tcp) stays off every other object with the
    hand turned TWIST_RAD either way of its yaw: the check of ``clear_of_lid`` passes a pose with
    the hand body under 1 mm from a neighbour's lid lever, and the real hand (servo lag, the held
    part's load) met it (kettle1's twin, val-0001715).  The engine lowers nothing here, so where the
    descent is not clear by that much the part is let go where it is, 3 cm over the rim."""
    goal = placement_bottom(rig, j) + rig.hold_dz
    zs = np.linspace(z, goal, 2 + int(max(z - goal, 0.0) / 0.03))[1:]
    forbid = open_lid_geoms(rig.ph, j)
    for t in (TWIST_RAD, -TWIST_RAD):
        poses = [((xy[0], xy[1], zz), ik_mod.down_mat(rig.yaw + t)) for zz in zs]
        if path_hits(rig, poses, rig.allowed(j), fingers=FINGER_OPEN, forbid=forbid) != set():
            return False
    return True


def _let_go(rig, h: int) -> None:
    """Fingers: the squeeze eased off over 0.1 s before they open, so the pads part evenly.

    Opened at once from a 70 N squeeze, the pad that leaves last kicks the part sideways
    (a dropped glass flew 2.5 cm aside)."""
    ph = rig.ph
    if rig.grip not in ("soft", "hard"):
        return
    f0 = float(ph.model.actuator_forcerange[ph.finger_act][0, 1])
    if not _slide_out(rig, h):
        for k in range(1, 13):
            ph.set_fingers(FINGER_CLOSE, f0 + (1.0 - f0) * k / 12)
            rig.tick(1, rig.allowed(h, rig.where))
    w = ph.finger_opening() / 2
    for k in range(1, 11):  # the pads back off 1 cm slowly, then open
        ph.set_fingers(w + 0.01 * k / 10, 10.0)
        rig.tick(1, rig.allowed(h, rig.where))


SLIDE_MPS = 0.06  # m/s: a fragile part let go high in a container slides down the pads this fast


def _slide_out(rig, h: int) -> bool:
    """A fragile part let go in a container more than 3 cm above its floor slides down between the
    eased pads before it leaves them: the squeeze is let off tick by tick while the part falls
    slower than ``SLIDE_MPS``, taken up again when it falls faster, until the pads no longer touch
    it or it rests.  Let go at once where the hand stops (the fingers on a thermos's rim, the palm
    over a kettle's walls), glass3 fell 7-11 cm and landed at 1.2-1.5 m/s, at or past the break
    limit, so whether it broke was a coin toss; the pads' reach (the part's top above them)
    comes off that fall.  Impacts count from the start: the part is no longer held."""
    ph, j = rig.ph, rig.where
    if not rig.lowered() or not ph.scene.objects[h].aff.fragile or not goes_into(ph, h, j):
        return False  # raised, a fragile part is dropped as the engine has it (and breaks)
    if ph.obj_pos(h)[2] - geo.cavity(ph, j)[2] < 0.03:
        return False
    allowed = rig.allowed(h, j)
    f = top = float(ph.model.actuator_forcerange[ph.finger_act][0, 1])
    held, rig.held = rig.held, -1
    vz_adr, free = ph.free_dadr[h] + 2, 0
    try:  # a failure inside (touched, timeout) leaves the rig holding what it held
        for _ in range(150):  # at most 1.2 s
            vz = float(ph.data.qvel[vz_adr])
            f = min(top, f * 1.3 + 0.02) if vz < -SLIDE_MPS else f * 0.85 if vz > -SLIDE_MPS / 3 else f
            ph.set_fingers(FINGER_CLOSE, f)
            rig.tick(1, allowed)
            pads = ph.pad_forces(h)
            free = free + 1 if max(pads) < 0.02 else 0  # the pads chatter on and off while it slides
            if free >= 4 or (f < 0.01 and ph.obj_speed(h) < 0.005):
                break
    finally:
        rig.held = held
    return True
