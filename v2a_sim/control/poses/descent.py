"""Lowering the empty hand next to an object (``move::down``): the pose by kind (straddled at
grasp height, taken by the rim, hovering, over a suction spot), the approach yaw, and the
kinematic checks of the descent (a close neighbour not in ``avoid`` is not looked for, as the
engine has it).  The rim grip's pose and checks are in :mod:`.rim`."""
from __future__ import annotations

import math

import numpy as np

from ..constants import FINGER_OPEN
from ..twin import geometry as geo
from ..twin import ik as ik_mod
from ..twin.kinematics import path_hits
from ..twin.physics import CUP_EXT_M

HOVER = 0.015  # fingertips above an object's top when not straddling it
CUP_DESCENT = 0.012  # m: how far below the hover pose the kinematic check follows the suction cup's descent


def grasp_height(ph, j: int) -> float:
    h = ph.height[j]
    return float(min(max(h / 2.0, h - 0.03, 0.013), h - 0.006) + ph.obj_pos(j)[2])


CHECK_MARGIN = 0.005  # m: clearance a descent's kinematic check asks for first (the real hand ran 3-5 mm off
# the checked path, lagging the servos or pressed aside by a fingertip, and met a can the check had cleared)
MARGINS = (CHECK_MARGIN, CHECK_MARGIN / 2, 0.0)  # tried in turn: the roomiest pose first (a glass beside a
# pot: a yaw checked with 0.1 mm to spare met the pot's rim; one with 2.5 mm passed)
ROOMY = MARGINS[:2]  # the margins a straddle asks of every pointing-down and leaning pose before any without room
CUP_OPENING = 0.03  # m: finger opening over a suction grasp: the 2.4 cm cup passes between the pads
OFFSET_REACH = 0.3  # of an attach-grip part's length: how far along it an off-centre suction spot may be
OFFSET_REACH_FAR = 0.42  # ... when no spot within OFFSET_REACH is clear at any margin: the wrist (link 6, 8.8 cm
# off the flange axis on the robot's side, its underside about 17 cm above the tcp) passes over a 21 cm coffee maker
# 6.6 cm from a spoon at every yaw and every elbow swivel of the nearly stretched arm; 6 cm along the spoon it does not


def offset_spot(rig, j: int, avoid, c, z, descent, free: bool, fingers: float, margin: float,
                 share: float = OFFSET_REACH) -> tuple:
    """(yaw, centre, tcp height) over the first flat patch along the part's long axis, nearest its
    centre first and at most ``share`` of its length from it, whose descent checks clear; (None,
    c, z) when none is.  A knife beside a soda can: over its middle every yaw of the 5 cm wide hand
    met the can; 4.5 cm along the blade the hand passes beside it."""
    ph = rig.ph
    reach = share * max(ph.scene.objects[j].bbox[:2])
    for xy, sz in geo.long_axis_spots(ph, j, reach):
        if np.linalg.norm(xy - c[:2]) < 0.01:
            continue  # the centre spot, already checked
        path, n_high = descent(xy, sz + HOVER)
        yaw = clear_yaw(rig, j, avoid, path, free, n_high, fingers, (margin,))
        if yaw is not None:
            return yaw, np.array([xy[0], xy[1], c[2]]), sz + HOVER
    return None, c, z


def minded(rig, j: int, avoid) -> tuple:
    """(objects the lowering at j must not touch at its last pose, and before it: the open fingers
    also stay off j until then); a close neighbour not in ``avoid`` is not looked for."""
    ph = rig.ph
    dont = frozenset({j} | {k for k in range(ph.n) if k != j and not geo.minded_near(ph, j, k, avoid)
                            and not geo.far_at_rest(ph, j, k)} | rig.allowed())
    return dont, (dont - {j} if j not in rig.allowed() else dont)


def clear_yaw(rig, j: int, avoid, path, free: bool, n_high: int = 0, fingers: float = FINGER_OPEN,
               margins=MARGINS):
    """Approach yaw for lowering at j along ``path`` (its first ``n_high`` points the descent from
    the hand's height to above the object): the first of the geometric candidates
    (:func:`geometry.approach_yaws`, each also turned by pi, and a quarter turn when ``free``)
    whose IK poses keep every link off the objects the controller minds (avoided ones and those
    beyond the clearance; a close neighbour not in ``avoid`` is not looked for, as the engine
    has it), and the open fingers off the object itself until the last pose, every candidate in
    order; None when none is clear."""
    order = yaw_order(rig, j, avoid, free)
    for margin in margins:  # a yaw with room for the servos' tracking error first
        for yy in order:
            if descent_clear(rig, j, avoid, path, n_high, yy, fingers, margin):
                return yy
    return None


def yaw_order(rig, j: int, avoid, free: bool) -> list:
    """The candidate finger yaws of :func:`clear_yaw`, in the order it tries them."""
    cands = geo.approach_yaws(rig.ph, j, avoid)
    near = rig.near_yaw
    order = []
    for y in cands:
        turns = [(0, 0.0), (0, math.pi)] + ([(1, math.pi / 2), (1, -math.pi / 2)] if free else [])
        order += [yy for _, yy in sorted(((q, near(y + t)) for q, t in turns),
                                         key=lambda v: (v[0], abs(v[1] - rig.yaw)))]
    return order


