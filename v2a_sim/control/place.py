"""Lowering a held part (``move::down`` holding): onto what stands below or into an open
container it fits, as a guarded descent read from the wrist force."""
from __future__ import annotations

import math

import numpy as np

from . import geometry as geo
from .rig import SLOW

def goes_into(ph, h: int, j: int) -> bool:
    """j is a container, open, whose opening h passes (the engine's fit rule)."""
    from engine.world import fit_width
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
            from ..sim.procedural import lid_thickness
            rim -= lid_thickness(ph.scene.objects[j].bbox[2])
        return max(floor + 0.005, rim - PALM_ABOVE_TCP + 0.002 - rig.hold_dz)
    return ph.obj_pos(j)[2] + ph.height[j] + 0.005


def _caught(rig, j: int, bottom: float) -> bool:
    """A part on the suction cup, inside j's opening and still more than 2 cm above where it goes,
    caught on the opening's wall, not on a support: a 14.7 cm plate in a pot's 14.8 cm opening
    rests on a rim hull 0.1 mm inside it and passes with one more step; held there and let go,
    it slid off and fell 8-9 cm (1.3-1.4 m/s: broken).  The cup's lip takes the push; a finger
    grip pushed on slides up the pads and drops the part (glass3 into mug2), so not for them."""
    ph = rig.ph
    z = float(ph.obj_pos(rig.held)[2])
    return (rig.grip == "attach" and goes_into(ph, rig.held, j)
            and bottom + 0.02 < z < geo.cavity(ph, j)[3] - 0.005)


def _fingers_floor(rig, j: int) -> float:
    """The lowest tcp height at which the fingers, as they hold the part, stay above j's walls when
    they do not pass its opening: each finger box's lower corners against the twin's wall, found by
    a ray from the cavity's centre just under the rim towards the corner.  A rim pinch holds a bowl
    with one finger outside its wall: lowered into a pot the finger came down on the pot's rim
    (170 N) and the bowl was torn out of the pinch.  -inf when the fingers pass."""
    import mujoco
    ph = rig.ph
    if rig.grip not in ("soft", "hard") or not goes_into(ph, rig.held, j):
        return -math.inf
    m, d = ph.model, ph.data
    c, _, _, rim = geo.cavity(ph, j)
    if ph.scene.objects[j].aff.lid:
        from ..sim.procedural import lid_thickness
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


# m/s: a finger-held part's 1 cm guarded steps.  At SLOW (0.5 m/s: each step a 24 ms smoothstep,
# peaking near 15 g) glass3 in a hard grip crept 0.5 mm along the pads per step, 2 cm over a 22 cm
# descent into kettle1, and squirted out sideways from the pads' edge when they eased; at 0.25 m/s
# 0.1-0.2 mm per step, and back when the hand stops
STEP_MPS = 0.25


def lower_held(rig, j: int) -> float:
    """Guarded descent with the held object: stop at the placement height or on contact."""
    ph = rig.ph
    aim = None
    if j >= 0:
        aim = geo.cavity(ph, j)[0] if ph.scene.objects[j].aff.container else ph.obj_pos(j)[:2]
        c = aim + (ph.tcp_pos()[:2] - ph.obj_pos(rig.held)[:2])  # the held object's centre over c (a rim grip holds it off the tcp)
        rig.go([c[0], c[1], ph.tcp_pos()[2]], allowed=rig.allowed())
        from .lid_clear import clear_of_lid  # lid hook: the hand's long side along an open lid's hinge
        clear_of_lid(rig, j)
    bottom = placement_bottom(rig, j)
    goal = max(bottom + rig.hold_dz, _fingers_floor(rig, j)) if j >= 0 else bottom + rig.hold_dz
    rig.tick(6, rig.allowed())
    f0 = _fz(rig, 3)
    p = ph.tcp_pos()
    # the 1 cm steps laid towards the floor (as before the hand's reach limited them), cut at goal
    deep = min(goal, placement_bottom(rig, j, reach=False) + rig.hold_dz)
    n = max(1, int(math.ceil((p[2] - deep) / 0.01)))
    zs = [z for z in (p[2] + (deep - p[2]) * k / n for k in range(1, n + 1)) if z > goal + 1e-9] + [goal]
    hits, prev, caught = 0, f0, False
    into = aim is not None and goes_into(ph, rig.held, j)
    speed = STEP_MPS if rig.grip in ("soft", "hard") else SLOW
    for z in zs:
        xy = _follow(rig, aim, p) if into else p[:2]
        rig.go([xy[0], xy[1], z], speed=speed, allowed=rig.allowed(j), settle=2, tol=None)
        f = _fz(rig, 2)
        # a support shows as a jump from one 1 cm step to the next; the slow drift of the reading
        # while the arm moves (up to 3 N over 5 cm) is not contact
        hits = hits + 1 if abs(f - prev) > 1.5 or (hits and abs(f - f0) > 3.0) else 0
        prev = f
        if hits >= 2 and not caught and _caught(rig, j, bottom):
            caught, hits = True, 0  # once per descent: caught again, it is stuck and stops there
            continue
        if hits >= 2:
            # the held object (or the fingers) rests on something: hold where the hand is; the
            # target 2 steps lower pressed the servos 2 cm into the support (300 N on a glass's rim); at the
            # step's xy, not the descent's start (that undid _follow's tracking of the part in an opening)
            q = ph.tcp_pos()
            rig.go([xy[0], xy[1], q[2] + 0.002], speed=SLOW, allowed=rig.allowed(j), settle=2, tol=None)
            break
    rig.tick(5, rig.allowed(j))
    from .moves import check_held  # moves imports this module
    check_held(rig, "lowering")
    return float(ph.obj_pos(rig.held)[2])


FOLLOW_MAX = 0.015  # m: how far the hand may follow the held part's drift off the point it was aimed at


def _follow(rig, aim, p) -> np.ndarray:
    """The hand's xy for the next step of a descent into an opening: the held part's centre kept
    over the cavity's.  A part creeps along the pads in the descent's 1 cm steps (glass3 in a hard
    grip 1.6 cm over 22 cm into kettle1, its bottom then caught on the wall; wine_glass2's 2.6 cm
    foot, swinging, 4 mm off glass3's 2.8 cm opening), so each step re-aims it as the first did;
    at most FOLLOW_MAX off where the descent began (a part dragged on a wall is not chased)."""
    ph = rig.ph
    xy = aim + (ph.tcp_pos()[:2] - ph.obj_pos(rig.held)[:2])
    d = xy - p[:2]
    n = float(np.linalg.norm(d))
    return p[:2] + (d if n <= FOLLOW_MAX else d * FOLLOW_MAX / n)


def _fz(rig, ticks: int) -> float:
    """Mean vertical wrist force over ``ticks`` ticks (the arm holding still)."""
    out = 0.0
    for _ in range(ticks):
        rig.tick(1, rig.allowed(rig.where))
        out += rig.ph.wrist_force()[2]
    return out / ticks
