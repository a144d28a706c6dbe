"""The push controller: ``move::<dir>`` with the hand lowered next to an object.

The closed fingers come down behind the object and push it one engine step along the direction
in a closed loop that steers through the object's centre back onto the line; the yaw, height and
tilt of the hand and where it comes down are chosen so that every link stays clear of the other
objects along the stroke (a kinematic check on a scratch state) and the object does not tip.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import geometry as geo
from . import ik as ik_mod
from .moves import STEP, in_workspace
from .rig import PhysFail

PUSH_GAP = 0.03  # fingertips start this far behind the pushed object's face
TALL_M, PUSH_TILT = 0.075, math.radians(30)  # pushes of taller objects pitch the hand (see _tilts)
TIP_RATIO = 1.5  # ... when they are also this many times taller than wide (a toaster is not)
TILTS = (PUSH_TILT, math.radians(20))  # 20 degrees still puts the hand body 4 mm behind the fingertips
DROPS = (0.0, 0.03, 0.06)  # come down this much farther back (a lid's thumb lever, an overhanging top)
Z_LOW = 0.0105  # the lowest push height (tcp): the fingertips 1.5 mm above the table
Z_LOW_TILT = 0.0165  # ... with the hand pitched, whose pads' edges dip 4.5 mm lower (at 1.3 cm they
# scraped the table and wedged under a mug's foot, tipping it)
THIN_M, Z_THIN = 0.005, 0.0097  # parts thinner than this are pushed with the pads 0.7 mm above the table
BODY_DZ, TIP_DZ = 0.045, 0.009  # the hand body starts this far above the tcp; the fingertips end below it
TIP_SAFETY = 0.75  # push no higher than this share of the height at which the object would tip
SPEED_IN, SPEED_PUSH = 0.15, 0.08  # m/s: to just short of the face, then in contact
CENTRE_GAIN, CENTRE_MAX = 0.5, 0.004  # per closed-loop step: that share of the hand's offset, at most 4 mm
SEG_S = 0.1  # seconds per closed-loop step (the object is read, the hand re-aimed)
TIPPED_UP = 0.9  # the up axis' z below this (26 deg): fallen over, as fill's not_upright has it
LOOK = 0.04  # steer at the push line this far ahead of the object
YAW_CLEAR = 0.02  # a yaw this clear of the others (footprints) is as good as any: nearest to across first
TURN_MAX = math.radians(15)  # the hand turns at most this much off its checked yaw while steering
STROKE_MAX = PUSH_GAP + STEP + 0.05  # the hand goes at most this far past the start
SIDE_DROP = 0.06  # a fallback way in: down this far to one side of the start, then in at push height
OPEN_HALF, FINGER_W, PROTRUDE_M = 0.035, 0.017, 0.02  # straddling a handle: fingers' inner faces 3.5 cm
# either side of the line, 17 mm wide; for a part sticking out at least 2 cm behind where they meet the body
OFF_STEP = 0.01  # off-centre strokes: centred on the first contact point or this far to either side (of the 34 mm fingertips' 17 mm half width)
MORE_YAWS, MORE_HEIGHTS = 6, 2  # the fallback approaches try the clearest yaws (and flips) and first heights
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
    return sorted(cands, key=lambda y: (-round(min(clear(y), YAW_CLEAR), 3), abs(y - across)))


def tip_height(ph, i: int, u) -> float:
    """Contact height above which a push along u tips object i over its leading edge instead of
    sliding it (the friction force mu m g times the height against m g times the lever): for a tall
    narrow part (``slender``) the lever is the centre of mass's distance to the leading edge of the
    foot it stands on (a glass flaring out from a foot half as wide tipped where its bounding box
    said it would slide), else the bounding box's reach (a mug whose foot sits off its centre
    slides upright at 3.5 cm, and low pitched pushes, all its foot would allow, tipped it)."""
    c = ph.obj_pos(i)[:2]
    r = base_lever(ph, i, u) if slender(ph, i) else geo._radius_towards(ph, i, c + u)
    return r / max(float(ph.scene.objects[i].aff.roughness), 0.05)


def slender(ph, i: int) -> bool:
    """Taller than TIP_RATIO times its narrow width (a glass, a can, a thermos; not a mug)."""
    return ph.height[i] >= TIP_RATIO * min(ph.scene.objects[i].bbox[:2])


def base_lever(ph, i: int, u) -> float:
    """How far the leading edge of object i's standing base (its collision points within 3 mm of
    its bottom) lies ahead of its centre of mass along u: a glass that flares out stands on a foot
    half as wide as its rim (glass3: 3.4 of 6.5 cm); at most the bounding box's reach."""
    c = ph.obj_pos(i)[:2]
    r = geo._radius_towards(ph, i, c + u)
    p = geo.body_points(ph, i)
    if len(p) == 0:
        return r
    foot = p[p[:, 2] <= p[:, 2].min() + 0.003][:, :2]
    com = ph.data.xipos[ph.body_of[i]][:2]
    return float(min(r, max(0.0, float(np.max((foot - com) @ u)))))


