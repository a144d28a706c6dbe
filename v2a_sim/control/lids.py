"""Controllers of ``open`` and ``close``: the lid turned on its hinge through contact.

The fingers pinch the lid's knob (finger axis along the hinge axis, so the
knob can turn between the pads like a pin) and the tcp follows the knob's arc
about the hinge; past the vertical the lid's own weight carries it to its
stop (open) or onto the rim (closed).  The verdict is the hinge angle.
"""
from __future__ import annotations

import math

import numpy as np

from .moves import controller
from .hands import _lowered_empty
from .rig import PhysFail

OPEN_RAD, CLOSED_RAD = 1.0, 0.15  # hinge angle past which a lid counts as open / closed
OPEN_GOAL, CLOSE_GOAL = 1.75, 0.25


def _lid(rig) -> int:
    i = _lowered_empty(rig)
    if not rig.ph.twin.objects[i].lid_hinge:
        raise PhysFail("no_lid", f"object {i} has no lid")
    return i


def knob_at(ph, i: int, theta: float) -> np.ndarray:
    """World position of object i's lid knob with the hinge at ``theta``."""
    m = ph.model
    name = ph.twin.objects[i].body
    lid = m.body(f"{name}_lid").id
    knob = m.geom(f"{name}_lid_knob_collision").id
    k = m.geom_pos[knob].copy()
    c, s = math.cos(theta), math.sin(theta)
    local = np.array([c * k[0] - s * k[2], k[1], s * k[0] + c * k[2]])  # about -y by theta
    obj = ph.obj_mat(i)
    hinge = ph.data.xpos[lid]
    return hinge + obj @ local


def _turn_lid(rig, i: int, goal: float) -> dict:
    ph = rig.ph
    a0 = ph.lid_angle(i)
    allowed = rig.allowed(i)
    rig.turn(ph.obj_yaw(i) + math.pi / 2, allowed=allowed)
    ph.set_fingers(0.02)
    k0 = knob_at(ph, i, a0)
    p = ph.tcp_pos()
    rig.line([p[0], p[1], max(p[2], k0[2] + 0.06)], allowed=allowed, step=0.06)
    rig.go(k0 + [0, 0, 0.06], allowed=allowed)
    rig.line(k0 + [0, 0, 0.004], allowed=allowed, step=0.02)
    ph.set_fingers(0.0, 30.0)
    rig.tick(15, allowed)
    for th in np.linspace(a0, goal, 14)[1:]:
        rig.go(knob_at(ph, i, th) + [0, 0, 0.004], speed=0.3, allowed=allowed, settle=1)
    ph.set_fingers(0.04)
    rig.tick(10, allowed)
    p = ph.tcp_pos()
    rig.line([p[0], p[1], p[2] + 0.05], allowed=allowed, step=0.05)
    rig.tick(40, allowed)
    return {"hinge_rad": round(ph.lid_angle(i), 3)}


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
    out = _turn_lid(rig, i, CLOSE_GOAL)
    if rig.ph.lid_angle(i) > CLOSED_RAD:
        raise PhysFail("lid_stuck", f"the lid of object {i} stopped at {rig.ph.lid_angle(i):.2f} rad")
    return out
