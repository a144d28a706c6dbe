"""Controllers of the travel primitives: avoid, move_to, move_dir (travel and push), move_up, move_down.

Each is ``controller(rig, arg) -> dict`` (notes for the step record) and raises
:class:`~v2a_sim.control.rig.PhysFail` when the motion cannot be done or
went wrong physically.  Preconditions are read from the simulated state
(tcp height, contacts), never from the symbolic engine.
"""
from __future__ import annotations

import math
import weakref

import numpy as np

from engine import catalogue
from engine.scene import DIRECTIONS

from . import geometry as geo
from .rig import HOME, POINT, SLOW, PhysFail

CONTROLLERS: dict = {}
_K = catalogue.load().constants
STEP = _K["push_step_m"]
WS_X, WS_Y = tuple(_K["workspace_x_m"]), tuple(_K["workspace_y_m"])
HOVER = 0.015  # fingertips above an object's top when not straddling it
PUSH_GAP = 0.03  # fingertips start this far behind the pushed object's face
HELD_SPEED = 0.6  # m/s: travel with an object in the gripper
RIM_DEPTH = 0.010  # m: tcp below a rim-gripped container's top (1.2 cm: the inner pad rode the procedural bowls' curving inner wall and crushed them; 0.8 cm: pack bowl1 slipped)
TALL_M, PUSH_TILT = 0.075, math.radians(30)  # pushes of taller objects pitch the hand (see _push_pose)
TIP_RATIO = 1.5  # ... when they are also this many times taller than wide (a toaster is not)


def controller(op: str):
    def deco(fn):
        CONTROLLERS[op] = fn
        return fn
    return deco


def in_workspace(xy) -> bool:
    return WS_X[0] <= xy[0] <= WS_X[1] and WS_Y[0] <= xy[1] <= WS_Y[1]


def check_held(rig, what: str) -> None:
    if rig.held >= 0 and not rig.held_now(rig.held):
        lost = rig.held
        rig.held, rig.grip = -1, ""
        raise PhysFail("slip", f"object {lost} slipped out of the gripper during {what}")


def rise(rig, allowed) -> None:
    p = rig.ph.tcp_pos()
    z = rig.travel_z()
    if p[2] < z - 0.005:
        speed = 0.8 if rig.held < 0 else 0.3 if rig.rim else 0.45 if rig.grip == "attach" else 0.6
        rig.line([p[0], p[1], z], speed=speed, allowed=allowed, step=0.08)


def travel(rig, xy, allowed) -> None:
    rise(rig, allowed)
    # a held object swings on the pads' torsional friction: a rim grip travels gently, any other
    # at half the free speed (a smoothstep of 40 cm at 1.2 m/s peaks near 2 g, flinging tall glasses)
    speed = 1.2 if rig.held < 0 else 0.4 if rig.rim else HELD_SPEED
    rig.go([xy[0], xy[1], rig.travel_z()], speed=speed, allowed=allowed, tol=0.008)
    rig.xy = tuple(xy)


# ---------------------------------------------------------------- avoid / travel
@controller("avoid")
def avoid(rig, i: int) -> dict:
    rig.avoid = rig.avoid | {i}
    return {}


@controller("move_to")
def move_to(rig, i: int) -> dict:
    if rig.lowered():
        raise PhysFail("arm_down", "the hand is lowered; a horizontal travel would sweep the table")
    if i == rig.held and rig.held_now(i):
        raise PhysFail("is_held", f"object {i} is in the gripper")
    allowed = rig.allowed()
    travel(rig, rig.ph.obj_pos(i)[:2], allowed)
    check_held(rig, "travel")
    rig.where, rig.avoid = i, frozenset()
    return {"tcp": np.round(rig.ph.tcp_pos(), 3).tolist()}


@controller("move_dir")
def move_dir(rig, d: str) -> dict:
    u = np.array(DIRECTIONS[d], float)
    if rig.lowered():
        return push(rig, d, u)
    xy = np.asarray(rig.ph.tcp_pos()[:2]) + STEP * u
    if not in_workspace(xy):
        raise PhysFail("out_of_reach", f"one step {d} leaves the arm's workspace")
    travel(rig, xy, rig.allowed())
    check_held(rig, "travel")
    rig.where, rig.avoid = POINT, frozenset()
    return {"tcp": np.round(rig.ph.tcp_pos(), 3).tolist()}