def contact_height(h: float, z: float, tilt: float) -> float:
    """Where the hand meets a vertical wall of height h with the tcp at z: a tilted hand leads
    with its fingertips; an upright one with the hand body when the object reaches it (it stands
    1.5 cm ahead of the fingers), else along the fingers' face (its middle)."""
    if tilt:
        return max(z - TIP_DZ, 0.0)
    if h > z + BODY_DZ:
        return z + BODY_DZ
    return (max(z - TIP_DZ, 0.0) + min(h, z + BODY_DZ)) / 2.0


def _push_tilt(yaw: float, u) -> float:
    """Pitch about the finger axis that points the fingertips along the push (0 when the fingers
    lie along it: the tilt would turn them sideways)."""
    xu = -math.sin(yaw) * u[0] + math.cos(yaw) * u[1]  # the hand's x axis against the push
    return math.copysign(PUSH_TILT, xu) if abs(xu) > 0.7 else 0.0


def _tilts(ph, i: int, yaw: float, u, z: float, zmax: float) -> list:
    """Hand pitches to try at (yaw, z), best first, those that do not tip the object.

    The hand body is 5 cm wide, 1.5 cm wider than the closed fingers, and starts 4.5 cm above the
    tcp: on an object taller than ``TALL_M`` (and ``TIP_RATIO`` times its width) it would push the
    upper part and tip a glass over. There the hand pitches about the finger axis, fingertips
    forward, which puts the hand body behind the fingers' face.
    """
    h = ph.height[i]
    sign = _push_tilt(yaw, u)
    tall = h >= TALL_M and h >= TIP_RATIO * min(ph.scene.objects[i].bbox[:2])
    tilted = [math.copysign(t, sign) for t in TILTS] if sign else []
    order = tilted + [0.0] if tall else [0.0] + tilted
    return [t for t in order if contact_height(h, z, t) <= zmax and (z >= Z_LOW_TILT - 1e-9 or not t)]


def _lean_tilts(ph, i: int, yaw: float, u, z: float, zmax: float) -> list:
    """Pitches leaning the hand body forward over the object, fingertips back (a fallback for a
    neighbour behind the object: the body 2 cm farther from it); the fingers' slanted face meets
    the object with its upper end, at most the body's height, which must not tip it."""
    sign = _push_tilt(yaw, u)
    if not sign or min(ph.height[i], z + BODY_DZ) > zmax:
        return []
    return [-sign * PUSH_TILT]


def _heights(ph, i: int) -> list:
    """Push heights (tcp): half the object's height (1.05-3.5 cm; thin parts: fingertips just above
    the table), the height where the hand body passes over the object's top, one 3 cm higher (the
    hand body over low neighbours), and last, for slender parts, a pitched push 1.65 cm up (the
    lowest contact: a glass on a narrow foot that the others would tip) and the fingertips just
    above the table."""
    h = ph.height[i]
    if h < THIN_M:  # scissors, knives: 1.5 mm of clearance let the pads ride over a 2 mm blade
        return [Z_THIN]
    zp = max(Z_LOW, min(h / 2.0, 0.035))
    out = [zp]
    over = h - BODY_DZ + 0.006
    if zp + 0.005 < over < zp + 0.03:
        out.append(over)
    if h - 0.008 > zp + 0.01:
        out.append(min(h - 0.008, zp + 0.03))
    if zp > Z_LOW_TILT + 0.005 and slender(ph, i):
        out.append(Z_LOW_TILT)
    if zp > Z_LOW + 0.005:
        out.append(Z_LOW)
    return out


