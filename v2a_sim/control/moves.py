"""Controllers of the travel primitives: avoid, move_to, move_dir (travel; pushes in push.py), move_up, move_down.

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
CUP_DESCENT = 0.012  # m: how far below the hover pose the kinematic check follows the suction cup's descent
HELD_SPEED = 0.6  # m/s: travel with an object in the gripper
LID_CLEAR_M = 0.03  # m: a held part's bottom over the top of a standing open lid while travelling
RIM_DEPTH = 0.010  # m: tcp below a rim-gripped container's top (1.2 cm: the inner pad rode the procedural bowls' curving inner wall and crushed them; 0.8 cm: pack bowl1 slipped)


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


def rise(rig, allowed, z: float | None = None) -> None:
    p = rig.ph.tcp_pos()
    z = rig.travel_z() if z is None else z
    if p[2] < z - 0.005:
        speed = 0.8 if rig.held < 0 else 0.3 if rig.rim else 0.45 if rig.grip == "attach" else 0.6
        if getattr(rig, "tilt", 0.0):  # lowered leaning (tilt.py): keep the lean beside the obstacle, level on the way up
            from .tilt import tilted_rise
            tilted_rise(rig, allowed, z, min(speed, 0.45))
        elif rig.held >= 0 and rig.grip in ("soft", "hard"):
            # one smooth sweep peaking at 0.45 m/s: 8 cm stop-and-go steps slid a 5 cm glass 13 mm
            # along the 2 cm pads, one sweep peaking at 0.6 m/s 7-9 mm, at 0.45 m/s 3 mm
            rig.sweep_line([p[0], p[1], z], min(speed, 0.45), allowed)
        else:
            rig.line([p[0], p[1], z], speed=speed, allowed=allowed, step=0.08)


def held_travel_z(rig) -> float:
    """Travel height; a held part's bottom also passes LID_CLEAR_M over every standing open lid.

    An open lid stands up to about its width over its object's top (a 20 cm pot's reaches 29 cm):
    a soda can carried at the usual height met pot1's lid at the hinge side and knocked it shut
    before the part could be put in (hide_in then failed already_closed at its close)."""
    z = rig.travel_z()
    if rig.held >= 0:
        top = open_lid_top(rig.ph, rig.held)
        if top > 0.0:
            z = max(z, top + rig.hold_dz + LID_CLEAR_M)
    return z


def open_lid_top(ph, skip: int = -1) -> float:
    """The highest point (world z) of any open lid's colliding geoms but object ``skip``'s; 0 if none."""
    m, d, top = ph.model, ph.data, 0.0
    for i, o in enumerate(ph.twin.objects):
        if i == skip or not o.lid_hinge or ph.lid_angle(i) < 0.15:
            continue
        for g in np.nonzero(m.geom_bodyid == m.jnt_bodyid[m.joint(o.lid_hinge).id])[0]:
            if m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0:
                continue  # visual only
            r = d.geom_xmat[g].reshape(3, 3)
            c = d.geom_xpos[g] + r @ m.geom_aabb[g, :3]
            top = max(top, float(c[2] + np.abs(r[2]) @ m.geom_aabb[g, 3:]))
    return top


def travel(rig, xy, allowed) -> None:
    z = held_travel_z(rig)
    rise(rig, allowed, z)
    # a held object swings on the pads' torsional friction: a rim grip travels gently, any other
    # at half the free speed (a smoothstep of 40 cm at 1.2 m/s peaks near 2 g, flinging tall glasses)
    speed = 1.2 if rig.held < 0 else 0.4 if rig.rim else HELD_SPEED
    if rig.held >= 0 and rig.grip in ("soft", "hard"):  # a straight line at the hand's orientation (a joint-space move tilts the hand on the way)
        rig.sweep_line([xy[0], xy[1], z], speed, allowed, tol=0.008)
    else:
        rig.go([xy[0], xy[1], z], speed=speed, allowed=allowed, tol=0.008)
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
        from .push import push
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
    rig.descent_avoid = avoid  # what the held part's descent (lids.clear_of_lid) may not touch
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
    return (a.container and a.liftable and not a.lid and a.grip in ("soft", "hard")
            and (not geo.straddles(ph, j) or _tight_straddle(ph, j)))


TIGHT_M = 0.07  # m: a lidless container wider than this is taken by its rim, not straddled


def _tight_straddle(ph, j: int) -> bool:
    """The open fingers (7.7 cm apart) pass a 7.4 cm bowl with 1.5 mm a side: a few mm off its centre a
    finger lands on the rim or inside, tips the bowl (fill: not_upright) or, lowered onto its inner
    curve, presses it with 42 N (crushed); so such a bowl is taken by its rim like the wider ones."""
    return min(ph.scene.objects[j].bbox[:2]) > TIGHT_M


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
    ph.set_fingers(0.04)
    top = c[2] + ph.height[j]
    from .lids import open_lid_margin  # a neighbour's open lid with room for the lagging arm
    with open_lid_margin(ph):
        a, yaw = _clear_rim(rig, j, avoid, order, np.array(c[:2]), r, top)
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


CHECK_MARGIN = 0.005  # m: clearance a descent's kinematic check asks for first (the real hand ran 3-5 mm off
# the checked path, lagging the servos or pressed aside by a fingertip, and met a can the check had cleared)
MARGINS = (CHECK_MARGIN, CHECK_MARGIN / 2, 0.0)  # tried in turn: the roomiest pose first (a glass beside a
# pot: a yaw checked with 0.1 mm to spare met the pot's rim; one with 2.5 mm passed)
CUP_OPENING = 0.03  # m: finger opening over a suction grasp: the 2.4 cm cup passes between the pads
OFFSET_REACH = 0.3  # of an attach-grip part's length: how far along it an off-centre suction spot may be


def _clear_rim(rig, j: int, avoid, order, c, r: float, top: float) -> tuple:
    """(rim angle, finger yaw) of the first rim point of ``order`` whose descent (from the hand's
    height to RIM_DEPTH below the rim, fingers either side of the wall) keeps every link off what
    the lowering minds and IK reaches, first with CHECK_MARGIN to spare; (None, None) when none
    does.  The footprint score alone put the hand's 20 cm body on a pot's lever beside a bowl,
    or its tcp out of reach near the robot's base."""
    z0, above = rig.ph.tcp_pos()[2], top + 0.04
    near = lambda y: rig.yaw + (y - rig.yaw + math.pi) % (2 * math.pi) - math.pi  # noqa: E731
    for margin in MARGINS:
        for a in order:
            xy = c + np.array([math.cos(a), math.sin(a)]) * (r - 0.01)
            hi = list(np.linspace(z0, above, 2 + int((z0 - above) / 0.08))[:-1]) if z0 > above + 0.02 else []
            path = [(xy[0], xy[1], h) for h in [*hi, *np.linspace(above, top - RIM_DEPTH, 4)]]
            for yy in sorted((near(a), near(a + math.pi)), key=lambda y: abs(y - rig.yaw)):
                if _descent_clear(rig, j, avoid, path, len(hi), yy, 0.08, margin, sweep=False) \
                        and _rim_close_clear(rig, j, avoid, path[-1], yy, margin):
                    return a, yy
    return None, None