@controller("move_up")
def move_up(rig, _=None) -> dict:
    if not rig.lowered():
        raise PhysFail("arm_up", "the hand is already at travel height")
    rise(rig, rig.allowed(rig.where))
    rig.tick(10, rig.allowed(rig.where))
    check_held(rig, "lifting")
    rig.avoid = frozenset()
    if rig.held >= 0:
        lift = rig.ph.obj_pos(rig.held)[2] - rig.start[rig.held][2]
        if lift < 0.05:
            raise PhysFail("slip", f"object {rig.held} did not rise with the hand ({lift * 100:.1f} cm)")
    return {}


# ---------------------------------------------------------------- lowering
@controller("move_down")
def move_down(rig, _=None) -> dict:
    if rig.lowered():
        raise PhysFail("arm_down", "the hand is already lowered")
    if rig.where == HOME:
        raise PhysFail("no_object", "the arm is at home; move over an object first")
    j = rig.where if rig.where >= 0 else -1
    avoid, rig.avoid = rig.avoid, frozenset()
    if rig.held >= 0:
        z = lower_held(rig, j)
        return {"bottom_z": round(z, 4)}
    if j < 0:
        p = rig.ph.tcp_pos()
        rig.line([p[0], p[1], 0.04], allowed=rig.allowed(), step=0.06)
        return {}
    return lower_at(rig, j, avoid)


def grasp_height(ph, j: int) -> float:
    h = ph.height[j]
    return float(min(max(h / 2.0, h - 0.03, 0.013), h - 0.006) + ph.obj_pos(j)[2])


def rim_grip(ph, j: int) -> bool:
    """A lidless portable container too wide to straddle, gripped by fingers: take it by its rim
    (an appliance such as the blender is not lifted, so the hand hovers over it)."""
    a = ph.scene.objects[j].aff
    return a.container and a.liftable and not a.lid and a.grip in ("soft", "hard") and not geo.straddles(ph, j)


def lower_at_rim(rig, j: int, avoid) -> dict:
    """Fingers open either side of the container's wall, on the rim point the hand can reach most freely."""
    ph = rig.ph
    c = ph.obj_pos(j)
    o = ph.scene.objects[j]
    r = min(o.bbox[0], o.bbox[1]) / 2.0
    mind = [k for k in range(ph.n) if k != j and (k in avoid or geo.footprint_gap(ph, j, k) >= 0.04)]

    def score(a):
        u = np.array([math.cos(a), math.sin(a)])
        spot = c[:2] + u * (r + 0.03)
        free = min((geo.footprint_gap_point(ph, k, spot) for k in mind), default=1.0)
        return (round(min(free, 0.05), 3), -abs(math.cos(a) - (-1.0)))  # clear first, then the robot's side

    a = max((math.pi + k * math.pi / 4 for k in range(8)), key=score)
    u = np.array([math.cos(a), math.sin(a)])
    ph.set_fingers(0.04)
    rig.turn(a, allowed=rig.allowed())
    tcp = c[:2] + u * (r - 0.01)
    top = c[2] + ph.height[j]
    p = ph.tcp_pos()
    rig.go([tcp[0], tcp[1], p[2]], allowed=rig.allowed())
    rig.line([tcp[0], tcp[1], top + 0.04], speed=0.8, allowed=rig.allowed(), step=0.1)
    rig.line([tcp[0], tcp[1], top - RIM_DEPTH], allowed=rig.allowed(j), step=0.03)
    rig.rim = True
    return {"yaw": round(rig.yaw, 3), "rim": True}


def lower_at(rig, j: int, avoid) -> dict:
    ph = rig.ph
    rig.rim = False
    if rim_grip(ph, j):
        return lower_at_rim(rig, j, avoid)
    straddle = geo.straddles(ph, j) and ph.scene.objects[j].aff.grip != "attach"
    ph.set_fingers(0.04)
    c = ph.obj_pos(j)
    z = grasp_height(ph, j) if straddle else c[2] + ph.height[j] + HOVER
    if ph.scene.objects[j].aff.grip == "attach" and not straddle:
        spot = geo.flat_spot(ph, j)  # where the suction cup can seal, near the centre of mass
        if spot is not None and np.linalg.norm(spot[0] - c[:2]) < 0.03:
            c = np.array([spot[0][0], spot[0][1], c[2]])
            z = spot[1] + HOVER
    above = c[2] + ph.height[j] + 0.04
    free = not straddle or geo.narrow_yaw(ph, j)[1] > 0.8 * max(ph.scene.objects[j].bbox[:2])
    low = z - (0.03 if ph.scene.objects[j].aff.grip == "attach" and not straddle else 0.0)  # the cup's descent
    yaw = _clear_yaw(rig, j, avoid, [(c[0], c[1], zz) for zz in np.linspace(above, low, 4)], free)
    rig.turn(yaw, allowed=rig.allowed(), exact=True)
    p = ph.tcp_pos()
    rig.go([c[0], c[1], p[2]], allowed=rig.allowed())
    if p[2] > above + 0.02:
        rig.line([c[0], c[1], above], speed=0.8, allowed=rig.allowed(), step=0.1)
    rig.line([c[0], c[1], z], allowed=rig.allowed(j), step=0.04)
    return {"yaw": round(rig.yaw, 3), "straddle": straddle}