def _first_hit(rig, poses, fingers: float = 0.0) -> int:
    """Index of the first of ``poses`` ((tcp point, orientation, allowed)) at which the arm would
    touch an object outside that pose's allowed set (a kinematic check on a scratch copy of the
    state, the joint path between IK solutions sampled every 0.25 rad as the rig interpolates it);
    len(poses) when the path is clear, -1 when a pose is out of reach."""
    import mujoco
    from .kinematics import _POSE_DATA
    ph = rig.ph
    d = _POSE_DATA.get(ph)
    if d is None:
        d = _POSE_DATA[ph] = mujoco.MjData(ph.model)
    q = np.asarray(rig.q, float)
    d.qpos[:] = ph.data.qpos
    d.qpos[ph.finger_qadr] = fingers
    for k, (p, mat, ok) in enumerate(poses):
        r = rig.ik.solve(p, mat, q)
        if not r.ok:
            r = rig.ik.solve(p, mat, ik_mod.REST)
            if not r.ok:
                return -1
        n = max(1, int(math.ceil(float(np.max(np.abs(r.q - q))) / 0.25)))
        for t in np.arange(1, n + 1) / n:
            d.qpos[ph.arm_qadr] = q + (r.q - q) * t
            mujoco.mj_fwdPosition(ph.model, d)
            if any(o not in ok for o in ph.arm_touches(d)):
                return k
        q = np.asarray(r.q, float)
    return len(poses)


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
        s = start + n * o
        if o:
            more.append((s, s, []))
        for side in (SIDE_DROP, -SIDE_DROP):
            d = s + n * side
            more.append((s, d, [s + n * (side / 2)]))
    return main, more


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


def _push_pose(rig, i: int, start, u, ride, allowed, zt: float) -> Pose:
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
    free = allowed - {i}
    heights = [z for z in _heights(ph, i) if any(_tilts(ph, i, y, u, z, zmax) for y in yaws)]
    tips = not heights  # every height tips it: the lowest, upright (the one nearest to sliding it)
    heights = heights or [min(_heights(ph, i))]
    c = ph.obj_pos(i)[:2]
    main, more = _approaches(ph, i, c, start, u)
    groups = [(main, yaws, heights, 0.0), (more, yaws[:2 * MORE_YAWS], heights[:MORE_HEIGHTS], 0.0)]
    st = straddle(ph, i, c, u, min(heights))
    if st is not None:  # open round the handle first (fingers across the push)
        s0 = c - u * (st[1] + PUSH_GAP) + np.array([-u[1], u[0]]) * st[2]
        across = near(math.atan2(u[1], u[0]) + math.pi / 2)
        groups.insert(0, ([(s0, s0, [])], [across, across + math.pi], [min(heights)], st[0]))
    best, best_k = None, -2
    for group, ys, zs, fingers in groups:
        for z in zs:
            for s, drop, via in group:
                stroke = [((*(s + u * t), z), allowed) for t in np.linspace(0.0, PUSH_GAP + STEP + 0.02, STROKE_N)]
                over = [((*(p0 + (drop - p0) * t), zt), free) for t in (0.0, 0.5)]
                fall = [((drop[0], drop[1], zz), free)
                        for zz in np.linspace(zt, z, max(2, int(math.ceil((zt - z) / 0.02)) + 1))]
                fall[-1] = (fall[-1][0], allowed)  # at push height the hand may touch the object (a lid's lever)
                path = over + fall + [((v[0], v[1], z), free) for v in via] + stroke
                for y in ys:
                    tl = _tilts(ph, i, y, u, z, zmax) or ([0.0] if tips else [])
                    if group is more:
                        tl = tl + _lean_tilts(ph, i, y, u, z, zmax)
                    for tilt in tl:
                        mat = _mat(y, tilt)
                        k = _first_hit(rig, [(p, mat, a) for p, a in path], fingers)
                        if k == len(path):
                            return Pose(y, z, tilt, drop, mat, True, s, fingers)
                        if k > best_k:
                            best, best_k = Pose(y, z, tilt, drop, mat, False, s, fingers), k
    return best


def _mat(yaw: float, tilt: float) -> np.ndarray:
    return ik_mod.down_mat(yaw, tilt, "y") if tilt else ik_mod.down_mat(yaw)


