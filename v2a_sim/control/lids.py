"""Controllers of ``open`` and ``close``: the lid turned on its hinge through contact.

The suction cup takes hold of the lid's top face near its free edge (a
vacuum lifter; a finger pinch on the small knob slid out of the pads) and the
hand follows the lid's arc about the hinge, turning with it, in closed loop
on the measured hinge angle; past the vertical the lid's own weight carries
it to its stop (open) or onto the rim (closed).  The verdict is the angle.
"""
from __future__ import annotations

import math
import os

import numpy as np

from . import ik as ik_mod
from .moves import controller
from .hands import _lowered_empty
from .rig import PhysFail

OPEN_RAD, CLOSED_RAD = 1.0, 0.15  # hinge angle past which a lid counts as open / closed
OPEN_GOAL, CLOSE_GOAL = 1.75, 0.25
LEAD = 0.3  # rad the commanded arc runs ahead of the measured hinge angle
COMPLIANCE = 0.1  # arm servo stiffness scale while the hand follows the hinge
HAND_SHARE = 1.0  # share of the lid's turn the hand turns with it (0.5 dragged the pot)


EXPERIMENTAL = os.environ.get("V2A_LIDS", "") == "experimental"


def _lid(rig) -> int:
    if not EXPERIMENTAL:
        raise PhysFail("unsupported", "open/close have no reliable physical controller yet (the lid lags "
                       "the hand and the pot is dragged); set V2A_LIDS=experimental to try the suction-arc one")
    i = _lowered_empty(rig)
    if not rig.ph.twin.objects[i].lid_hinge:
        raise PhysFail("no_lid", f"object {i} has no lid")
    return i


def lid_point(ph, i: int, theta: float, reach: float = 1.6) -> tuple:
    """(world point, outward normal) of the suction spot on object i's lid with the hinge at theta.

    The spot is on the lid's top face, 80 % of the way from the hinge to the far
    edge (clear of the knob at the middle).
    """
    m = ph.model
    name = ph.twin.objects[i].body
    lid = m.body(f"{name}_lid").id
    g = m.geom(f"{name}_lid_collision").id
    centre, half = m.geom_pos[g], m.geom_size[g]
    hx = float(centre[0])
    top = float(centre[2] + (half[1] if m.geom_type[g] == 5 else half[2]))  # cylinder: size[1] is half height
    k = np.array([reach * hx, 0.0, top])
    c, s = math.cos(theta), math.sin(theta)
    local = np.array([c * k[0] - s * k[2], 0.0, s * k[0] + c * k[2]])  # about -y by theta
    obj = ph.obj_mat(i)
    return ph.data.xpos[lid] + obj @ local, obj @ np.array([-s, 0.0, c])


def axis_rot(axis, angle: float) -> np.ndarray:
    """Rotation matrix about a unit axis (Rodrigues)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)


CUP_REACH = 0.0146 - 0.004  # tcp to the extended cup's face, less a 4 mm press


def cup_pose(ph, i: int, theta: float, hand0) -> tuple:
    """(tcp position, orientation) with the cup on the lid spot, the hand turned with the lid."""
    p, n = lid_point(ph, i, theta)
    axis = ph.obj_mat(i) @ np.array([0.0, -1.0, 0.0])
    mat = axis_rot(axis, HAND_SHARE * theta) @ hand0  # the wrist turns less than the lid; the cup tilts on it
    return p - CUP_REACH * mat[:, 2], mat


def _turn_lid(rig, i: int, goal: float) -> dict:
    """Suction on the lid, the cup carried along the lid's arc until the hinge reads ``goal``."""
    ph = rig.ph
    a0 = ph.lid_angle(i)
    allowed = rig.allowed(i)
    rig.turn(ph.obj_yaw(i) + math.pi / 2, allowed=allowed)
    ph.set_fingers(0.04)
    hand0 = ph.tcp_mat()  # pointing down: the pose for a closed lid
    pos, mat = cup_pose(ph, i, a0, hand0)
    p = ph.tcp_pos()
    if a0 < 0.3:
        rig.line([p[0], p[1], max(p[2], pos[2] + 0.05)], allowed=allowed, step=0.06)
    rig.go(pos + 0.05 * lid_point(ph, i, a0)[1], mat, allowed=allowed)
    ph.set_suction(0.06, on=False)
    rig.line(pos, allowed=allowed, step=0.02, mat=mat)
    ph.set_suction(0.06, on=True)
    rig.tick(10, allowed)
    if not ph.cup_touches(i):
        ph.set_suction(0.0, on=False)
        raise PhysFail("no_grip", f"the suction cup found no grip on the lid of object {i}")
    sign = 1.0 if goal > a0 else -1.0
    th = a0
    ph.set_arm_stiffness(COMPLIANCE)  # the hinge guides a compliant hand (a stiff one drags the pot)
    rig.continuous = True
    try:
        for _ in range(24):  # closed loop: each step leads the measured hinge angle by LEAD
            if sign * (ph.lid_angle(i) - goal) >= 0 or not ph.cup_touches(i):
                break
            th = float(ph.lid_angle(i) + sign * LEAD)
            pos, mat = cup_pose(ph, i, th, hand0)
            rig.go(pos, mat, speed=0.2, allowed=allowed, settle=2, tol=None)
    finally:
        ph.set_arm_stiffness(1.0)
        rig.continuous = False
    ph.set_suction(0.0, on=False)
    rig.tick(5, allowed)
    pos, mat = cup_pose(ph, i, th, hand0)
    rig.line(pos - 0.05 * mat[:, 2], allowed=allowed, step=0.05, mat=mat)  # back off along the hand axis
    rig.tick(40, allowed)
    return {"hinge_rad": round(ph.lid_angle(i), 3)}