def _clear_yaw(rig, j: int, avoid, path, free: bool, tries: int = 4) -> float:
    """Approach yaw for lowering at j along ``path``: the first of the geometric candidates
    (:func:`geometry.approach_yaws`, each also turned by pi, and a quarter turn when ``free``)
    whose IK poses keep every link off the objects the controller minds (avoided ones and those
    beyond the clearance; a close neighbour not in ``avoid`` is not looked for, as the engine
    has it), and the open fingers off the object itself until the last pose; the old IK-only
    choice when none is clear."""
    ph = rig.ph
    cands = geo.approach_yaws(ph, j, avoid)
    dont = frozenset({j} | {k for k in range(ph.n) if k != j and k not in avoid
                            and geo.footprint_gap(ph, j, k) < 0.04} | rig.allowed())
    near = lambda y: rig.yaw + (y - rig.yaw + math.pi) % (2 * math.pi) - math.pi  # noqa: E731
    from . import ik as ik_mod
    above = dont - {j} if j not in rig.allowed() else dont  # the open fingers pass the object's top edge
    for y in cands[:tries]:
        turns = [(0, 0.0), (0, math.pi)] + ([(1, math.pi / 2), (1, -math.pi / 2)] if free else [])
        for _, yy in sorted(((q, near(y + t)) for q, t in turns), key=lambda v: (v[0], abs(v[1] - rig.yaw))):
            mat = ik_mod.down_mat(yy)
            if not all(any(rig.ik.solve(p, mat, seed).ok for seed in (rig.q, ik_mod.REST)) for p in (path[-1], path[0])):
                continue  # as the IK-only choice: reached from the current or the rest posture, not only by a chain
            poses = [(p, mat, above) for p in path[:-1]] + [(path[-1], mat, dont)]
            if path_hits(rig, poses, dont, fingers=0.08) == set():
                return yy
    return _reachable_yaw(rig, [path[-1], path[0]], cands[0], free)


def _reachable_yaw(rig, points, yaw: float, free: bool) -> float:
    """The yaw nearest the current hand among yaw, yaw + pi (and, when the object allows,
    yaw +- pi/2) whose poses at ``points`` IK reaches; ``yaw`` itself when none does."""
    from . import ik as ik_mod
    cands = [(0, yaw), (0, yaw + math.pi)] + ([(1, yaw + math.pi / 2), (1, yaw - math.pi / 2)] if free else [])
    cands = [(q, rig.yaw + (y - rig.yaw + math.pi) % (2 * math.pi) - math.pi) for q, y in cands]
    cands = [y for q, y in sorted(cands, key=lambda c: (c[0], abs(c[1] - rig.yaw)))]
    for y in cands:
        if all(any(rig.ik.solve(p, ik_mod.down_mat(y), seed).ok for seed in (rig.q, ik_mod.REST)) for p in points):
            return y
    return cands[0]


def placement_bottom(rig, j: int) -> float:
    """Where the held object's bottom should go over j (cavity floor when it is open), or the table."""
    ph = rig.ph
    if j < 0:
        return 0.003
    a = ph.scene.objects[j].aff
    h = ph.scene.objects[rig.held].bbox
    fits = max(h[0], h[1]) <= a.opening  # it passes the opening in any yaw
    if a.container and fits and (not a.lid or ph.lid_angle(j) > 1.0):
        return geo.cavity(ph, j)[2] + 0.005
    return ph.obj_pos(j)[2] + ph.height[j] + 0.005