def _glide(rig, q, ticks: int, allowed) -> None:
    """Joint targets along a straight line to ``q`` at constant speed, led by the servos' lag (so
    consecutive glides make one continuous motion, not a stop at every waypoint)."""
    ph, q0 = rig.ph, rig.q.copy()
    lead = np.minimum(rig._lead / (ticks * ph.dt_tick), 0.5)
    for k in range(1, ticks + 1):
        ph.set_arm_ctrl(q0 + (q - q0) * (k / ticks + lead))
        rig.tick(1, allowed)
    rig.q = np.asarray(q, float).copy()


def _steer_yaw(yaw0: float, u, a) -> float:
    """The hand yaw that turns its leading flat face square to the aim a (a flat face pushes along its
    normal, wherever it meets a round part): the fingers across the push or along it; within
    TURN_MAX of the chosen yaw (its clearance was checked); a hand at a slant leads with an edge
    and keeps its yaw."""
    c = abs(math.cos(yaw0) * u[0] + math.sin(yaw0) * u[1])  # finger axis against the push
    if c < 0.5:
        want = math.atan2(a[1], a[0]) + math.pi / 2
    elif c > 0.85:
        want = math.atan2(a[1], a[0])
    else:
        return yaw0
    d = (want - yaw0 + math.pi / 2) % math.pi - math.pi / 2
    return yaw0 + max(-TURN_MAX, min(TURN_MAX, d))


def _stroke(rig, i: int, c0, u, start, pose: Pose, allowed, ride) -> None:
    """Closed loop: every SEG_S the object is read, and the hand moves on towards a point LOOK
    ahead on the push line with its face turned square to that aim (a flat face pushes along its
    normal: a drifted object is steered back) and moved across onto the line through the object's
    centre along that aim (a wine glass drifting aside slid off the face's end while the hand
    went on straight), until the object has gone one step or the hand its
    whole stroke. The hand glides at a constant speed in contact (stop-and-go shoved light glasses
    over)."""
    ph = rig.ph
    n = np.array([-u[1], u[0]])
    hand = start + u * (PUSH_GAP - 0.012)
    e0 = float((start - c0) @ n)  # a stroke off the centre line keeps its offset
    rig.line([hand[0], hand[1], pose.z], speed=SPEED_IN, allowed=allowed, step=0.03, mat=pose.mat)
    ticks = max(1, int(round(SEG_S / ph.dt_tick)))
    for k in range(40):
        c = ph.obj_pos(i)[:2]
        if float((c - c0) @ u) >= STEP - 0.004 or float((hand - start) @ u) >= STROKE_MAX - 1e-9:
            break
        _check_blocked(ph, i, ride)
        a = u * LOOK - n * float((c - c0) @ n)
        a /= np.linalg.norm(a)
        m = np.array([-a[1], a[0]])
        e = float((hand - c) @ m) - e0  # the hand's face off the object's line along the aim
        hand = hand - m * max(-CENTRE_MAX, min(CENTRE_MAX, CENTRE_GAIN * e))
        hand = hand + a * SPEED_PUSH * SEG_S * min(1.0, (k + 1) / 3)  # speed ramped up over three steps
        hand = start + u * min(float((hand - start) @ u), STROKE_MAX) + n * float((hand - start) @ n)
        p, mat = _steer_pose(rig, hand, start, u, a, pose, allowed)
        hand = np.asarray(p[:2])
        try:
            q = rig.solve(p, mat)
        except PhysFail:  # out of the arm's reach: the push ends here, judged by how far the object went
            break
        _glide(rig, q, ticks, allowed)
    ph.set_arm_ctrl(rig.q)
    _check_blocked(ph, i, ride)


def _steer_pose(rig, hand, start, u, a, pose: Pose, allowed) -> tuple:
    """The next stroke pose: the steered point with the hand turned to the aim, else with the
    checked yaw, else back on the checked push line with the checked yaw (a hand steering aside
    after a drifting box swept its end into a wine glass beside the line); each checked
    kinematically against the neighbours first."""
    line = start + u * float((hand - start) @ u)
    cands = [((hand[0], hand[1], pose.z), _mat(_steer_yaw(pose.yaw, u, a), pose.tilt)),
             ((hand[0], hand[1], pose.z), pose.mat), ((line[0], line[1], pose.z), pose.mat)]
    for p, mat in cands:
        if _first_hit(rig, [(p, mat, allowed)]) == 1:
            return p, mat
    return cands[-1]


def _check_blocked(ph, i: int, ride) -> None:
    hit = ph.object_touches(i) - {-2} - ride
    if hit:
        raise PhysFail("blocked", f"pushed object {i} ran into object(s) {sorted(hit)}")


