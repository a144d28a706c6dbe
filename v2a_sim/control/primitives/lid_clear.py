"""A held part lowered over a container whose lid stands open: the hand's yaw (``clear_of_lid``).

The yaw the descent checks clear of the other objects and of the open lid, else the first clear one
within a quarter turn, else the hinge rule (the hand's 20 cm bar parallel to the hinge); a rim grip
turns about the held part's centre (``turn_held``).
"""
from __future__ import annotations

import math

import numpy as np

from ..constants import FINGER_OPEN
from ..poses.descent import minded, open_lid_geoms
from ..poses.lid import OPEN_RAD, inside, lid_of
from ..poses.placement import placement_bottom
from ..twin import geometry as geo
from ..twin import ik as ik_mod
from ..twin.kinematics import path_hits
from .turns import turn_to


def clear_of_lid(rig, j: int) -> None:
    """Before lowering a held part over j: keep the hand's yaw when the kinematic check of the
    descent (every link, the fingers open as for the release) keeps off the objects it minds and
    off j's lid standing open, else the first clear yaw in 15-degree steps either way up to a
    quarter turn; when none is, the lid rule of :func:`_lid_rule`."""
    ph = rig.ph
    dont = minded(rig, j, rig.descent_avoid)[0] | frozenset(inside(ph, j))  # and what j holds
    p = ph.tcp_pos()
    goal = placement_bottom(rig, j) + rig.hold_dz
    zs = np.linspace(p[2], goal, 2 + int(max(p[2] - goal, 0.0) / 0.06))[1:]
    forbid = open_lid_geoms(ph, j)

    def clear(yaw):
        xy = held_turned(rig, yaw)
        return path_hits(rig, [((xy[0], xy[1], z), ik_mod.down_mat(yaw)) for z in zs], dont, fingers=FINGER_OPEN,
                         forbid=forbid) == set()
    if clear(rig.yaw):
        return
    for k in (1, -1, 2, -2, 3, -3, 4, -4, 5, -5, 6):
        yaw = rig.yaw + k * math.pi / 12
        if clear(yaw):
            turn_held(rig, yaw)
            return
    _lid_rule(rig, j)


def held_turned(rig, yaw: float) -> np.ndarray:
    """The tcp's xy that keeps the held part's centre where it is when the hand turns to ``yaw``: a rim
    grip holds a bowl 4 cm off the tcp, and a turn about the tcp carried it off the cavity (it was put
    in 5.7 cm off a food box's centre, tilted on the rim, and the lid closed onto it)."""
    ph = rig.ph
    c, p = ph.obj_pos(rig.held)[:2], ph.tcp_pos()[:2]
    t = yaw - rig.yaw
    rot = np.array([[math.cos(t), -math.sin(t)], [math.sin(t), math.cos(t)]])
    return c + rot @ (p - c)


def turn_held(rig, yaw: float) -> None:
    """Turn the hand to finger yaw ``yaw`` about the held part's centre (one move, at this height)."""
    xy, z = held_turned(rig, yaw), rig.ph.tcp_pos()[2]
    rig.yaw = yaw
    rig.go([xy[0], xy[1], z], ik_mod.down_mat(yaw), allowed=rig.allowed())


def _lid_rule(rig, j: int) -> None:
    """Over container j with its lid open, turn the hand (20 cm along the fingers' closing axis)
    parallel to the hinge when its bar would reach over the hinge line (into the lid standing
    there) and the turned bar keeps 3 cm from the other objects' footprints."""
    ph = rig.ph
    if not ph.twin.objects[j].lid_hinge or ph.lid_angle(j) < OPEN_RAD:
        return
    lid = lid_of(ph, j)
    c = ph.tcp_pos()[:2]
    reach = float(np.dot(c - lid.hinge[:2], lid.ex[:2]))  # tcp to the hinge line
    u = np.array([math.cos(rig.yaw), math.sin(rig.yaw)])
    if geo.HAND_HALF_LEN * abs(float(u @ lid.ex[:2])) < reach - 0.01:
        return
    yaw = ph.obj_yaw(j) + math.pi / 2
    v = np.array([math.cos(yaw), math.sin(yaw)])
    bar = [c + t * v for t in np.linspace(-geo.HAND_HALF_LEN, geo.HAND_HALF_LEN, 9)]
    others = [k for k in range(ph.n) if k != j and k != rig.held and k not in inside(ph, j)]
    if min((geo.footprint_gap_point(ph, k, q) for k in others for q in bar), default=1.0) > 0.03:
        if rig.rim:  # about the held bowl's centre, the nearer of the two yaws
            turn_held(rig, rig.yaw + (yaw - rig.yaw + math.pi / 2) % math.pi - math.pi / 2)
        else:
            turn_to(rig, yaw, rig.allowed())
