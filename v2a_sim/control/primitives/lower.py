"""The empty hand's lowering next to an object (``move::down`` empty) and the rise of a leaning one.

The poses come from :mod:`..poses` (descent, rim, tilt): here the hand is turned, moved over the
spot and lowered along the checked path; ``Rig.tilt`` and ``Rig.spot`` record how it came down.
"""
from __future__ import annotations

import math

import numpy as np

from ..constants import FINGER_HALF_OPEN, FINGER_OPEN
from ..motion.rig import JOINT_SPEED, MIN_MOVE_S
from ..poses.descent import (
    CHECK_MARGIN,
    CUP_DESCENT,
    CUP_OPENING,
    HOVER,
    MARGINS,
    OFFSET_REACH_FAR,
    clear_yaw,
    grasp_height,
    offset_spot,
    reachable_down_yaw,
    wide_straddle,
    yaw_order,
)
from ..poses.lid import open_lid_margin
from ..poses.rim import RIM_DEPTH, clear_rim, rim_grip
from ..poses.tilt import (
    LEVEL_FROM,
    OVER,
    SHIFT_RISE,
    SHIFTS,
    away_dirs,
    dense,
    knot_poses,
    roomy_yaw,
    tilted_wide,
    tilted_yaw,
)
from ..poses.tilt import mat as tilt_mat
from ..twin import geometry as geo
from ..twin import ik as ik_mod
from ..twin.ik import SMOOTH_PEAK
from ..twin.kinematics import path_hits


def lower_at(rig, j: int, avoid) -> dict:
    ph = rig.ph
    rig.rim, rig.spot, rig.tilt = False, None, 0.0
    if rim_grip(ph, j):
        return lower_at_rim(rig, j, avoid)
    attach = ph.scene.objects[j].aff.grip == "attach"
    straddle = geo.straddles(ph, j) and not attach
    # over a suction grasp the fingers only clear the cup (6.4 cm across their backs, not 11.4 cm:
    # open wide they met a soda can or a kettle's lever beside a knife the cup reaches)
    fingers = CUP_OPENING if attach else FINGER_OPEN
    ph.set_fingers(fingers / 2)
    c = ph.obj_pos(j)
    z = grasp_height(ph, j) if straddle else c[2] + ph.height[j] + HOVER
    spot = geo.flat_spot(ph, j) if attach else None
    if spot is not None and np.linalg.norm(spot[0] - c[:2]) < 0.03:  # where the cup seals, near the centre of mass
        c = np.array([spot[0][0], spot[0][1], c[2]])
        z = spot[1] + HOVER
    above = ph.obj_pos(j)[2] + ph.height[j] + 0.04
    free = not straddle or geo.narrow_yaw(ph, j)[1] > 0.8 * max(ph.scene.objects[j].bbox[:2])
    top = ph.tcp_pos()[2]

    def descent(xy, zz=z):  # the whole descent is checked: from the hand's height (travel) down to zz
        # the cup's guarded descent: the extended cup reaches about 1.1 cm below the tcp, so from HOVER it
        # seals a few mm lower (3 cm, checked before, put the wrist into tall neighbours the hand never meets)
        low = zz - (CUP_DESCENT if attach else 0.0)
        hi = list(np.linspace(top, above, 2 + int((top - above) / 0.08))[:-1]) if top > above + 0.02 else []
        return [(xy[0], xy[1], h) for h in [*hi, *np.linspace(above, low, 4)]], len(hi)

    path, n_high = descent(c)
    yaw, tilt = roomy_yaw(rig, j, avoid, path, n_high, free, fingers, straddle, attach)
    if yaw is None and straddle:  # no clear yaw across the narrow side: any yaw the fingers pass the body at
        yaw, c = wide_straddle(rig, j, avoid, z, descent)
    if yaw is None and straddle:  # no pointing-down descent is clear: a hand leaning about its finger axis
        path, n_high = descent(c)
        found = tilted_yaw(rig, j, avoid, path, n_high, yaw_order(rig, j, avoid, free))
        if found is not None:
            yaw, tilt = found
        else:
            found = tilted_wide(rig, j, avoid, z, descent)
            if found is not None:
                yaw, tilt, c = found
    if yaw is None and attach:  # no roomy yaw over the centre: a spot farther along the part, else a tighter one
        for margin in MARGINS:
            if yaw is None and margin < CHECK_MARGIN:
                yaw = clear_yaw(rig, j, avoid, path, free, n_high, fingers, (margin,))
            if yaw is None:
                yaw, c, z = offset_spot(rig, j, avoid, c, z, descent, free, fingers, margin)
        for margin in MARGINS:  # farther along the part, where the wrist no longer passes over a tall neighbour
            if yaw is None:
                yaw, c, z = offset_spot(rig, j, avoid, c, z, descent, free, fingers, margin, OFFSET_REACH_FAR)
    if yaw is None:
        yaw = reachable_down_yaw(rig, [path[-1], path[n_high]], geo.approach_yaws(ph, j, avoid)[0], free)
    mat = None
    if tilt:
        mat, rig.yaw = tilt_mat(yaw, tilt), yaw
        rig.go(ph.tcp_pos(), mat, allowed=rig.allowed())
    else:
        rig.turn(yaw, allowed=rig.allowed(), exact=True)
    p = ph.tcp_pos()
    rig.go([c[0], c[1], p[2]], mat, allowed=rig.allowed())
    if tilt:
        follow_checked(rig, j, descent(c), mat)
    else:
        if p[2] > above + 0.02:
            rig.line([c[0], c[1], above], speed=0.8, allowed=rig.allowed(), step=0.1, mat=mat)
        rig.line([c[0], c[1], z], allowed=rig.allowed(j), step=0.04, mat=mat)
    rig.tilt = tilt
    rig.spot = (j, (float(c[0]), float(c[1])))  # where the hand came down at j (grasp::attach seals there)
    out = {"yaw": round(rig.yaw, 3), "straddle": straddle}
    if tilt:
        out["tilt"] = round(tilt, 3)
    return out


