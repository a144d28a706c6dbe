"""Controllers of the appliance primitives, press_button and fill, and the twin's liquid column.

``press_button`` lowers the closed fingertip onto the button body until its slide travels past
``BUTTON_ON_M`` (the switch is a latch); ``fill`` sets the liquid column of an open, upright, empty
cavity (the twin has no fluid: pouring is modelled, its preconditions are physical); ``spill`` empties
it when the opening faces down (a flip).
"""
from __future__ import annotations

import math

import mujoco
import numpy as np

from ...sim import objects as objects_mod
from ..errors import FailCode, PhysFail
from ..motion.guards import lowered_empty
from ..poses.descent import open_lid_geoms
from ..registry import controller
from ..twin import geometry as geo
from ..twin import ik as ik_mod
from ..twin.kinematics import path_hits
from .turns import reachable_turn

POUR_ABOVE_RIM = 0.04  # m: the tcp over the cavity's rim while the liquid is poured in


def spill(rig, i: int) -> None:
    """The liquid column leaves a container whose opening faces down."""
    ph = rig.ph
    if ph.liquid_mass(i) > 0:
        set_liquid(rig, i, 0.0)
        rig.notes.append(f"the liquid of object {i} spilled")


def set_liquid(rig, i: int, fraction: float) -> None:
    ph = rig.ph
    objects_mod.set_fill(ph.model, ph.twin.objects[i], fraction)
    mujoco.mj_setConst(ph.model, ph.scratch)


@controller("press_button")
def press_button(rig, _=None) -> dict:
    i = lowered_empty(rig)
    ph = rig.ph
    b = ph.twin.objects[i].button_slide
    if not b:
        raise PhysFail(FailCode.NOT_POWERED, f"object {i} has no button to press")
    bpos = ph.data.xpos[ph.model.body(b[:-len("_slide")]).id].copy()
    ph.set_fingers(0.0)
    top = bpos[2] + 0.010
    clear = max(ph.tcp_pos()[2], ph.obj_pos(i)[2] + ph.height[i] + 0.03)
    rig.line([*ph.tcp_pos()[:2], clear], allowed=rig.allowed(i))
    out = bpos[:2] - ph.obj_pos(i)[:2]  # the hand's long (finger) axis along the body, not into it
    way = [[*ph.tcp_pos()[:2], clear], [bpos[0], bpos[1], clear], [bpos[0], bpos[1], top - 0.012]]
    rig.turn(press_yaw(rig, math.atan2(out[1], out[0]) + math.pi / 2, way), allowed=rig.allowed(i), exact=True)
    rig.go([bpos[0], bpos[1], clear], allowed=rig.allowed(i))
    bgeom = ph.model.geom(b[:-len("_slide")] + "_collision").id
    z = clear
    while z > top + 0.03:  # down to just above the button, stopping on the body
        z = max(z - 0.02, top + 0.03)
        rig.go([bpos[0], bpos[1], z], speed=0.2, allowed=rig.allowed(i), settle=1, tol=None)
        _body_in_the_way(rig, i, bgeom)
    peak, was = 0.0, rig.switch[i]
    while z > top - 0.012:
        z -= 0.002
        rig.go([bpos[0], bpos[1], z], speed=0.1, allowed=rig.allowed(i), settle=1, tol=None)
        peak = max(peak, ph.button_travel(i))
        if peak < 0.001:
            _body_in_the_way(rig, i, bgeom)
        if peak > objects_mod.BUTTON_ON_M + 0.001:
            break
    rig.line([bpos[0], bpos[1], clear], allowed=rig.allowed(i), step=0.06)
    if peak < objects_mod.BUTTON_ON_M:
        raise PhysFail(FailCode.NOT_PRESSED, f"the button of object {i} travelled only {peak * 1000:.1f} mm")
    rig.switch[i] = not was
    return {"travel_mm": round(peak * 1000, 2), "on": rig.switch[i]}