def _rim_close_clear(rig, j: int, avoid, p, yaw: float, margin: float) -> bool:
    """The fingers closing on the wall at the rim pose p keep off the others (a food box's lever
    stood between the outer finger and a bowl)."""
    from . import ik as ik_mod
    mat = ik_mod.down_mat(yaw)
    end = rig.ik.solve(p, mat, rig.q)
    end = end if end.ok else rig.ik.solve(p, mat, ik_mod.REST)
    dont = _minded(rig, j, avoid)[0]
    return all(path_hits(rig, [(p, mat, dont)], dont, fingers=w, q0=end.q, margin=margin) == set()
               for w in (0.05, 0.02))


def lower_at(rig, j: int, avoid) -> dict:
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
    yaw = _clear_yaw(rig, j, avoid, path, free, n_high, fingers, MARGINS[:1] if attach else MARGINS)
    if yaw is None and straddle:  # no clear yaw across the narrow side: any yaw the fingers pass the body at
        yaw, c = _wide_straddle(rig, j, avoid, z, descent)
    tilt = 0.0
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
    if p[2] > above + 0.02:
        rig.line([c[0], c[1], above], speed=0.8, allowed=rig.allowed(), step=0.1, mat=mat)
    rig.line([c[0], c[1], z], allowed=rig.allowed(j), step=0.04, mat=mat)
    rig.tilt = tilt
    rig.spot = (j, (float(c[0]), float(c[1])))  # where the hand came down at j (grasp::attach seals there)
    out = {"yaw": round(rig.yaw, 3), "straddle": straddle}
    if tilt:
        out["tilt"] = round(tilt, 3)
    return out


