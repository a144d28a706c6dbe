"""Where and how the hand pushes (for ``push``): the pose search before the stroke.

Candidate approaches (behind the centre, coming down farther back, from the side, off the centre
line, open round a trailing handle), finger yaws, heights and pitches are checked kinematically on a
scratch copy of the state (``first_hit``): the first whose whole path (across, down, in, the stroke)
keeps every link off the other objects is the :class:`Pose` (one clear by CHECK_MARGIN first: the
servos' lag carries the hand a few mm off the checked path); when none is clear, the one that goes
farthest before its first touch. The last fallback starts the stroke CLOSE_IN nearer the object (the
hand body 1.5 cm farther from a tall neighbour behind it). Yaws within the friction cone of square to
the push (``friction_cone``) are searched first through the centred and side ways in: a face slanted beyond it
lets the object slide along the fingers (pot1, kettle1 and wine glasses left 4-4.4 cm aside at 45 deg).
When no square pose is clear, fingers laid along the push lean sideways about them (``side_leans``: the
wrist 16 cm up moves 5.5-8 cm aside, past a tall neighbour's lid lever beside the stroke's end).
Within a stage the first group (way in) with a clear path gives the pose, roomy (CHECK_MARGIN, with
the arm bodies' margins raised too, :mod:`.push_way`) before tight. The hand turns and crosses to the
drop point TRAVEL_CLEAR over the tall neighbours near the way (``travel_z``) when a pose is clear so.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ..constants import STEP
from ..twin import geometry as geo
from ..twin import ik as ik_mod
from .descent import CHECK_MARGIN
from .push_way import along_yaws, first_hit, side_leans, travel_z
from .tipping import BODY_DZ, lean_tilts, push_heights, push_tilts, tip_height, trailing

PUSH_GAP = 0.03  # fingertips start this far behind the pushed object's face
DROPS = (0.0, 0.03, 0.06)  # come down this much farther back (a lid's thumb lever, an overhanging top)
TIP_SAFETY = 0.75  # push no higher than this share of the height at which the object would tip
YAW_CLEAR = 0.02  # a yaw this clear of the others (footprints) is as good as any: nearest to across first
SIDE_DROP = 0.06  # a fallback way in: down this far to one side of the start, then in at push height
OPEN_HALF, FINGER_W, PROTRUDE_M = 0.035, 0.017, 0.02  # straddling a handle: fingers' inner faces 3.5 cm
# either side of the line, 17 mm wide; for a part sticking out at least 2 cm behind where they meet the body
# off-centre strokes: centred on the first contact point or this far to either side (of the 34 mm fingertips' 17 mm half
# width)
OFF_STEP = 0.01
MORE_YAWS, MORE_HEIGHTS = 6, 2  # the fallback approaches try the clearest yaws (and flips) and first heights
CLOSE_IN = 0.015  # the last fallback: the ways in with the start this much nearer the object (the
# fingertips 1.5 cm off its face: a neighbour 2-4 cm behind it met the hand body coming down 3 cm off it)
OFF_FAR = (0.02, -0.02, 0.03, -0.03)  # when no way is clear, close-in strokes this far off the centre line
# (a toaster 1.8 cm behind the centre of a turned toaster's trailing face left 8 cm 4 cm off it; the
# stroke keeps its offset; the push's own bounds, along and aside, judge a push that turns the object)
# a clear path CHECK_MARGIN (5 mm, descent's) from the others first (the hand's tracking lag: a body 5 mm off a
# toaster met it); not applied as yet: MuJoCo prunes pairs by body margins (docs/control.md, kinematic checks)
STROKE_N = 7  # stroke poses the kinematic check samples (2.5 cm apart: 5 cm let a lid lever of a neighbour through)


class Pose(NamedTuple):
    yaw: float
    z: float
    tilt: float
    drop: np.ndarray  # where the hand comes down (xy), at or behind the start
    mat: np.ndarray
    clear: bool = True  # False: no candidate's path was clear; this one goes farthest before a touch
    start: np.ndarray | None = None  # where the stroke starts (behind the centre, or off it on the trailing face)
    fingers: float = 0.0  # half opening: 0 closed, else open round a handle the fingers straddle
    close: float = 0.0  # the stroke starts this much nearer the object than PUSH_GAP (a close-in way)
    travel: float = 0.0  # the height the hand turns and crosses at to above the drop point (tcp z)
    roll: float = 0.0  # fingers along the push: the hand leans this much sideways about them (push_way.side_leans)


def _push_yaws(ph, i: int, start, u, ride) -> list:
    """Yaws of the closed fingers for a push, best first: across the push (a wide pusher) unless
    another yaw, in 15-degree steps, keeps the 20 cm hand farther from the other objects along
    the whole stroke (start to one step and a bit beyond); nearest to across first; yaws within the
    friction cone of square (across or along the push) before slanted ones."""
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
    cone = friction_cone(ph, i)
    if not others:
        return sorted(cands, key=lambda y: abs(y - across))
    return sorted(cands, key=lambda y: (slant_yaw(y, across) > cone, -round(min(clear(y), YAW_CLEAR), 3),
                                        abs(y - across)))


def friction_cone(ph, i: int) -> float:
    """The friction cone's half angle of the fingers on object i (its geoms' friction rules the
    pair): a flat face slanted more than this off square to the push lets the object slide along it."""
    return math.atan(max(float(ph.scene.objects[i].aff.roughness), 0.05)) + 1e-6


def slant_yaw(yaw: float, across: float) -> float:
    """How far the fingers at ``yaw`` are off square to the push (across it or along it)."""
    d = abs((yaw - across + math.pi / 2) % math.pi - math.pi / 2)
    return min(d, math.pi / 2 - d)


def _approaches(ph, i: int, c, start, u) -> list:
    """Where the hand pushes from and how it gets there, best first: (start, drop, via) with the
    stroke from ``start`` along u, the hand coming down at ``drop`` and moving at push height
    through ``via`` to the start. First straight behind the centre, coming down there or 3 or 6 cm
    farther back; then (tried only when none of those is clear) coming down 6 cm to either side
    and sliding in behind at push height (a kettle's lid lever behind the object caught the
    descending hand body), and strokes off the centre line whose flat hand face still covers the
    point of the outline that it meets first (a rotated toaster's corner off the centre line, with
    a neighbour behind its other end): the force still goes along u through that point."""
    n = np.array([-u[1], u[0]])
    main = [(start, start - u * b, [start - u * (b / 2)] if b else []) for b in DROPS]
    ls = support_offset(ph, i, c, u)
    offs = [0.0] + [o for o in (ls, ls + OFF_STEP, ls - OFF_STEP) if abs(o) > 0.004]
    more = []
    for o in offs:
        s = start + n * o - u * (deeper_start(ph, i, c, start, u, o) if o else 0.0)
        if o:
            more.append((s, s, []))
        for side in (SIDE_DROP, -SIDE_DROP):
            d = s + n * side
            more.append((s, d, [s + n * (side / 2)]))
    return main, more


def deeper_start(ph, i: int, c, start, u, o: float) -> float:
    """How much farther back than ``start`` a stroke o off the centre line starts so that its
    fingers start PUSH_GAP behind the outline there (``tipping.trailing``): at the centre line's
    depth the pads of a stroke at a turned baking tray's trailing corner, 2.5 cm farther back,
    came down on its rim (20-39 N)."""
    return max(0.0, trailing(ph, i, c, u, o) + PUSH_GAP - float((np.asarray(c) - start) @ u))


def support_offset(ph, i: int, c, u) -> float:
    """Lateral offset (along u turned left) of the point of object i's outline farthest behind its
    centre against a push along u: where a flat hand face pushing along u first meets it (a
    rotated box's corner, a round bowl's back on its centre line)."""
    p = geo.body_points(ph, i)
    if len(p) == 0:
        return 0.0
    q = p[:, :2] - c
    back = -(q @ u)
    lat = q @ np.array([-u[1], u[0]])
    near = lat[back >= back.max() - 0.002]  # the trailing face's points within 2 mm of the farthest
    return float((near.min() + near.max()) / 2.0)


def straddle(ph, i: int, c, u, z: float):
    """(half opening, depth of the fingers' contact behind the centre, lateral offset of the
    fingers' centre) for a push with the fingers open round a part that sticks out behind object i
    (a pan's handle), or None: the closed fingers would push that part's end (a 1 cm thick handle
    slid under them, lifting the hand, and turned the 2.9 kg pan) while open ones, centred on it,
    pass either side of it under the hand body and meet the body beside it."""
    p = geo.body_points(ph, i)
    if len(p) == 0:
        return None
    q = p[:, :2] - c
    back, lat = -(q @ u), q @ np.array([-u[1], u[0]])
    o = float(lat[np.argmax(back)])  # centred on the farthest-back point, then on what sticks out (a slanted handle)
    for _ in range(2):
        a = np.abs(lat - o)
        band = (a >= OPEN_HALF) & (a <= OPEN_HALF + FINGER_W)
        if not (band & (lat > o)).any() or not (band & (lat < o)).any():
            return None
        contact = float(back[band].max())
        out = back > contact + 0.005  # what lies behind the fingers' contact passes between them
        if back.max() - contact < PROTRUDE_M:
            return None
        o = float((lat[out].min() + lat[out].max()) / 2.0)
    if np.abs(lat[out] - o).max() > OPEN_HALF - 0.006 or p[out, 2].max() > z + BODY_DZ - 0.01:
        return None
    return OPEN_HALF, contact, o


def find_push_pose(rig, i: int, start, u, ride, allowed, zt: float) -> Pose:
    """The first (approach, height, yaw, tilt) whose path IK reaches with every link clear of the
    other objects: across from where the hand turns to above the drop point and down (clear of
    the pushed object too until push height), through the approach's way in at push height to its
    start, and the stroke; heights and tilts that would tip the object are not tried. When none is
    clear, the one whose path goes farthest before its first touch."""
    ph = rig.ph
    zmax = TIP_SAFETY * tip_height(ph, i, u)
    near = lambda y: rig.yaw + (y - rig.yaw + math.pi / 2) % math.pi - math.pi / 2  # noqa: E731  (as rig.turn)
    yaws = [v for y in _push_yaws(ph, i, start, u, ride) for v in (near(y), near(y) + math.pi)]
    p0 = ph.tcp_pos()[:2]
    heights = [z for z in push_heights(ph, i) if any(push_tilts(ph, i, y, u, z, zmax) for y in yaws)]
    tips = not heights  # every height tips it: the lowest, upright (the one nearest to sliding it)
    heights = heights or [min(push_heights(ph, i))]
    c = ph.obj_pos(i)[:2]
    main, more = _approaches(ph, i, c, start, u)
    groups = [(main, yaws, heights, 0.0, 0.0), (more, yaws[:2 * MORE_YAWS], heights[:MORE_HEIGHTS], 0.0, 0.0),
              (close_in(main, more, u), yaws, heights, 0.0, CLOSE_IN)]
    st = straddle(ph, i, c, u, min(heights))
    if st is not None:  # open round the handle first (fingers across the push)
        s0 = c - u * (st[1] + PUSH_GAP) + np.array([-u[1], u[0]]) * st[2]
        across = near(math.atan2(u[1], u[0]) + math.pi / 2)
        groups.insert(0, ([(s0, s0, [])], [across, across + math.pi], [min(heights)], st[0], 0.0))
    n, s0 = np.array([-u[1], u[0]]), start + u * CLOSE_IN
    far = [(s0 + n * o, s0 + n * o, []) for o in OFF_FAR]  # the very last: close in, well off the centre line
    across, cone = math.atan2(u[1], u[0]) + math.pi / 2, friction_cone(ph, i)
    square = [(g, [y for y in ys if slant_yaw(y, across) <= cone], zs, f, cl) for g, ys, zs, f, cl in groups if not cl]
    lean = [(main + more, along_yaws(yaws, u), heights, 0.0, 0.0, True)]  # square, leaning sideways
    stages = (square, lean, groups, [(far, yaws, heights, 0.0, CLOSE_IN)])  # square within the friction cone first
    high = travel_z(ph, i, p0, c, zt, ride, PUSH_GAP + max(DROPS))
    pose = _stages(rig, i, stages, u, p0, high, allowed, zmax, tips, more)
    if pose.clear or high <= zt:
        return pose
    low = _stages(rig, i, stages, u, p0, zt, allowed, zmax, tips, more)  # over the neighbours out of reach
    return low if low.clear else pose


def _stages(rig, i: int, stages, u, p0, zt: float, allowed, zmax, tips, more) -> Pose:
    """The first pose of the first of ``stages`` with a clear one (clear by CHECK_MARGIN first), else
    the one of the second stage (all ways in) going farthest; crossing at height zt."""
    seen, found = {}, []  # a candidate tried in an earlier stage is not checked again
    for g in stages:
        roomy, tight, best = _search(rig, i, g, u, p0, zt, allowed, zmax, tips, more, seen)
        if roomy is not None or tight is not None:  # clear by CHECK_MARGIN, else by less
            return (roomy if roomy is not None else tight)._replace(travel=zt)
        found.append(best)
    return next(b[0] for b in (found[2], found[0], found[3], found[1]) if b is not None)._replace(travel=zt)


def _search(rig, i: int, groups, u, p0, zt: float, allowed, zmax, tips, more, seen) -> tuple:
    """(the first candidate of ``groups`` whose path is clear by CHECK_MARGIN or None, the first
    clear one or None (of the first group with a clear one: a tight way in a group before a roomy one
    in a later group; a slanted close-in face, roomier, slid a glass off it), (the one going farthest
    before a touch, how far) or None); the fallback ways in, ``more`` and the close-in group, also try
    the hand leaning forward. ``seen``: the candidates checked before (key -> (k, clear by the
    margin)), not checked again."""
    ph, free = rig.ph, allowed - {i}
    best, tight = None, None
    for group, ys, zs, fingers, close, *leans in groups:
        for z in zs:
            for s, drop, via in group:
                stroke = [((*(s + u * t), z), allowed) for t in np.linspace(0.0, PUSH_GAP + STEP + 0.02, STROKE_N)]
                over = [((*(p0 + (drop - p0) * t), zt), free) for t in (0.0, 0.5)]
                fall = [((drop[0], drop[1], zz), free)
                        for zz in np.linspace(zt, z, max(2, int(math.ceil((zt - z) / 0.02)) + 1))]
                fall[-1] = (fall[-1][0], allowed)  # at push height the hand may touch the object (a lid's lever)
                path = over + fall + [((v[0], v[1], z), free) for v in via] + stroke
                for y in ys:
                    tl = push_tilts(ph, i, y, u, z, zmax) or ([0.0] if tips else [])
                    if group is more or close:
                        tl = tl + lean_tilts(ph, i, y, u, z, zmax)
                    tl = [(0.0, r) for r in side_leans(ph, i, u, z, zmax)] if leans else [(t, 0.0) for t in tl]
                    for tilt, roll in tl:
                        key = (round(y, 6), round(tilt, 6), round(z, 6), fingers, close, *np.round(s, 6),
                               *np.round(drop, 6), *np.round(np.ravel(via), 6), round(roll, 6))
                        if key not in seen:
                            mat = hand_mat(y, tilt, roll)
                            poses = [(p, mat, a) for p, a in path]
                            k = first_hit(rig, poses, fingers)
                            roomy = k == len(poses) and first_hit(rig, poses, fingers, CHECK_MARGIN) == k
                            seen[key] = (k, len(poses), roomy)
                        k, full, roomy = seen[key]
                        pose = Pose(y, z, tilt, drop, hand_mat(y, tilt, roll), k == full, s, fingers, close, roll=roll)
                        if roomy:
                            return pose, tight, best
                        if k == full:
                            tight = tight or pose
                        elif best is None or k > best[1]:
                            best = (pose, k)
        if tight is not None:  # a clear way of this group before a roomier one of a later (clumsier) group
            return None, tight, best
    return None, tight, best


def close_in(main, more, u) -> list:
    """The ways in of ``main`` (coming down at the start) and ``more`` with the start CLOSE_IN
    nearer the object along u; a way that came down at the start comes down at the new one."""
    out = []
    for s, d, v in main[:1] + more:
        s2 = s + u * CLOSE_IN
        out.append((s2, s2 if np.allclose(d, s) else d, v))
    return out


def hand_mat(yaw: float, tilt: float, roll: float = 0.0) -> np.ndarray:
    """The hand pointing down at ``yaw``, pitched ``tilt`` or leaning ``roll`` sideways, both about
    the finger axis (a pitch for fingers across the push, a side lean for fingers along it)."""
    a = tilt or roll
    return ik_mod.down_mat(yaw, a, "y") if a else ik_mod.down_mat(yaw)