def press_yaw(rig, yaw: float, way) -> float:
    """Of the two finger yaws along the body (yaw, yaw + pi), the nearer the hand's that IK reaches
    pointing down at every point of the press's way, else the other if it does, else the nearer:
    beside the base (0.44, -0.13 to -0.18 m) the nearer one was past joint 7's range over the button."""
    near = rig.yaw + (yaw - rig.yaw + math.pi / 2) % math.pi - math.pi / 2
    for y in (near, near + math.pi if near < rig.yaw else near - math.pi):
        if all(rig.reaches(p, ik_mod.down_mat(y)) for p in way):
            return y
    return near


def _body_in_the_way(rig, i: int, bgeom: int) -> None:
    ph = rig.ph
    g1, g2 = ph.contacts()
    for a, b in zip(g1, g2):
        if (ph.arm_geom[a] and ph.owner[b] == i and b != bgeom) or (ph.arm_geom[b] and ph.owner[a] == i and a != bgeom):
            raise PhysFail(FailCode.BUTTON_BLOCKED, f"the hand meets the body of object {i} before its button")


@controller("fill")
def fill(rig, _=None) -> dict:
    i = lowered_empty(rig)
    ph = rig.ph
    info = ph.twin.objects[i]
    if not info.liquid:
        raise PhysFail(FailCode.NOT_FILLABLE, f"object {i} has no cavity that holds liquid")
    if info.lid_hinge and ph.lid_angle(i) < 1.0:
        raise PhysFail(FailCode.LID_CLOSED, f"the lid of object {i} is closed ({ph.lid_angle(i):.2f} rad)")
    if ph.obj_up(i) < 0.9:
        raise PhysFail(FailCode.NOT_UPRIGHT, f"object {i} is not upright")
    if ph.liquid_mass(i) > 0:
        raise PhysFail(FailCode.ALREADY_FILLED, f"object {i} is already full")
    c, r, _, rim = geo.cavity(ph, i)
    rig.line([*ph.tcp_pos()[:2], max(ph.tcp_pos()[2], rim + POUR_ABOVE_RIM)], allowed=rig.allowed(i))
    reachable_turn(rig, [c[0], c[1], rim + POUR_ABOVE_RIM], rig.allowed(i))
    z, yaw = _pour_pose(rig, i, c, rim)
    if yaw != rig.yaw:
        rig.turn(yaw, allowed=rig.allowed(i), exact=True)
    rig.go([c[0], c[1], z], allowed=rig.allowed(i))
    set_liquid(rig, i, 0.8)
    rig.tick(25, rig.allowed(i))
    if ph.liquid_mass(i) <= 0 or ph.obj_up(i) < 0.9:
        raise PhysFail(FailCode.SPILLED, f"the liquid did not stay in object {i}")
    return {"liquid_g": round(ph.liquid_mass(i) * 1000, 1)}


def _pour_pose(rig, i: int, c, rim: float) -> tuple:
    """(tcp height, finger yaw) over the cavity centre ``c`` for pouring: the lowest of POUR_ABOVE_RIM
    over the rim up to where the hand is, in 1 cm steps, at the hand's yaw, else along the hinge, whose
    way there keeps the arm off object i's own open lid and the other objects (a kettle's lid standing
    at its stop was pushed by the hand coming down over the cavity: the 2.4 kg kettle tipped over and
    spilled); POUR_ABOVE_RIM over the rim at the hand's yaw when none is."""
    ph = rig.ph
    p = ph.tcp_pos()
    forbid = open_lid_geoms(ph, i)
    yaws = [rig.yaw] + ([rig.near_yaw(ph.obj_yaw(i) + math.pi / 2 + t) for t in (0.0, math.pi)] if forbid else [])
    opening = ph.finger_opening()
    low = rim + POUR_ABOVE_RIM
    for z in [low, *np.arange(low + 0.01, p[2] + 0.005, 0.01)]:
        for y in yaws:
            mat = ik_mod.down_mat(y)
            poses = [(p, mat), ([c[0], c[1], p[2]], mat), ([c[0], c[1], z], mat)]
            if path_hits(rig, poses, rig.allowed(i), fingers=opening, forbid=forbid) == set():
                return float(z), y
    return low, rig.yaw
