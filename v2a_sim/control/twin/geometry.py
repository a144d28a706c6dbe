"""Geometry read from the simulated state: footprints, cavities, approach yaws."""
from __future__ import annotations

import math

import mujoco
import numpy as np

from engine import geometry as eg

from ...sim import objects as objects_mod
from ..constants import CLEARANCE, FINGER_SPAN, MIN_SQUEEZE_H

HAND_HALF_LEN = 0.10  # the hand body reaches 10 cm each way along the finger axis


def local_xy(ph, i: int, xy) -> np.ndarray:
    """xy in object i's frame (yaw only), from its simulated pose."""
    p, yaw = ph.obj_pos(i), ph.obj_yaw(i)
    d = np.asarray(xy, float) - p[:2]
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])


def inside_footprint(ph, i: int, xy, margin: float = 0.0, shrink: float = 1.0) -> bool:
    ex, ey, _ = ph.scene.objects[i].bbox
    lx, ly = local_xy(ph, i, xy)
    return abs(lx) <= ex * shrink / 2 + margin and abs(ly) <= ey * shrink / 2 + margin


def footprint_gap(ph, i: int, j: int) -> float:
    """Approximate gap between the footprints of i and j (bounding circles of the boxes' axes)."""
    pi, pj = ph.obj_pos(i)[:2], ph.obj_pos(j)[:2]
    d = float(np.linalg.norm(pi - pj))
    return d - radius_towards(ph, i, pj) - radius_towards(ph, j, pi)


def engine_gap(ph, i: int, j: int) -> float:
    """The engine's footprint gap between i and j (its yaw-turned bounding rectangles,
    engine.geometry) where the twin has them now: the gap its clearance rule reads."""
    a, b = (eg.rect_footprint(*map(float, ph.obj_pos(k)[:2]), ph.obj_yaw(k), *ph.scene.objects[k].bbox[:2])
            for k in (i, j))
    return float(eg.fp_gap(a, b))


def clearance() -> float:
    """The gripper's clearance of the catalogue (``gripper_clearance_m``): a neighbour nearer the
    target than this is a close one, which a lowering minds only when the plan avoids it."""
    return CLEARANCE


def minded_near(ph, i: int, j: int, avoid) -> bool:
    """Whether a lowering at i looks out for j: j is avoided, or beyond the clearance by the
    engine's own footprint gap (the bounding-circle gap read up to 5 cm more, so the hand
    dodged neighbours the engine calls close, and corrupted plans without their avoid passed)."""
    return j in avoid or engine_gap(ph, i, j) >= clearance()


def footprint_gap_point(ph, i: int, xy) -> float:
    """Approximate distance from a point to object i's footprint (negative inside)."""
    p = ph.obj_pos(i)[:2]
    return float(np.linalg.norm(np.asarray(xy) - p)) - radius_towards(ph, i, xy)


def radius_towards(ph, i: int, xy) -> float:
    ex, ey, _ = ph.scene.objects[i].bbox
    v = local_xy(ph, i, xy)
    n = float(np.linalg.norm(v))
    if n < 1e-9:
        return 0.0
    ux, uy = abs(v[0]) / n, abs(v[1]) / n
    t = min((ex / 2) / ux if ux > 1e-9 else 1e9, (ey / 2) / uy if uy > 1e-9 else 1e9)
    return t


def narrow_yaw(ph, i: int) -> tuple:
    """(yaw of the object's narrow horizontal axis, its width)."""
    ex, ey, _ = ph.scene.objects[i].bbox
    yaw = ph.obj_yaw(i)
    return (yaw, ex) if ex <= ey else (yaw + math.pi / 2, ey)


def straddles(ph, i: int) -> bool:
    """The open fingers can close on object i's sides (narrow enough and tall enough)."""
    o = ph.scene.objects[i]
    return min(o.bbox[0], o.bbox[1]) <= FINGER_SPAN and o.bbox[2] >= MIN_SQUEEZE_H


def hand_clearance(ph, i: int, yaw: float, others) -> float:
    """Least distance from the hand's footprint (a 20 x 5 cm bar at yaw over object i) to others."""
    c = ph.obj_pos(i)[:2]
    u = np.array([math.cos(yaw), math.sin(yaw)])
    best = 1e9
    for j in others:
        pj = ph.obj_pos(j)[:2]
        along = float(np.clip(np.dot(pj - c, u), -HAND_HALF_LEN, HAND_HALF_LEN))
        d = float(np.linalg.norm(pj - (c + along * u))) - radius_towards(ph, j, c + along * u) - 0.025
        best = min(best, d)
    return best