def _offset_spot(rig, j: int, avoid, c, z, descent, free: bool, fingers: float, margin: float) -> tuple:
    """(yaw, centre, tcp height) over the first flat patch along the part's long axis, nearest its
    centre first and at most OFFSET_REACH of its length from it, whose descent checks clear; (None,
    c, z) when none is.  A knife beside a soda can: over its middle every yaw of the 5 cm wide hand
    met the can; 4.5 cm along the blade the hand passes beside it."""
    ph = rig.ph
    reach = OFFSET_REACH * max(ph.scene.objects[j].bbox[:2])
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
    dont = frozenset({j} | {k for k in range(ph.n) if k != j and not geo.minded_near(ph, j, k, avoid)} | rig.allowed())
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
    near = lambda y: rig.yaw + (y - rig.yaw + math.pi) % (2 * math.pi) - math.pi  # noqa: E731
    order = []
    for y in cands:
        turns = [(0, 0.0), (0, math.pi)] + ([(1, math.pi / 2), (1, -math.pi / 2)] if free else [])
        order += [yy for _, yy in sorted(((q, near(y + t)) for q, t in turns),
                                         key=lambda v: (v[0], abs(v[1] - rig.yaw)))]
    return order


def _descent_clear(rig, j: int, avoid, path, n_high: int, yaw: float, fingers: float = 0.08,
                   margin: float = 0.0, sweep: bool = True, mat=None) -> bool:
    """The descent along ``path`` at finger yaw ``yaw`` is reachable (its last pose and the one
    above the object, from the current or the rest posture, as the IK-only choice) and keeps
    every link off what the lowering minds."""
    from . import ik as ik_mod
    mat = ik_mod.down_mat(yaw) if mat is None else mat  # a leaning hand (tilt.py) passes its own
    if not all(any(rig.ik.solve(p, mat, seed).ok for seed in (rig.q, ik_mod.REST)) for p in (path[-1], path[n_high])):
        return False
    dont, above = _minded(rig, j, avoid)
    poses = [(p, mat, above) for p in path[:-1]] + [(path[-1], mat, dont)]
    forbid = open_lid_geoms(rig.ph, j)
    if path_hits(rig, poses, dont, fingers=fingers, forbid=forbid, margin=margin) != set():
        return False
    if not sweep or not geo.straddles(rig.ph, j):
        return True
    # the fingers then close on the sides: what stands between a finger and the body is swept too
    width = min(geo.grip_width(rig.ph, j, yaw, path[-1][2] - 0.02), 0.08)
    end = rig.ik.solve(path[-1], mat, rig.q)
    end = end if end.ok else rig.ik.solve(path[-1], mat, ik_mod.REST)
    return path_hits(rig, [(path[-1], mat, dont)], dont, fingers=width, forbid=forbid, q0=end.q, margin=margin) == set()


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
    near = lambda y: rig.yaw + (y - rig.yaw + math.pi) % (2 * math.pi) - math.pi  # noqa: E731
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
    cands = [(q, rig.yaw + (y - rig.yaw + math.pi) % (2 * math.pi) - math.pi) for q, y in cands]
    cands = [y for q, y in sorted(cands, key=lambda c: (c[0], abs(c[1] - rig.yaw)))]
    for y in cands:
        if all(any(rig.ik.solve(p, ik_mod.down_mat(y), seed).ok for seed in (rig.q, ik_mod.REST)) for p in points):
            return y
    return cands[0]


