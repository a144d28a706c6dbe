"""The push controller: ``move::<dir>`` with the hand lowered next to an object.

The closed fingers start a gap behind the object's face and push it one engine step along the
direction in a closed loop; the yaw, height and tilt of the hand are chosen so that every link
stays clear of the other objects along the stroke (a kinematic check on a scratch state).
"""
from __future__ import annotations

import math

import numpy as np

from . import geometry as geo
from .moves import STEP, in_workspace, path_hits
from .rig import PhysFail

PUSH_GAP = 0.03  # fingertips start this far behind the pushed object's face
TALL_M, PUSH_TILT = 0.075, math.radians(30)  # pushes of taller objects pitch the hand (see _push_pose)
TIP_RATIO = 1.5  # ... when they are also this many times taller than wide (a toaster is not)


def riders(ph, i: int) -> set:
    """Objects resting on or in object i (off the table, over its footprint)."""
    return {k for k in range(ph.n) if k != i and ph.obj_pos(k)[2] > 0.004
            and geo.inside_footprint(ph, i, ph.obj_pos(k)[:2])}


def _push_yaws(ph, i: int, start, u, ride) -> list:
    """Yaws of the closed fingers for a push, best first: across the push (a wide pusher) unless
    another yaw, in 15-degree steps, keeps the 20 cm hand farther from the other objects along
    the whole stroke (start to one step and a bit beyond); nearest to across first."""
    across = math.atan2(u[1], u[0]) + math.pi / 2
    others = [k for k in range(ph.n) if k != i and k not in ride]
    stops = [start + u * t for t in np.linspace(0.0, PUSH_GAP + STEP + 0.02, 4)]

    def clear(yaw):
        v = np.array([math.cos(yaw), math.sin(yaw)])
        best = 1e9
        for p in stops:
            for k in others:
                pk = ph.obj_pos(k)[:2]
                t = float(np.clip(np.dot(pk - p, v), -geo.HAND_HALF_LEN, geo.HAND_HALF_LEN))
                best = min(best, geo.footprint_gap_point(ph, k, p + t * v) - 0.025)
        return best
    cands = [across + k * math.pi / 12 for k in range(-5, 7)]
    if not others:
        return sorted(cands, key=lambda y: abs(y - across))
    return sorted(cands, key=lambda y: (-round(min(clear(y), 0.02), 3), abs(y - across)))


def _push_pose(rig, i: int, start, u, ride, allowed, zt: float) -> tuple:
    """(yaw, fingertip height, hand tilt) of a push whose poses IK reaches with every link clear of
    the other objects (a kinematic check down to the push height and along the stroke): the low
    push height first, then one nearer the object's top, so the hand body passes over low
    neighbours; the cheap geometric choice when none is clear.

    The hand body is 5 cm wide, 1.5 cm wider than the closed fingers, and starts 4.5 cm above the
    tcp: on an object taller than ``TALL_M`` (and ``TIP_RATIO`` times its width) it would push the
    upper part and tip a glass over.
    There the hand pitches ``PUSH_TILT`` about the finger axis, fingertips forward, which puts the
    hand body behind the fingers' face.
    """
    from . import ik as ik_mod
    ph = rig.ph
    h = ph.height[i]
    zp = max(0.0105, min(h / 2.0, 0.035))  # thin parts: fingertips 0.5 mm above the table
    heights = [zp] + ([min(h - 0.008, zp + 0.03)] if h - 0.008 > zp + 0.01 else [])
    near = lambda y: rig.yaw + (y - rig.yaw + math.pi / 2) % math.pi - math.pi / 2  # noqa: E731  (as rig.turn)
    yaws = [v for y in _push_yaws(ph, i, start, u, ride) for v in (near(y), near(y) + math.pi)]
    p0 = ph.tcp_pos()[:2]
    over = [(*(p0 + (start - p0) * t), zt) for t in np.linspace(0.0, 1.0, 3)][:-1]
    for z in heights:
        stroke = [(*(start + u * t), z) for t in np.linspace(0.0, PUSH_GAP + STEP + 0.02, 4)]
        drop = [(start[0], start[1], zz) for zz in np.linspace(zt, z, max(2, int(math.ceil((zt - z) / 0.02)) + 1))]
        # from where the hand turns, across to the start and down (clear of the pushed object too,
        # a coffee maker's overhanging top, until the fingertips reach push height), then along
        free = allowed - {i}
        path = [(p, allowed) for p in over] + [(p, free) for p in drop[:-1]] + [(p, allowed) for p in stroke]
        for y in yaws:
            tilt = _push_tilt(y, u) if h >= TALL_M and h >= TIP_RATIO * min(ph.scene.objects[i].bbox[:2]) else 0.0
            mat = ik_mod.down_mat(y, tilt, "y") if tilt else ik_mod.down_mat(y)
            if path_hits(rig, [(p, mat, a) for p, a in path], allowed, fingers=0.0) == set():
                return y, z, tilt
    return yaws[0], zp, 0.0