def follow_checked(rig, j: int, checked, mat) -> None:
    """A leaning hand goes down through the very waypoints its check saw (tilt.dense of the descent):
    lines of 4-10 cm steps swung its wrist 0.7 rad between IK waypoints the check never saw, and the
    lagging pads met an open lid's lever the checked poses cleared by 1.7 cm."""
    pts, n_high = dense(*checked)
    for k, q in enumerate(pts):
        rig.go(q, mat, speed=0.5, allowed=rig.allowed(j) if k >= n_high else rig.allowed(), settle=0)
    rig.tick(2, rig.allowed(j))
    rig.converge(pts[-1], rig.allowed(j))


def lower_at_rim(rig, j: int, avoid) -> dict:
    """Fingers open either side of the container's wall, on the rim point the hand can reach most freely."""
    ph = rig.ph
    c = ph.obj_pos(j)
    o = ph.scene.objects[j]
    r = min(o.bbox[0], o.bbox[1]) / 2.0
    mind = [k for k in range(ph.n) if k != j and geo.minded_near(ph, j, k, avoid)]

    def score(a):
        u = np.array([math.cos(a), math.sin(a)])
        spot = c[:2] + u * (r + 0.03)
        free = min((geo.footprint_gap_point(ph, k, spot) for k in mind), default=1.0)
        return (round(min(free, 0.05), 3), -abs(math.cos(a) - (-1.0)))  # clear first, then the robot's side

    order = sorted((math.pi + k * math.pi / 4 for k in range(8)), key=score, reverse=True)
    ph.set_fingers(FINGER_HALF_OPEN)
    top = c[2] + ph.height[j]
    with open_lid_margin(ph):
        a, yaw = clear_rim(rig, j, avoid, order, np.array(c[:2]), r, top)
    if yaw is None:  # none checks clear: the freest rim point by the footprints, as before
        a = order[0]
        rig.turn(a, allowed=rig.allowed())
    else:
        rig.turn(yaw, allowed=rig.allowed(), exact=True)
    u = np.array([math.cos(a), math.sin(a)])
    tcp = c[:2] + u * (r - 0.01)
    p = ph.tcp_pos()
    rig.go([tcp[0], tcp[1], p[2]], allowed=rig.allowed())
    rig.line([tcp[0], tcp[1], top + 0.04], speed=0.8, allowed=rig.allowed(), step=0.1)
    rig.line([tcp[0], tcp[1], top - RIM_DEPTH], allowed=rig.allowed(j), step=0.03)
    rig.rim = True
    return {"yaw": round(rig.yaw, 3), "rim": True}


def tilted_rise(rig, allowed, z: float, speed: float) -> None:
    """Rise from a tilted lowering to tcp height z, levelling the hand on the way: the first plan
    whose waypoints keep every link off what the rise may not touch (a kinematic check), as one
    smooth joint motion through IK waypoints each seeded by the last.  Plans: straight up,
    levelled from LEVEL_FROM of the way; straight up at full lean, levelled OVER higher; first
    SHIFTS aside (away from the nearest object first) and up, then as before (the closed pads
    rising beside a glass met the lever of a kettle's open lid the open fingers had passed)."""
    ph = rig.ph
    yaw, tilt = rig.yaw, rig.tilt
    rig.tilt = 0.0
    p0 = ph.tcp_pos()
    up = lambda p, h: np.array([p[0], p[1], h])  # noqa: E731
    plans = [[(p0, yaw, tilt), (up(p0, p0[2] + (z - p0[2]) * h), yaw, tilt), (up(p0, z), yaw, 0.0)] for h in LEVEL_FROM]
    plans += [[(p0, yaw, tilt), (up(p0, z), yaw, tilt), (up(p0, z + e), yaw, 0.0)] for e in OVER]
    for s in SHIFTS:
        for d in away_dirs(rig, p0, allowed):
            p1 = p0 + s * d + np.array([0.0, 0.0, SHIFT_RISE])
            plans += [[(p0, yaw, tilt), (p1, yaw, tilt), (up(p1, z), yaw, 0.0)],
                      [(p0, yaw, tilt), (p1, yaw, tilt), (up(p1, z), yaw, tilt), (up(p1, z + OVER[-1]), yaw, 0.0)]]
    chosen = None
    for knots in plans:
        poses = knot_poses(knots)
        if path_hits(rig, poses, allowed) == set():
            chosen = poses
            break
    chosen = chosen or knot_poses(plans[0])
    end = chosen[-1][0]
    qs = [rig.q.copy()]
    for p, m in chosen:
        r = rig.ik.solve(p, m, qs[-1])
        if not r.ok:
            r = rig.ik.solve(p, m, ik_mod.REST)
        qs.append(r.q)
    dist = float(sum(np.linalg.norm(b[0] - a[0]) for a, b in zip([(p0, None)] + chosen[:-1], chosen)))
    span = float(np.max(np.sum(np.abs(np.diff(np.asarray(qs), axis=0)), axis=0)))
    for _ in rig.sweep(qs, max(SMOOTH_PEAK * dist / speed, SMOOTH_PEAK * span / JOINT_SPEED, MIN_MOVE_S), allowed):
        pass
    rig.tick(2, allowed)
    rig.converge(end, allowed, True, 0.003)