def goes_into(ph, h: int, j: int) -> bool:
    """j is a container, open, whose opening h's footprint passes in any yaw (the fit rule)."""
    if j < 0:
        return False
    a, e = ph.scene.objects[j].aff, ph.scene.objects[h].bbox
    return bool(a.container and max(e[0], e[1]) <= a.opening and (not a.lid or ph.lid_angle(j) > 1.0))


PALM_ABOVE_TCP = 0.045  # m: the hand body's lower face above the tcp (panda.xml: 0.1034 - 0.058)


def placement_bottom(rig, j: int, reach: bool = True) -> float:
    """Where the held object's bottom should go over j (cavity floor when it is open), or the table.

    Into a container, no deeper than the hand can go (``reach``): the 20 x 5 cm hand body spans
    every opening, so the tcp stays ``PALM_ABOVE_TCP`` (less 2 mm) below the top of its walls;
    aimed at the floor, the guarded descent pressed the palm onto a pot's rim at 170-190 N."""
    ph = rig.ph
    if j < 0:
        return 0.003
    if goes_into(ph, rig.held, j):
        _, _, floor, rim = geo.cavity(ph, j)
        if not reach:
            return floor + 0.005
        if ph.scene.objects[j].aff.lid:  # open, its walls end a lid's thickness below the top
            from ..sim.procedural import lid_thickness
            rim -= lid_thickness(ph.scene.objects[j].bbox[2])
        return max(floor + 0.005, rim - PALM_ABOVE_TCP + 0.002 - rig.hold_dz)
    return ph.obj_pos(j)[2] + ph.height[j] + 0.005


def _caught(rig, j: int, bottom: float) -> bool:
    """A part on the suction cup, inside j's opening and still more than 2 cm above where it goes,
    caught on the opening's wall, not on a support: a 14.7 cm plate in a pot's 14.8 cm opening
    rests on a rim hull 0.1 mm inside it and passes with one more step; held there and let go,
    it slid off and fell 8-9 cm (1.3-1.4 m/s: broken).  The cup's lip takes the push; a finger
    grip pushed on slides up the pads and drops the part (glass3 into mug2), so not for them."""
    ph = rig.ph
    z = float(ph.obj_pos(rig.held)[2])
    return (rig.grip == "attach" and goes_into(ph, rig.held, j)
            and bottom + 0.02 < z < geo.cavity(ph, j)[3] - 0.005)


