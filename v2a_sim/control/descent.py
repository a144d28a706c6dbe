"""Lowering the empty hand next to an object (``move::down``): the pose by kind (straddled at
grasp height, taken by the rim, hovering, over a suction spot), the approach yaw, and the
kinematic checks of the descent (a close neighbour not in ``avoid`` is not looked for, as the
engine has it).  The rim grip's pose and checks are in :mod:`.rim`."""
from __future__ import annotations

import math

import numpy as np

from . import geometry as geo
from .kinematics import path_hits
from .physics import CUP_EXT_M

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


def lower_at(rig, j: int, avoid) -> dict:
    from .rim import lower_at_rim, rim_grip  # rim.py imports this module's checks
    ph = rig.ph
    rig.rim, rig.spot, rig.tilt = False, None, 0.0
    if rim_grip(ph, j):
        return lower_at_rim(rig, j, avoid)
    attach = ph.scene.objects[j].aff.grip == "attach"
    straddle = geo.straddles(ph, j) and not attach
    # over a suction grasp the fingers only clear the cup (6.4 cm across their backs, not 11.4 cm:
    # open wide they met a soda can or a kettle's lever beside a knife the cup reaches)
    fingers = CUP_OPENING if attach else 0.08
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
    yaw, tilt = _roomy_yaw(rig, j, avoid, path, n_high, free, fingers, straddle, attach)
    if yaw is None and straddle:  # no clear yaw across the narrow side: any yaw the fingers pass the body at
        yaw, c = _wide_straddle(rig, j, avoid, z, descent)
    if yaw is None and straddle:  # no pointing-down descent is clear: a hand leaning about its finger axis
        from .tilt import tilted_yaw
        path, n_high = descent(c)
        found = tilted_yaw(rig, j, avoid, path, n_high, _yaw_order(rig, j, avoid, free))
        if found is not None:
            yaw, tilt = found
        else:
            from .tilt import tilted_wide
            found = tilted_wide(rig, j, avoid, z, descent)
            if found is not None:
                yaw, tilt, c = found
    if yaw is None and attach:  # no roomy yaw over the centre: a spot farther along the part, else a tighter one
        for margin in MARGINS:
            if yaw is None and margin < CHECK_MARGIN:
                yaw = _clear_yaw(rig, j, avoid, path, free, n_high, fingers, (margin,))
            if yaw is None:
                yaw, c, z = _offset_spot(rig, j, avoid, c, z, descent, free, fingers, margin)
        for margin in MARGINS:  # farther along the part, where the wrist no longer passes over a tall neighbour
            if yaw is None:
                yaw, c, z = _offset_spot(rig, j, avoid, c, z, descent, free, fingers, margin, OFFSET_REACH_FAR)
    if yaw is None:
        yaw = _reachable_yaw(rig, [path[-1], path[n_high]], geo.approach_yaws(ph, j, avoid)[0], free)
    mat = None
    if tilt:
        from .tilt import mat as tilt_mat
        mat, rig.yaw = tilt_mat(yaw, tilt), yaw
        rig.go(ph.tcp_pos(), mat, allowed=rig.allowed())
    else:
        rig.turn(yaw, allowed=rig.allowed(), exact=True)
    p = ph.tcp_pos()
    rig.go([c[0], c[1], p[2]], mat, allowed=rig.allowed())
    if tilt:
        _follow_checked(rig, j, descent(c), mat)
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


def _roomy_yaw(rig, j: int, avoid, path, n_high: int, free: bool, fingers: float, straddle: bool, attach: bool):
    """(yaw, lean) of the first descent along ``path`` with room to spare, else (None, 0.0): a straddle asks
    every pointing-down yaw, then every lean at twice the yaw resolution, for ROOMY before any pose without it
    (glass4's best pointing-down straddle 5.7 cm from a kettle passed its lever by 0.3 mm and met it; a lean
    7.5 degrees off the 15-degree grid cleared it by 5 mm); then the pointing-down yaws with no room."""
    if not straddle:
        return _clear_yaw(rig, j, avoid, path, free, n_high, fingers, MARGINS[:1] if attach else MARGINS), 0.0
    from .tilt import tilted_yaw
    order = _yaw_order(rig, j, avoid, free)
    yaw = _clear_yaw(rig, j, avoid, path, free, n_high, fingers, ROOMY)
    fine = order + [rig.near_yaw(y + s * math.pi / 24) for y in order for s in (1, -1)]
    found = (yaw, 0.0) if yaw is not None else tilted_yaw(rig, j, avoid, path, n_high, fine, margins=ROOMY)
    return found or (_clear_yaw(rig, j, avoid, path, free, n_high, fingers, MARGINS[len(ROOMY):]), 0.0)