def lid_edge(ph, i: int, theta: float) -> np.ndarray:
    """World position of the free edge of object i's lid (top face) with the hinge at theta."""
    return lid_point(ph, i, theta, reach=2.0)[0]


def edge_push(rig, i: int, goal: float) -> None:
    """Closed fingertip against the lid's free edge, pushed round the hinge until it reads ``goal``.

    Opening pushes the edge from its far (+x) side, closing from the hinge (-x) side;
    the arm is compliant so the hinge, not the arm, decides the path.
    """
    ph = rig.ph
    allowed = rig.allowed(i)
    sign = 1.0 if goal > ph.lid_angle(i) else -1.0
    ex = ph.obj_mat(i)[:, 0]
    ph.set_fingers(0.0)
    down = ik_mod.down_mat(ph.obj_yaw(i) + math.pi / 2)
    th = ph.lid_angle(i)
    side = 0.016 * sign  # fingertip beside the edge, on the side the push comes from
    e = lid_edge(ph, i, th)
    p = ph.tcp_pos()
    rig.go([p[0], p[1], max(p[2], e[2] + 0.06)], down, allowed=allowed)
    rig.go(e + side * ex + [0, 0, 0.06], down, allowed=allowed)
    rig.line(e + side * ex + [0, 0, -0.004], allowed=allowed, step=0.02, mat=down)
    ph.set_arm_stiffness(COMPLIANCE)
    try:
        for _ in range(20):
            th = ph.lid_angle(i)
            if sign * (th - goal) >= 0:
                break
            e = lid_edge(ph, i, th + sign * LEAD)
            rig.go(e + side * 0.3 * ex + [0, 0, -0.004], down, speed=0.2, allowed=allowed, settle=2, tol=None)
    finally:
        ph.set_arm_stiffness(1.0)
    p = ph.tcp_pos()
    rig.go(p + side * 2.0 * ex + [0, 0, 0.04], down, allowed=allowed)


@controller("open")
def open_(rig, _=None) -> dict:
    i = _lid(rig)
    if rig.ph.lid_angle(i) > OPEN_RAD:
        raise PhysFail("already_open", f"object {i} is already open")
    out = _turn_lid(rig, i, OPEN_GOAL)
    if rig.ph.lid_angle(i) < OPEN_RAD:
        raise PhysFail("lid_stuck", f"the lid of object {i} stopped at {rig.ph.lid_angle(i):.2f} rad")
    return out


@controller("close")
def close(rig, _=None) -> dict:
    i = _lid(rig)
    if rig.ph.lid_angle(i) < CLOSED_RAD:
        raise PhysFail("already_closed", f"object {i} is already closed")
    edge_push(rig, i, 1.35)
    rig.tick(60, rig.allowed(i))  # past the vertical the lid falls onto the rim
    out = {"hinge_rad": round(rig.ph.lid_angle(i), 3)}
    if rig.ph.lid_angle(i) > CLOSED_RAD:
        raise PhysFail("lid_stuck", f"the lid of object {i} stopped at {rig.ph.lid_angle(i):.2f} rad")
    return out
