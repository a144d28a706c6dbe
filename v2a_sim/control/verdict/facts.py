"""The 22 tasks' "done", judged from the simulated state and the controller's physical events.

Each entry of :data:`DONE` reads the rig (poses, contacts, hinge angles,
liquid mass, latched switches, events the controllers recorded only after
checking them physically) and never the symbolic engine's state.
"""
from __future__ import annotations

import math

import numpy as np

from engine.scene import DIRECTIONS

from ..constants import PUSH_GAIN, STEP
from ..poses.lid import CLOSED_RAD, OPEN_RAD
from ..twin import geometry as geo

LIFTED_M = 0.02
AT_M = 0.03  # a push or a carried step lands within 3 cm of the engine's 10 cm step


def held_up(rig, i: int) -> bool:
    return (rig.held == i and rig.held_now(i) and not rig.lowered()
            and rig.ph.obj_pos(i)[2] - rig.start[i][2] > 0.05)


def inside(rig, i: int, j: int) -> bool:
    ph = rig.ph
    if i == rig.held or not ph.scene.objects[j].aff.container or ("shattered", i) in rig.events:
        return False
    c, r, floor, rim = geo.cavity(ph, j)
    p = ph.obj_pos(i)
    # off the table too: a 4 mm part that went through a box's floor lies under it, its pose
    # within 5 mm of the box's (raised 2.6 mm on it)
    return bool(np.linalg.norm(p[:2] - c) <= max(r, 0.01) + 0.01 and p[2] < rim
                and p[2] > ph.obj_pos(j)[2] - 0.005 and -2 not in ph.object_touches(i))


def on_top(rig, i: int, j: int) -> bool:
    """i rests on j: touches j, not the table, over j's footprint, not held."""
    ph = rig.ph
    if i == rig.held or ("shattered", i) in rig.events:
        return False
    touches = ph.object_touches(i)
    return bool(j in touches and -2 not in touches
                and geo.inside_footprint(ph, j, ph.obj_pos(i)[:2], 0.01))


def event(rig, kind: str, i: int, over=None) -> bool:
    return any(e[0] == kind and e[1] == i and (over is None or e[2] == over) for e in rig.events)


def slid(rig, i: int) -> bool:
    return (rig.held != i and rig.ph.obj_pos(i)[2] < 0.01 and rig.max_lift[i] < LIFTED_M
            and np.linalg.norm(rig.ph.obj_pos(i)[:2] - rig.start[i][:2]) > 0.03)


def _shift(rig, i: int, d: str) -> np.ndarray:
    return rig.start[i][:2] + STEP * np.asarray(DIRECTIONS[d], float)


def _closer(rig, a: int, b: int) -> bool:
    ph = rig.ph
    now = np.linalg.norm(ph.obj_pos(a)[:2] - ph.obj_pos(b)[:2])
    then = np.linalg.norm(rig.start[a][:2] - rig.start[b][:2])
    still = np.linalg.norm(ph.obj_pos(b)[:2] - rig.start[b][:2]) < 0.01
    # the catalogue's push gain (2 cm) is where the engine counts push_towards done; the twin counts
    # half of it, the slack of a push landing within AT_M
    return bool(slid(rig, a) and still and now < then - PUSH_GAIN / 2)


def _near(a, b, tol=AT_M) -> bool:
    return bool(np.linalg.norm(np.asarray(a)[:2] - np.asarray(b)[:2]) < tol)


DONE = {
    "pick_up": lambda r, t, p: held_up(r, t[0]),
    "open": lambda r, t, p: r.ph.lid_angle(t[0]) > OPEN_RAD,
    "measure_weight": lambda r, t, p: ("measured", "weight", t[0]) in r.events,
    "measure_stiffness": lambda r, t, p: ("measured", "stiffness", t[0]) in r.events,
    "measure_roughness": lambda r, t, p: ("measured", "roughness", t[0]) in r.events,
    "measure_elasticity": lambda r, t, p: ("measured", "elasticity", t[0]) in r.events,
    "empty": lambda r, t, p: event(r, "flipped", t[0]),
    "fill": lambda r, t, p: r.ph.liquid_mass(t[0]) > 0,
    "turn_on": lambda r, t, p: r.switch[t[0]],
    "boil": lambda r, t, p: r.ph.liquid_mass(t[0]) > 0 and r.switch[t[0]],
    "shatter": lambda r, t, p: ("shattered", t[0]) in r.events,
    "check_moving_parts": lambda r, t, p: event(r, "shaken", t[0]),
    "check_other_side": lambda r, t, p: event(r, "flipped", t[0]),
    # the object, not the tcp, one step from where it stood (a rim grip holds a bowl 4 cm off the tcp)
    "pick_up_move_dir": lambda r, t, p: held_up(r, t[0]) and _near(r.ph.obj_pos(t[0]), _shift(r, t[0], p["direction"])),
    "pick_up_move_over": lambda r, t, p: held_up(r, t[0]) and geo.inside_footprint(r.ph, t[1], r.ph.tcp_pos()[:2],
                                                                                 0.01),
    "push_dir": lambda r, t, p: slid(r, t[0]) and _near(r.ph.obj_pos(t[0]), _shift(r, t[0], p["direction"])),
    "push_towards": lambda r, t, p: _closer(r, t[0], t[1]),
    "stack": lambda r, t, p: on_top(r, t[0], t[1]),
    "put_in": lambda r, t, p: inside(r, t[0], t[1]),
    "hide_in": lambda r, t, p: inside(r, t[0], t[1]) and r.ph.lid_angle(t[1]) < CLOSED_RAD,
    "flip_shake_over": lambda r, t, p: event(r, "flipped", t[0], t[1]) and event(r, "shaken", t[0], t[1]),
    "rotate_put_in": lambda r, t, p: ("rotated", t[0]) in r.events and inside(r, t[0], t[1]),
}


def done(rig, task: str, targets, params) -> bool:
    return bool(DONE[task](rig, tuple(targets), dict(params or {})))


def summary(rig) -> dict:
    """The physical facts worth reporting: lids, switches, liquid, breakages, positions."""
    ph = rig.ph
    return {
        "held": rig.held if rig.held >= 0 and rig.held_now(rig.held) else -1,
        "lids_rad": {i: round(ph.lid_angle(i), 3) for i in range(ph.n) if ph.twin.objects[i].lid_hinge},
        "on": [i for i in range(ph.n) if rig.switch[i]],
        "filled": [i for i in range(ph.n) if ph.liquid_mass(i) > 0],
        "events": [list(e) for e in rig.events],
        "moved_m": {i: round(float(np.linalg.norm(ph.obj_pos(i) - rig.start[i])), 3) for i in range(ph.n)},
        "yaw_deg": {i: round(math.degrees(ph.obj_yaw(i)), 1) for i in range(ph.n)},
    }