def approach_yaw(ph, i: int, avoid) -> float:
    """Finger yaw for lowering at object i, turned away from the objects the controller must mind.

    As the engine's rule: a neighbour whose footprint is farther than the
    clearance from i is the controller's own business (it turns the 20 cm hand
    away from it), a close one only when the plan lists it in ``avoid``; a
    close neighbour not listed is not looked for, and is touched if it is in
    the hand's way.  Yaws are tried in 15-degree steps (within 30 degrees of
    the narrow axis when the fingers must straddle an elongated object).
    """
    return approach_yaws(ph, i, avoid)[0]


def approach_yaws(ph, i: int, avoid) -> list:
    """The candidate yaws of :func:`approach_yaw`, best first."""
    base, width = narrow_yaw(ph, i)
    if width > FINGER_SPAN:  # too wide to put the fingers either side: the table's x axis
        base = 0.0
    mind = [j for j in range(ph.n) if j != i and minded_near(ph, i, j, avoid)]
    elongated = straddles(ph, i) and width < 0.8 * max(ph.scene.objects[i].bbox[:2])
    span = 2 if elongated else 6
    cands = [base + k * math.pi / 12 for k in range(-span, span + 1)]
    if not mind:
        return sorted(cands, key=lambda y: abs(y - base))
    return sorted(cands, key=lambda y: (-round(min(hand_clearance(ph, i, y, mind), 0.03), 3), abs(y - base)))


def cavity(ph, j: int) -> tuple:
    """(centre xy, inner radius, floor z, rim z) of container j from its pose and affordances."""
    o = ph.scene.objects[j]
    p = ph.obj_pos(j)
    a = o.aff
    cx, cy = objects_mod.cavity_offset(o, ph.twin.objects[j].mesh_source)
    r = ph.obj_mat(j)
    centre = p[:2] + r[:2, 0] * cx + r[:2, 1] * cy
    floor = p[2] + max(o.bbox[2] - a.depth, 0.0)
    return centre, a.opening / 2.0, floor, p[2] + o.bbox[2]


def ray_down(ph, xy, top: float = 0.6):
    """(object index or -1, hit height) of a vertical ray onto the scene's collision geoms at xy."""
    gid = np.zeros(1, dtype=np.int32)
    groups = np.array([0, 0, 0, 1, 0, 0], dtype=np.uint8)  # collision geoms only (group 3)
    arm_root = ph.model.body("link0").id
    start = top
    for _ in range(12):  # through the arm: mj_ray excludes one body, and a hand over the part hid its top
        d = mujoco.mj_ray(ph.model, ph.data, np.array([xy[0], xy[1], start]), np.array([0.0, 0.0, -1.0]),
                          groups, 0, arm_root, gid)
        if d < 0 or gid[0] < 0:
            return -1, 0.0
        if not ph.arm_geom[gid[0]]:
            return int(ph.owner[gid[0]]), start - float(d)
        start -= float(d) + 1e-4
    return -1, 0.0


def flat_spot(ph, i: int, patch: float = 0.01) -> tuple:
    """(xy, height) of the flat patch on object i's top nearest its centre (for the suction cup).

    Rays on a grid over the footprint; a spot counts when it and its four
    neighbours ``patch`` away all hit object i within 3 mm of one height.
    The grid is tried nearest the centre first (equal distances in grid order)
    and the first spot that counts is taken.
    """
    c = ph.obj_pos(i)[:2]
    o = ph.scene.objects[i]
    yaw = ph.obj_yaw(i)
    ux, uy = np.array([math.cos(yaw), math.sin(yaw)]), np.array([-math.sin(yaw), math.cos(yaw)])
    top = ray_top(ph, c, 0.5 * float(np.hypot(*o.bbox[:2])) + patch)
    steps = np.linspace(-0.4, 0.4, 9)
    grid = [c + a * o.bbox[0] * ux + b * o.bbox[1] * uy for a in steps for b in steps]
    for xy in sorted(grid, key=lambda p: float(np.linalg.norm(p - c))):  # stable: ties keep the grid order
        k, z = ray_down(ph, xy, top)
        if k == i and all(h[0] == i and abs(h[1] - z) < 0.003
                          for h in (ray_down(ph, xy + patch * v, top) for v in (ux, -ux, uy, -uy))):
            return xy, z
    return None


def ray_top(ph, xy, radius: float, top: float = 0.6) -> float:
    """A start height for rays cast within ``radius`` of ``xy``: just under the lowest point of the
    arm geoms above that disc (their collision boxes in world axes), at most ``top``; rays from
    there meet no arm geom (each one met on the way costs a re-cast in :func:`ray_down`)."""
    m, d = ph.model, ph.data
    g = np.nonzero(ph.arm_geom)[0]
    g = g[np.hypot(d.geom_xpos[g, 0] - xy[0], d.geom_xpos[g, 1] - xy[1]) < m.geom_rbound[g] + radius]
    if len(g) == 0:
        return top
    r = d.geom_xmat[g].reshape(-1, 3, 3)
    low = d.geom_xpos[g, 2] + np.einsum("nk,nk->n", r[:, 2, :], m.geom_aabb[g, :3]) \
        - np.einsum("nk,nk->n", np.abs(r[:, 2, :]), m.geom_aabb[g, 3:])
    return float(min(top, low.min() - 1e-4))