def _push_tilt(yaw: float, u) -> float:
    """Pitch about the finger axis that points the fingertips along the push (0 when the fingers
    lie along it: the tilt would turn them sideways)."""
    xu = -math.sin(yaw) * u[0] + math.cos(yaw) * u[1]  # the hand's x axis against the push
    return math.copysign(PUSH_TILT, xu) if abs(xu) > 0.7 else 0.0


def push(rig, d: str, u: np.ndarray) -> dict:
    ph = rig.ph
    if rig.held >= 0:
        raise PhysFail("gripper_full", f"the gripper holds object {rig.held}; pushing would drag it")
    i = rig.where
    if i < 0:
        raise PhysFail("no_object", "the hand is not next to an object")
    c0 = ph.obj_pos(i)
    if c0[2] > 0.01:
        raise PhysFail("not_on_table", f"object {i} does not stand on the table")
    if not in_workspace(c0[:2] + STEP * u):
        raise PhysFail("out_of_reach", f"pushing object {i} {d} leaves the workspace")
    rig.avoid = frozenset()
    ride = riders(ph, i)
    allowed = rig.allowed(i, *ride)
    back = geo._radius_towards(ph, i, c0[:2] - u) + PUSH_GAP
    h = ph.height[i]
    start = c0[:2] - u * back
    zt = max(c0[2] + h + 0.03, ph.tcp_pos()[2])
    rig.line([*ph.tcp_pos()[:2], zt], allowed=allowed, step=0.06)
    ph.set_fingers(0.0)
    from . import ik as ik_mod
    yaw, zp, tilt = _push_pose(rig, i, start, u, ride, allowed, zt)
    rig.turn(yaw, allowed=allowed, exact=True)
    mat = ik_mod.down_mat(rig.yaw, tilt, "y") if tilt else None
    rig.line([start[0], start[1], zt], allowed=allowed, step=0.06, mat=mat)
    rig.line([start[0], start[1], zp], allowed=allowed, step=0.06, mat=mat)
    for k in range(1, 13):  # closed loop: push until the object has gone one step
        along = float((ph.obj_pos(i)[:2] - c0[:2]) @ u)
        if along >= STEP - 0.004:
            break
        hand = start + u * min(PUSH_GAP + STEP * k / 8, PUSH_GAP + STEP + 0.02)
        rig.go([hand[0], hand[1], zp], mat, speed=0.15, allowed=allowed, settle=3, tol=None)
        hit = ph.object_touches(i) - {-2} - ride
        if hit:
            raise PhysFail("blocked", f"pushed object {i} ran into object(s) {sorted(hit)}")
    rig.tick(15, allowed)
    moved = ph.obj_pos(i)[:2] - c0[:2]
    along, side = float(moved @ u), float(abs(moved @ np.array([-u[1], u[0]])))
    rig.xy = tuple(ph.obj_pos(i)[:2])
    if not (0.06 <= along <= 0.14 and side <= 0.04):
        raise PhysFail("push_failed", f"object {i} moved {along * 100:.1f} cm along {d}, {side * 100:.1f} cm aside")
    return {"moved_m": [round(along, 4), round(side, 4)]}