def lower_held(rig, j: int) -> float:
    """Guarded descent with the held object: stop at the placement height or on contact."""
    ph = rig.ph
    if j >= 0:
        c = geo.cavity(ph, j)[0] if ph.scene.objects[j].aff.container else ph.obj_pos(j)[:2]
        c = c + (ph.tcp_pos()[:2] - ph.obj_pos(rig.held)[:2])  # the held object's centre over c (a rim grip holds it off the tcp)
        rig.go([c[0], c[1], ph.tcp_pos()[2]], allowed=rig.allowed())
        from .lids import clear_of_lid  # lid hook: the hand's long side along an open lid's hinge
        clear_of_lid(rig, j)
    bottom = placement_bottom(rig, j)
    goal = bottom + rig.hold_dz
    rig.tick(6, rig.allowed())
    f0 = _fz(rig, 3)
    p = ph.tcp_pos()
    n = max(1, int(math.ceil((p[2] - goal) / 0.01)))
    hits, prev = 0, f0
    for k in range(1, n + 1):
        rig.go([p[0], p[1], p[2] + (goal - p[2]) * k / n], speed=SLOW, allowed=rig.allowed(j), settle=2, tol=None)
        f = _fz(rig, 2)
        # a support shows as a jump from one 1 cm step to the next; the slow drift of the reading
        # while the arm moves (up to 3 N over 5 cm) is not contact
        hits = hits + 1 if abs(f - prev) > 1.5 or (hits and abs(f - f0) > 3.0) else 0
        prev = f
        if hits >= 2:
            break  # the held object rests on something: stop here
    rig.tick(5, rig.allowed(j))
    check_held(rig, "lowering")
    return float(ph.obj_pos(rig.held)[2])


def _fz(rig, ticks: int) -> float:
    """Mean vertical wrist force over ``ticks`` ticks (the arm holding still)."""
    out = 0.0
    for _ in range(ticks):
        rig.tick(1, rig.allowed(rig.where))
        out += rig.ph.wrist_force()[2]
    return out / ticks


# ---------------------------------------------------------------- push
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
    return sorted(cands, key=lambda y: (-round(min(clear(y), 0.02), 3), abs(y - across)))


def _push_pose(rig, i: int, start, u, ride, allowed, zt: float) -> tuple:
    """(yaw, fingertip height, hand tilt) of a push whose poses IK reaches with every link clear of
    the other objects (a kinematic check down to the push height and along the stroke): the low
    push height first, then one nearer the object's top, so the hand body passes over low
    neighbours; the cheap geometric choice when none is clear.

    The hand body is 5 cm wide, 1.5 cm wider than the closed fingers, and starts 4.5 cm above the
    tcp: on an object taller than ``TALL_M`` (and ``TIP_RATIO`` times its width) it would push the
    upper part and tip a glass over.
    There the hand pitches ``PUSH_TILT`` about the finger axis, fingertips forward, which puts the
    hand body behind the fingers' face.
    """
    from . import ik as ik_mod
    ph = rig.ph
    h = ph.height[i]
    zp = max(0.0105, min(h / 2.0, 0.035))  # thin parts: fingertips 0.5 mm above the table
    heights = [zp] + ([min(h - 0.008, zp + 0.03)] if h - 0.008 > zp + 0.01 else [])
    near = lambda y: rig.yaw + (y - rig.yaw + math.pi / 2) % math.pi - math.pi / 2  # noqa: E731  (as rig.turn)
    yaws = [v for y in _push_yaws(ph, i, start, u, ride) for v in (near(y), near(y) + math.pi)]
    p0 = ph.tcp_pos()[:2]
    over = [(*(p0 + (start - p0) * t), zt) for t in np.linspace(0.0, 1.0, 3)][:-1]
    for z in heights:
        stroke = [(*(start + u * t), z) for t in np.linspace(0.0, PUSH_GAP + STEP + 0.02, 4)]
        drop = [(start[0], start[1], zz) for zz in np.linspace(zt, z, max(2, int(math.ceil((zt - z) / 0.02)) + 1))]
        # from where the hand turns, across to the start and down (clear of the pushed object too,
        # a coffee maker's overhanging top, until the fingertips reach push height), then along
        free = allowed - {i}
        path = [(p, allowed) for p in over] + [(p, free) for p in drop[:-1]] + [(p, allowed) for p in stroke]
        for y in yaws:
            tilt = _push_tilt(y, u) if h >= TALL_M and h >= TIP_RATIO * min(ph.scene.objects[i].bbox[:2]) else 0.0
            mat = ik_mod.down_mat(y, tilt, "y") if tilt else ik_mod.down_mat(y)
            if path_hits(rig, [(p, mat, a) for p, a in path], allowed, fingers=0.0) == set():
                return y, z, tilt
    return yaws[0], zp, 0.0


def _push_tilt(yaw: float, u) -> float:
    """Pitch about the finger axis that points the fingertips along the push (0 when the fingers
    lie along it: the tilt would turn them sideways)."""
    xu = -math.sin(yaw) * u[0] + math.cos(yaw) * u[1]  # the hand's x axis against the push
    return math.copysign(PUSH_TILT, xu) if abs(xu) > 0.7 else 0.0