def _reaches(rig, p, mat) -> bool:
    return rig.ik.solve(p, mat, rig.q).ok or rig.ik.solve(p, mat, ik_mod.REST).ok


def _rise(rig, zt: float, allowed) -> None:
    """Straight up to zt (IK waypoints 6 cm apart), the hand pointing down at its yaw, else at the
    nearest yaw (15-degree steps, all round) at which IK reaches every waypoint (near the base or at the far
    corners a stroke can end where the arm reaches the table but not the way up at that yaw)."""
    p0 = rig.ph.tcp_pos()
    n = max(1, int(math.ceil(abs(zt - p0[2]) / 0.06)))
    way = [(p0[0], p0[1], p0[2] + (zt - p0[2]) * k / n) for k in range(1, n + 1)]
    for k in sorted(range(-11, 13), key=abs):
        y = rig.yaw + k * math.pi / 12
        if all(_reaches(rig, w, ik_mod.down_mat(y)) for w in way):
            rig.yaw = y
            break
    rig.line([p0[0], p0[1], zt], allowed=allowed, step=0.06)


def push(rig, d: str, u: np.ndarray) -> dict:
    ph = rig.ph
    if rig.held >= 0:
        raise PhysFail("gripper_full", f"the gripper holds object {rig.held}; pushing would drag it")
    i = rig.where
    if i < 0:
        raise PhysFail("no_object", "the hand is not next to an object")
    c0, up0 = ph.obj_pos(i), ph.obj_up(i)
    if c0[2] > 0.01:
        raise PhysFail("not_on_table", f"object {i} does not stand on the table")
    if not in_workspace(c0[:2] + STEP * u):
        raise PhysFail("out_of_reach", f"pushing object {i} {d} leaves the workspace")
    rig.avoid = frozenset()
    ride = riders(ph, i)
    allowed = rig.allowed(i, *ride)
    back = geo._radius_towards(ph, i, c0[:2] - u) + PUSH_GAP
    start = c0[:2] - u * back
    zt = max(c0[2] + ph.height[i] + 0.05, ph.tcp_pos()[2])  # 3 cm: a thermos's top met the pitching hand
    _rise(rig, zt, allowed)
    ph.set_fingers(0.0)
    pose = _push_pose(rig, i, start, u, ride, allowed, zt)
    if not pose.clear:
        rig.notes.append("no push pose with a clear path; the one that goes farthest")
    rig.yaw = pose.yaw
    ph.set_fingers(pose.fingers)
    rig.go(ph.tcp_pos(), pose.mat, allowed=allowed)  # turn and pitch up here, clear of the object
    rig.line([pose.drop[0], pose.drop[1], zt], allowed=allowed, step=0.06, mat=pose.mat)
    rig.line([pose.drop[0], pose.drop[1], pose.z], allowed=allowed, step=0.06, mat=pose.mat)
    start = pose.start
    if abs(float((pose.drop - start) @ np.array([-u[1], u[0]]))) > 1e-6:  # from the side: in at push height (the checked way)
        rig.line([start[0], start[1], pose.z], speed=SPEED_IN, allowed=allowed, step=0.03, mat=pose.mat)
    _stroke(rig, i, c0[:2], u, start, pose, allowed, ride)
    rig.tick(15, allowed)
    moved = ph.obj_pos(i)[:2] - c0[:2]
    along, side = float(moved @ u), float(abs(moved @ np.array([-u[1], u[0]])))
    rig.xy = tuple(ph.obj_pos(i)[:2])
    if not (0.06 <= along <= 0.14 and side <= 0.04):
        raise PhysFail("push_failed", f"object {i} moved {along * 100:.1f} cm along {d}, {side * 100:.1f} cm aside")
    if ph.obj_up(i) < min(TIPPED_UP, up0 - 0.05):  # slid, the spec says; one that fell over did not
        tilt = math.degrees(math.acos(max(-1.0, min(1.0, ph.obj_up(i)))))
        raise PhysFail("push_failed", f"object {i} tipped over ({tilt:.0f} deg from upright) while pushed {d}")
    out = {"moved_m": [round(along, 4), round(side, 4)], "push": [round(math.degrees(pose.tilt)), round(pose.z, 4)]}
    if pose.fingers:
        out["straddle_m"] = round(2 * pose.fingers, 3)  # the fingers' opening round a handle
    return out