def _follow_checked(rig, j: int, checked, mat) -> None:
    """A leaning hand goes down through the very waypoints its check saw (tilt.dense of the descent):
    lines of 4-10 cm steps swung its wrist 0.7 rad between IK waypoints the check never saw, and the
    lagging pads met an open lid's lever the checked poses cleared by 1.7 cm."""
    from .tilt import dense
    pts, n_high = dense(*checked)
    for k, q in enumerate(pts):
        rig.go(q, mat, speed=0.5, allowed=rig.allowed(j) if k >= n_high else rig.allowed(), settle=0)
    rig.tick(2, rig.allowed(j))
    rig.converge(pts[-1], rig.allowed(j))


def _offset_spot(rig, j: int, avoid, c, z, descent, free: bool, fingers: float, margin: float,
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
        yaw = _clear_yaw(rig, j, avoid, path, free, n_high, fingers, (margin,))
        if yaw is not None:
            return yaw, np.array([xy[0], xy[1], c[2]]), sz + HOVER
    return None, c, z


def _minded(rig, j: int, avoid) -> tuple:
    """(objects the lowering at j must not touch at its last pose, and before it: the open fingers
    also stay off j until then); a close neighbour not in ``avoid`` is not looked for."""
    ph = rig.ph
    dont = frozenset({j} | {k for k in range(ph.n) if k != j and not geo.minded_near(ph, j, k, avoid)
                            and not geo.far_at_rest(ph, j, k)} | rig.allowed())
    return dont, (dont - {j} if j not in rig.allowed() else dont)


def _clear_yaw(rig, j: int, avoid, path, free: bool, n_high: int = 0, fingers: float = 0.08,
               margins=MARGINS):
    """Approach yaw for lowering at j along ``path`` (its first ``n_high`` points the descent from
    the hand's height to above the object): the first of the geometric candidates
    (:func:`geometry.approach_yaws`, each also turned by pi, and a quarter turn when ``free``)
    whose IK poses keep every link off the objects the controller minds (avoided ones and those
    beyond the clearance; a close neighbour not in ``avoid`` is not looked for, as the engine
    has it), and the open fingers off the object itself until the last pose, every candidate in
    order; None when none is clear."""
    order = _yaw_order(rig, j, avoid, free)
    for margin in margins:  # a yaw with room for the servos' tracking error first
        for yy in order:
            if _descent_clear(rig, j, avoid, path, n_high, yy, fingers, margin):
                return yy
    return None


def _yaw_order(rig, j: int, avoid, free: bool) -> list:
    """The candidate finger yaws of :func:`_clear_yaw`, in the order it tries them."""
    cands = geo.approach_yaws(rig.ph, j, avoid)
    near = rig.near_yaw
    order = []
    for y in cands:
        turns = [(0, 0.0), (0, math.pi)] + ([(1, math.pi / 2), (1, -math.pi / 2)] if free else [])
        order += [yy for _, yy in sorted(((q, near(y + t)) for q, t in turns),
                                         key=lambda v: (v[0], abs(v[1] - rig.yaw)))]
    return order


def _descent_clear(rig, j: int, avoid, path, n_high: int, yaw: float, fingers: float = 0.08,
                   margin: float = 0.0, sweep: bool = True, mat=None, bodies: bool | None = None) -> bool:
    """The descent along ``path`` at finger yaw ``yaw`` is reachable (its last pose and the one
    above the object, from the current or the rest posture, as the IK-only choice) and keeps
    every link off what the lowering minds.  ``bodies`` (default: for a finger straddle) raises the
    arm bodies' margins too, so the margin really counts (``kinematics.path_hits``); a hover's and a
    suction descent's checks keep the geoms' margins alone: counted there, the margin turned the
    hand to other yaws before ``open``, ``press_button`` and pushes, and on test 4501-5500 a pot's
    lid fell back, a press and a push went out of reach and an open ran past its time (9 plans)."""
    from . import ik as ik_mod
    if bodies is None:
        bodies = geo.straddles(rig.ph, j) and rig.ph.scene.objects[j].aff.grip != "attach"
    mat = ik_mod.down_mat(yaw) if mat is None else mat  # a leaning hand (tilt.py) passes its own
    if not all(rig.reaches(p, mat) for p in (path[-1], path[n_high])):
        return False
    dont, above = _minded(rig, j, avoid)
    poses = [(p, mat, above) for p in path[:-1]] + [(path[-1], mat, dont)]
    forbid = open_lid_geoms(rig.ph, j)
    if path_hits(rig, poses, dont, fingers=fingers, forbid=forbid, margin=margin, bodies=bodies) != set():
        return False
    if rig.ph.scene.objects[j].aff.grip == "attach" and not _cup_clear(rig, path[-1], mat, dont, fingers, margin,
                                                                        bodies):
        return False
    if not sweep or not geo.straddles(rig.ph, j):
        return True
    # the fingers then close on the sides: what stands between a finger and the body is swept too
    width = min(geo.grip_width(rig.ph, j, yaw, path[-1][2] - 0.02), 0.08)
    end = rig.ik.solve(path[-1], mat, rig.q)
    end = end if end.ok else rig.ik.solve(path[-1], mat, ik_mod.REST)
    return path_hits(rig, [(path[-1], mat, dont)], dont, fingers=width, forbid=forbid, q0=end.q, margin=margin,
                     bodies=bodies) == set()


def _cup_clear(rig, low, mat, dont, fingers: float, margin: float, bodies: bool = False) -> bool:
    """The suction cup run out at the hover pose (CUP_DESCENT above ``low``), as grasp::attach does, keeps
    off what the lowering minds: the 2.4 cm cup reaches to the part's top and overhangs a fork's edge by
    4 mm; the check with the cup retracted (its face 4.5 cm over the tcp) passed a fork 5 mm from a
    chopping board whose top stands above the fork's, and the cup met the board."""
    from . import ik as ik_mod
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


def _wide_straddle(rig, j: int, avoid, z: float, descent, tilt: float = 0.0) -> tuple:
    """(yaw, centre) of a straddle off the narrow axis: finger yaws in 15-degree steps whose closing
    line meets the body no wider than the fingers' span (a mug's cylinder beside its handle, read
    from the collision hulls above the pads' lower edge), the tcp centred on the body's extent
    along it, the first whose descent is clear; (None, the object's centre) when none is.  ``tilt``:
    the hand leaning that much about its finger axis (tilt.py)."""
    from . import ik as ik_mod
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
            if _descent_clear(rig, j, avoid, path, n_high, yy, mat=ik_mod.down_mat(yy, tilt, "y") if tilt else None):
                return yy, np.array([xy[0], xy[1], c[2]])
    return None, c


def _reachable_yaw(rig, points, yaw: float, free: bool) -> float:
    """The yaw nearest the current hand among yaw, yaw + pi (and, when the object allows,
    yaw +- pi/2) whose poses at ``points`` IK reaches; ``yaw`` itself when none does."""
    from . import ik as ik_mod
    cands = [(0, yaw), (0, yaw + math.pi)] + ([(1, yaw + math.pi / 2), (1, yaw - math.pi / 2)] if free else [])
    cands = [(q, rig.near_yaw(y)) for q, y in cands]
    cands = [y for q, y in sorted(cands, key=lambda c: (c[0], abs(c[1] - rig.yaw)))]
    for y in cands:
        if all(rig.reaches(p, ik_mod.down_mat(y)) for p in points):
            return y
    return cands[0]