def descent_clear(rig, j: int, avoid, path, n_high: int, yaw: float, fingers: float = FINGER_OPEN,
                   margin: float = 0.0, sweep: bool = True, mat=None, bodies: bool | None = None) -> bool:
    """The descent along ``path`` at finger yaw ``yaw`` is reachable (its last pose and the one
    above the object, from the current or the rest posture, as the IK-only choice) and keeps
    every link off what the lowering minds.  ``bodies`` (default: for a finger straddle) raises the
    arm bodies' margins too, so the margin really counts (``kinematics.path_hits``); a hover's and a
    suction descent's checks keep the geoms' margins alone: counted there, the margin turned the
    hand to other yaws before ``open``, ``press_button`` and pushes, and on test 4501-5500 a pot's
    lid fell back, a press and a push went out of reach and an open ran past its time (9 plans)."""
    if bodies is None:
        bodies = geo.straddles(rig.ph, j) and rig.ph.scene.objects[j].aff.grip != "attach"
    mat = ik_mod.down_mat(yaw) if mat is None else mat  # a leaning hand (tilt.py) passes its own
    if not all(rig.reaches(p, mat) for p in (path[-1], path[n_high])):
        return False
    dont, above = minded(rig, j, avoid)
    poses = [(p, mat, above) for p in path[:-1]] + [(path[-1], mat, dont)]
    forbid = open_lid_geoms(rig.ph, j)
    if path_hits(rig, poses, dont, fingers=fingers, forbid=forbid, margin=margin, bodies=bodies) != set():
        return False
    if rig.ph.scene.objects[j].aff.grip == "attach" and not cup_clear(rig, path[-1], mat, dont, fingers, margin,
                                                                        bodies):
        return False
    if not sweep or not geo.straddles(rig.ph, j):
        return True
    # the fingers then close on the sides: what stands between a finger and the body is swept too
    width = min(geo.grip_width(rig.ph, j, yaw, path[-1][2] - 0.02), FINGER_OPEN)
    end = rig.ik.solve(path[-1], mat, rig.q)
    end = end if end.ok else rig.ik.solve(path[-1], mat, ik_mod.REST)
    return path_hits(rig, [(path[-1], mat, dont)], dont, fingers=width, forbid=forbid, q0=end.q, margin=margin,
                     bodies=bodies) == set()


def cup_clear(rig, low, mat, dont, fingers: float, margin: float, bodies: bool = False) -> bool:
    """The suction cup run out at the hover pose (CUP_DESCENT above ``low``), as grasp::attach does, keeps
    off what the lowering minds: the 2.4 cm cup reaches to the part's top and overhangs a fork's edge by
    4 mm; the check with the cup retracted (its face 4.5 cm over the tcp) passed a fork 5 mm from a
    chopping board whose top stands above the fork's, and the cup met the board."""
    p = (low[0], low[1], low[2] + CUP_DESCENT)
    end = rig.ik.solve(p, mat, rig.q)
    end = end if end.ok else rig.ik.solve(p, mat, ik_mod.REST)
    return path_hits(rig, [(p, mat, dont)], dont, fingers=fingers, q0=end.q, margin=margin, cup=CUP_EXT_M,
                     bodies=bodies) == set()


def open_lid_geoms(ph, j: int) -> frozenset:
    """The geoms of object j's lid when it stands open: a hand lowered at j must not push it shut."""
    hinge = ph.twin.objects[j].lid_hinge
    if not hinge or ph.lid_angle(j) < 1.0:
        return frozenset()
    m = ph.model
    return frozenset(np.nonzero(m.geom_bodyid == m.jnt_bodyid[m.joint(hinge).id])[0].tolist())


def wide_straddle(rig, j: int, avoid, z: float, descent, tilt: float = 0.0) -> tuple:
    """(yaw, centre) of a straddle off the narrow axis: finger yaws in 15-degree steps whose closing
    line meets the body no wider than the fingers' span (a mug's cylinder beside its handle, read
    from the collision hulls above the pads' lower edge), the tcp centred on the body's extent
    along it, the first whose descent is clear; (None, the object's centre) when none is.  ``tilt``:
    the hand leaning that much about its finger axis (tilt.py)."""
    ph = rig.ph
    c = ph.obj_pos(j)
    pts = geo.body_points(ph, j, z - 0.02)
    if len(pts) == 0:
        return None, c
    near = rig.near_yaw
    done = {round(near(y) % math.pi, 3) for y in geo.approach_yaws(ph, j, avoid)}
    cands = []
    for k in range(12):
        y = near(k * math.pi / 12)
        u = np.array([math.cos(y), math.sin(y)])
        w = (pts[:, :2] - c[:2]) @ u
        if round(y % math.pi, 3) in done or w.max() - w.min() > geo.FINGER_SPAN - 0.005:
            continue
        cands.append((w.max() - w.min(), y, c[:2] + u * (w.max() + w.min()) / 2))
    for _, y, xy in sorted(cands, key=lambda v: v[0]):
        path, n_high = descent(xy)
        for yy in (y, near(y + math.pi)):
            if descent_clear(rig, j, avoid, path, n_high, yy, mat=ik_mod.down_mat(yy, tilt, "y") if tilt else None):
                return yy, np.array([xy[0], xy[1], c[2]])
    return None, c


def reachable_down_yaw(rig, points, yaw: float, free: bool) -> float:
    """The yaw nearest the current hand among yaw, yaw + pi (and, when the object allows,
    yaw +- pi/2) whose poses at ``points`` IK reaches; ``yaw`` itself when none does."""
    cands = [(0, yaw), (0, yaw + math.pi)] + ([(1, yaw + math.pi / 2), (1, yaw - math.pi / 2)] if free else [])
    cands = [(q, rig.near_yaw(y)) for q, y in cands]
    cands = [y for q, y in sorted(cands, key=lambda c: (c[0], abs(c[1] - rig.yaw)))]
    for y in cands:
        if all(rig.reaches(p, ik_mod.down_mat(y)) for p in points):
            return y
    return cands[0]