def _fingers_floor(rig, j: int) -> float:
    """The lowest tcp height at which the fingers, as they hold the part, stay above j's walls when
    they do not pass its opening: each finger box's lower corners against the twin's wall, found by
    a ray from the cavity's centre just under the rim towards the corner.  A rim pinch holds a bowl
    with one finger outside its wall: lowered into a pot the finger came down on the pot's rim
    (170 N) and the bowl was torn out of the pinch.  -inf when the fingers pass."""
    import mujoco
    ph = rig.ph
    if rig.grip not in ("soft", "hard") or not goes_into(ph, rig.held, j):
        return -math.inf
    m, d = ph.model, ph.data
    c, _, _, rim = geo.cavity(ph, j)
    if ph.scene.objects[j].aff.lid:
        from ..sim.procedural import lid_thickness
        rim -= lid_thickness(ph.scene.objects[j].bbox[2])
    groups = np.array([0, 0, 0, 1, 0, 0], dtype=np.uint8)
    gid, low, hit = np.zeros(1, dtype=np.int32), math.inf, False
    start = np.array([c[0], c[1], rim - 0.004])
    for g in set().union(*ph.finger_geoms):
        size, mat = m.geom_size[g], d.geom_xmat[g].reshape(3, 3)
        for sx in (-1, 1):
            for sy in (-1, 1):
                q = d.geom_xpos[g] + mat @ (size * np.array([sx, sy, 1.0]))
                q = q if q[2] < d.geom_xpos[g][2] else d.geom_xpos[g] + mat @ (size * np.array([sx, sy, -1.0]))
                low = min(low, float(q[2]))
                v = np.array([q[0] - c[0], q[1] - c[1], 0.0])
                r = float(np.linalg.norm(v))
                if r < 1e-6:
                    continue
                w = mujoco.mj_ray(m, d, start, v / r, groups, 0, ph.body_of[rig.held], gid)
                hit = hit or (w >= 0 and ph.owner[gid[0]] == j and r > w - 0.001)
    return rim + (float(ph.tcp_pos()[2]) - low) + 0.003 if hit else -math.inf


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
    goal = max(bottom + rig.hold_dz, _fingers_floor(rig, j)) if j >= 0 else bottom + rig.hold_dz
    rig.tick(6, rig.allowed())
    f0 = _fz(rig, 3)
    p = ph.tcp_pos()
    # the 1 cm steps laid towards the floor (as before the hand's reach limited them), cut at goal
    deep = min(goal, placement_bottom(rig, j, reach=False) + rig.hold_dz)
    n = max(1, int(math.ceil((p[2] - deep) / 0.01)))
    zs = [z for z in (p[2] + (deep - p[2]) * k / n for k in range(1, n + 1)) if z > goal + 1e-9] + [goal]
    hits, prev, caught = 0, f0, False
    for z in zs:
        rig.go([p[0], p[1], z], speed=SLOW, allowed=rig.allowed(j), settle=2, tol=None)
        f = _fz(rig, 2)
        # a support shows as a jump from one 1 cm step to the next; the slow drift of the reading
        # while the arm moves (up to 3 N over 5 cm) is not contact
        hits = hits + 1 if abs(f - prev) > 1.5 or (hits and abs(f - f0) > 3.0) else 0
        prev = f
        if hits >= 2 and not caught and _caught(rig, j, bottom):
            caught, hits = True, 0  # once per descent: caught again, it is stuck and stops there
            continue
        if hits >= 2:
            # the held object (or the fingers) rests on something: hold where the hand is; the
            # target 2 steps lower pressed the servos 2 cm into the support (300 N on a glass's rim)
            q = ph.tcp_pos()
            rig.go([p[0], p[1], q[2] + 0.002], speed=SLOW, allowed=rig.allowed(j), settle=2, tol=None)
            break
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


_POSE_DATA = weakref.WeakKeyDictionary()  # Physics -> a scratch MjData for kinematic checks


def path_hits(rig, poses, allowed, fingers: float | None = None, forbid=(), q0=None, margin: float = 0.0):
    """Objects outside ``allowed`` the arm would touch moving through ``poses`` ((tcp point,
    orientation[, allowed here]) tuples): a kinematic check on a scratch copy of the state, every link, with the
    joint-space path between IK solutions sampled every 0.25 rad as the controller interpolates
    it; None when a pose is out of reach.  Contacts with the geoms ``forbid`` (an open lid of an
    allowed object) count wherever they are.  ``q0``: the joints the path starts from (default the
    current target).  ``margin``: near misses closer than this count as touches (the arm's collision
    margins raised that much for the check only, restored before returning)."""
    if margin > 0.0:
        m, arm = rig.ph.model, rig.ph.arm_geom
        keep = m.geom_margin[arm].copy()
        m.geom_margin[arm] = np.maximum(keep, margin)
        try:
            return path_hits(rig, poses, allowed, fingers, forbid, q0)
        finally:
            m.geom_margin[arm] = keep
    import mujoco
    from . import ik as ik_mod
    ph = rig.ph
    d = _POSE_DATA.get(ph)
    if d is None:
        d = _POSE_DATA[ph] = mujoco.MjData(ph.model)
    q, hits = np.asarray(rig.q if q0 is None else q0, float), set()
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
            if forbid and d.ncon:
                pair = ph._arm_pair_l
                hits.update(pair[a][b] for a, b in d.contact.geom[:d.ncon].tolist()
                            if (a in forbid or b in forbid) and pair[a][b] >= 0)
        q = np.asarray(r.q, float)
    return hits