def long_axis_spots(ph, i: int, reach: float, step: float = 0.015) -> list:
    """(xy, height) of points on object i's long axis, ``step`` apart and at most ``reach`` from its
    centre, nearest the centre first, whose top is flat along the axis (the rays 1 cm either way
    along it hit i within 3 mm of the same height): where a suction cup can seal on a knife's blade
    or a spoon's handle, narrower than :func:`flat_spot`'s square patch."""
    ex, ey, _ = ph.scene.objects[i].bbox
    yaw = ph.obj_yaw(i) + (0.0 if ex >= ey else math.pi / 2)
    u = np.array([math.cos(yaw), math.sin(yaw)])
    c = ph.obj_pos(i)[:2]
    top = ray_top(ph, c, reach + 0.01)
    out = []
    for k in sorted(range(-int(reach / step), int(reach / step) + 1), key=lambda k: (abs(k), k)):
        xy = c + k * step * u
        hit, z = ray_down(ph, xy, top)
        if hit == i and all(h[0] == i and abs(h[1] - z) < 0.003
                            for h in (ray_down(ph, xy + s * 0.01 * u, top) for s in (-1.0, 1.0))):
            out.append((xy, z))
    return out


def body_pieces(ph, i: int) -> list:
    """World points of each of object i's own collision geoms (mesh vertices; box and cylinder
    corners), one array per geom, from the simulated pose (its lid and levers excluded)."""
    m, d = ph.model, ph.data
    out = []
    for g in np.nonzero((ph.owner == i) & (m.geom_bodyid == ph.body_of[i]) & (m.geom_contype != 0))[0]:
        if m.geom_type[g] == 7:  # mesh
            a, n = m.mesh_vertadr[m.geom_dataid[g]], m.mesh_vertnum[m.geom_dataid[g]]
            v = m.mesh_vert[a:a + n]
        else:  # box / cylinder: the corners of its box
            s = m.geom_size[g]
            sz = s if m.geom_type[g] == 6 else np.array([s[0], s[0], s[1]])
            v = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * sz
        out.append(d.geom_xpos[g] + v @ d.geom_xmat[g].reshape(3, 3).T)
    return out


def body_points(ph, i: int, z_min: float = -1.0) -> np.ndarray:
    """:func:`body_pieces` together, at or above height ``z_min``."""
    out = body_pieces(ph, i)
    if not out:
        return np.zeros((0, 3))
    p = np.concatenate(out)
    return p[p[:, 2] >= z_min]


def grip_width(ph, i: int, yaw: float, z_min: float) -> float:
    """Twice object i's reach from its centre along finger yaw ``yaw``, above ``z_min``: the opening
    the fingers, centred on it, need to pass its sides."""
    p = body_points(ph, i, z_min)
    if len(p) == 0:
        return straddle_width(ph, i, yaw)
    w = (p[:, :2] - ph.obj_pos(i)[:2]) @ np.array([math.cos(yaw), math.sin(yaw)])
    return 2.0 * float(np.abs(w).max())


def straddle_width(ph, i: int, yaw: float) -> float:
    """The bounding box's extent along finger yaw ``yaw``."""
    ex, ey, _ = ph.scene.objects[i].bbox
    a = yaw - ph.obj_yaw(i)
    return abs(ex * math.cos(a)) + abs(ey * math.sin(a))


DRIFT_M, DRIFT_RAD = 0.01, 0.1  # how far a press may have shoved an object that still stands where it was set


def far_at_rest(ph, j: int, k: int) -> bool:
    """j and k both still stand within a press's drift of their scene poses, where the engine's
    footprints put them beyond the clearance: the engine's primitives never moved them, so its
    clearance rule still reads them there.  A kettle twisted 2.3 degrees by the lever press of its
    own open read 4.3 -> 3.9 cm from the mug beside it, was no longer looked for, and was met."""
    rects = []
    for i in (j, k):
        o = ph.scene.objects[i]
        turn = abs((ph.obj_yaw(i) - o.yaw + math.pi) % (2 * math.pi) - math.pi)
        if np.hypot(*(ph.obj_pos(i)[:2] - [o.x, o.y])) > DRIFT_M or turn > DRIFT_RAD:
            return False
        rects.append(eg.rect_footprint(float(o.x), float(o.y), float(o.yaw), *o.bbox[:2]))
    return float(eg.fp_gap(*rects)) >= clearance()