_POSE_DATA = weakref.WeakKeyDictionary()  # Physics -> a scratch MjData for kinematic checks


def path_hits(rig, poses, allowed, fingers: float | None = None):
    """Objects outside ``allowed`` the arm would touch moving through ``poses`` ((tcp point,
    orientation[, allowed here]) tuples): a kinematic check on a scratch copy of the state, every link, with the
    joint-space path between IK solutions sampled every 0.25 rad as the controller interpolates
    it; None when a pose is out of reach."""
    import mujoco
    from . import ik as ik_mod
    ph = rig.ph
    d = _POSE_DATA.get(ph)
    if d is None:
        d = _POSE_DATA[ph] = mujoco.MjData(ph.model)
    q, hits = np.asarray(rig.q, float), set()
    d.qpos[:] = ph.data.qpos
    if fingers is not None:
        d.qpos[ph.finger_qadr] = fingers / 2
    for pose in poses:
        p, mat = pose[0], pose[1]
        ok = pose[2] if len(pose) > 2 else allowed
        r = rig.ik.solve(p, mat, q)
        if not r.ok:
            r = rig.ik.solve(p, mat, ik_mod.REST)
            if not r.ok:
                return None
        n = max(1, int(math.ceil(float(np.max(np.abs(r.q - q))) / 0.25)))
        for t in np.arange(1, n + 1) / n:
            d.qpos[ph.arm_qadr] = q + (r.q - q) * t
            mujoco.mj_fwdPosition(ph.model, d)
            hits.update(k for k in ph.arm_touches(d) if k not in ok)
        q = np.asarray(r.q, float)
    return hits


def push(rig, d: str, u: np.ndarray) -> dict:
    ph = rig.ph
    if rig.held >= 0:
        raise PhysFail("gripper_full", f"the gripper holds object {rig.held}; pushing would drag it")
    i = rig.where
    if i < 0:
        raise PhysFail("no_object", "the hand is not next to an object")
    c0 = ph.obj_pos(i)
    if c0[2] > 0.01:
        raise PhysFail("not_on_table", f"object {i} does not stand on the table")
    if not in_workspace(c0[:2] + STEP * u):
        raise PhysFail("out_of_reach", f"pushing object {i} {d} leaves the workspace")
    rig.avoid = frozenset()
    ride = riders(ph, i)
    allowed = rig.allowed(i, *ride)
    back = geo._radius_towards(ph, i, c0[:2] - u) + PUSH_GAP
    h = ph.height[i]
    start = c0[:2] - u * back
    zt = max(c0[2] + h + 0.03, ph.tcp_pos()[2])
    rig.line([*ph.tcp_pos()[:2], zt], allowed=allowed, step=0.06)
    ph.set_fingers(0.0)
    from . import ik as ik_mod
    yaw, zp, tilt = _push_pose(rig, i, start, u, ride, allowed, zt)
    rig.turn(yaw, allowed=allowed, exact=True)
    mat = ik_mod.down_mat(rig.yaw, tilt, "y") if tilt else None
    rig.line([start[0], start[1], zt], allowed=allowed, step=0.06, mat=mat)
    rig.line([start[0], start[1], zp], allowed=allowed, step=0.06, mat=mat)
    for k in range(1, 13):  # closed loop: push until the object has gone one step
        along = float((ph.obj_pos(i)[:2] - c0[:2]) @ u)
        if along >= STEP - 0.004:
            break
        hand = start + u * min(PUSH_GAP + STEP * k / 8, PUSH_GAP + STEP + 0.02)
        rig.go([hand[0], hand[1], zp], mat, speed=0.15, allowed=allowed, settle=3, tol=None)
        hit = ph.object_touches(i) - {-2} - ride
        if hit:
            raise PhysFail("blocked", f"pushed object {i} ran into object(s) {sorted(hit)}")
    rig.tick(15, allowed)
    moved = ph.obj_pos(i)[:2] - c0[:2]
    along, side = float(moved @ u), float(abs(moved @ np.array([-u[1], u[0]])))
    rig.xy = tuple(ph.obj_pos(i)[:2])
    if not (0.06 <= along <= 0.14 and side <= 0.04):
        raise PhysFail("push_failed", f"object {i} moved {along * 100:.1f} cm along {d}, {side * 100:.1f} cm aside")
    return {"moved_m": [round(along, 4), round(side, 4)]}
