"""Lowering a held part (``move::down`` holding): onto what stands below or into an open
container it fits, as a guarded descent read from the wrist force."""
from __future__ import annotations

import math

import numpy as np

from ..motion.guards import check_held
from ..motion.rig import SLOW
from ..poses.placement import caught_on_wall, fingers_floor, goes_into, placement_bottom
from ..twin import geometry as geo
from .lid_clear import clear_of_lid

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
        # the held object's centre over c (a rim grip holds it off the tcp)
        c = aim + (ph.tcp_pos()[:2] - ph.obj_pos(rig.held)[:2])
        rig.go([c[0], c[1], ph.tcp_pos()[2]], allowed=rig.allowed())
        clear_of_lid(rig, j)
    bottom = placement_bottom(rig, j)
    goal = max(bottom + rig.hold_dz, fingers_floor(rig, j)) if j >= 0 else bottom + rig.hold_dz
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
        if hits >= 2 and not caught and caught_on_wall(rig, j, bottom):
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
