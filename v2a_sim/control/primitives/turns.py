"""Turning the pointing-down hand in place to a finger yaw IK reaches (before a lid, a pour, a
held part's descent beside an open lid)."""
from __future__ import annotations

import math

from ..poses.lid import reaches
from ..twin import ik as ik_mod
from ..twin.kinematics import path_hits


def turn_to(rig, yaw: float, allowed, exact: bool = False) -> bool:
    """Turn the hand (pointing down, where it is) to finger yaw ``yaw`` or ``yaw + pi``, whichever
    IK reaches, the nearer first (``yaw`` first when ``exact``); stays as it is (False) when
    neither does."""
    p = rig.ph.tcp_pos()
    cands = [yaw, yaw + math.pi]
    if not exact:
        cands.sort(key=lambda y: abs((y - rig.yaw + math.pi) % (2 * math.pi) - math.pi))
    for y in cands:
        y = rig.near_yaw(y) if not exact else y
        mat = ik_mod.down_mat(y)
        if rig.reaches(p, mat):
            rig.turn(y, allowed=allowed, exact=True)
            return True
    return False


def reachable_turn(rig, point, allowed) -> None:
    """Before the hand (pointing down, where it is) goes to ``point``: when IK does not reach it at
    the hand's yaw, turn in place to the nearest of yaw + pi, yaw +- pi/2 that reaches both this
    place and ``point`` and whose turn and move keep the arm off the other objects (a kinematic
    check); as it is when none does."""
    p = rig.ph.tcp_pos()
    if reaches(rig, [p, point], ik_mod.down_mat(rig.yaw)):
        return
    for y in (rig.yaw + math.pi, rig.yaw + math.pi / 2, rig.yaw - math.pi / 2):
        mat = ik_mod.down_mat(y)
        if reaches(rig, [p, point], mat) and path_hits(rig, [(p, mat), (point, mat)], allowed) == set():
            rig.turn(y, allowed=allowed, exact=True)
            return
