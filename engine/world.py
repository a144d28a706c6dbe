"""A compiled scene (:class:`World`) and the engine state (:class:`State`).

A World holds what never changes during a plan: the objects' affordances and
extents, the constants, and memoised footprint gaps. A State is an immutable
NamedTuple; primitives return a new one and share every unchanged field.
"""
from __future__ import annotations

import math
from typing import NamedTuple

from . import catalogue as cat_mod
from . import geometry as geo
from .scene import DIRECTIONS, Scene

HOME, POINT, NONE = -1, -2, -1
HOME_XY = (0.30, 0.0)


class State(NamedTuple):
    arm: int  # HOME, POINT, or the index of the object the arm is at
    xy: tuple  # arm position in the table plane
    down: bool
    held: int  # NONE or the held object's index
    grip: str  # "" when empty
    avoid: frozenset
    pos: tuple  # (x, y) of each object (a held object is at the arm)
    yaw: tuple
    support: tuple  # -1 on the table, else the index it rests on or in
    facts: frozenset  # ("open", i), ("on", i), ("inside", i, j), ("flipped", i, over), ...


class World:
    """Static, per-scene data shared by every state of that scene."""

    def __init__(self, scene: Scene, catalogue=None):
        k = (catalogue or cat_mod.load()).constants
        self.scene = scene
        self.n = len(scene)
        self.aff = tuple(o.aff for o in scene.objects)
        self.ext = tuple(o.bbox for o in scene.objects)
        self.radius = tuple(math.hypot(e[0], e[1]) / 2.0 for e in self.ext)
        self.clearance = k["gripper_clearance_m"]
        self.step = k["push_step_m"]
        self.push_gain = k["push_gain_m"]
        self.opening = k["gripper_max_opening_m"]
        self.grasp_width = k["gripper_grasp_width_m"]
        self.fit_margin = k["fit_margin"]
        self.finger = k["finger_thickness_m"]
        self.safe_drop = k["fragile_impact_mps"] ** 2 / (2 * 9.81)  # the fall a fragile part survives
        self.x_range = tuple(k["workspace_x_m"])
        self.y_range = tuple(k["workspace_y_m"])
        self.dirs = {d: (v[0] * self.step, v[1] * self.step) for d, v in DIRECTIONS.items()}
        self._fp = {}  # footprints by pose
        self._gap = {}
        self.memo = {}  # lowering checks by state; a scene sees few distinct ones
        self.steps = {}  # travel steps: (hand point, direction) -> next point or None
        self.trie, self.trie_size = {}, 0  # the checker's memo of plan prefixes
        pos = tuple((o.x, o.y) for o in scene.objects)
        yaw = tuple(o.yaw for o in scene.objects)
        self.initial = State(HOME, HOME_XY, False, NONE, "", frozenset(), pos, yaw,
                             (-1,) * self.n, frozenset())

    def poly(self, i: int, xy, yaw) -> tuple:
        return self.fp(i, xy, yaw)[0]

    def frame(self, i: int, xy, yaw) -> tuple:
        return self.fp(i, xy, yaw)[1]

    def fp(self, i: int, xy, yaw) -> tuple:
        """Object i's footprint at a pose (geometry.footprint), memoised."""
        key = (i, xy, yaw)
        f = self._fp.get(key)
        if f is None:
            ex, ey, _ = self.ext[i]
            f = self._fp[key] = geo.rect_footprint(xy[0], xy[1], yaw, ex, ey)
        return f

    def fp_hand(self, xy) -> tuple:
        """The open hand's square at a point of the table."""
        key = ("hand", xy)
        f = self._fp.get(key)
        if f is None:
            o = self.opening
            f = self._fp[key] = geo.rect_footprint(xy[0], xy[1], 0.0, o, o)
        return f

    def fp_swept(self, i: int, xy, yaw, d: str) -> tuple:
        """The corridor object i sweeps in one push towards d (no frame: a hexagon)."""
        key = ("sweep", i, xy, yaw, d)
        f = self._fp.get(key)
        if f is None:
            dx, dy = self.dirs[d]
            f = self._fp[key] = geo.footprint(geo.sweep(self.fp(i, xy, yaw)[0], dx, dy))
        return f

    def gap(self, a_key, a, j: int, s: State) -> float:
        """Footprint gap from footprint ``a`` (memo key ``a_key``) to object j: exact
        below the clearance, else a lower bound (bounding discs, then boxes)."""
        xy, yaw = s.pos[j], s.yaw[j]
        key = (a_key, j, xy, yaw)
        g = self._gap.get(key)
        if g is None:
            cx, cy, r = a[2]
            g = math.hypot(xy[0] - cx, xy[1] - cy) - r - self.radius[j]
            if g < self.clearance:
                b = geo.fp_detail(self.fp(j, xy, yaw))
                g = geo.fp_box_gap(geo.fp_detail(a), b)
                if g < self.clearance:
                    g = geo.fp_gap(a, b)
            self._gap[key] = g
        return g

    def in_reach(self, xy) -> bool:
        return self.x_range[0] <= xy[0] <= self.x_range[1] and self.y_range[0] <= xy[1] <= self.y_range[1]

    def fits(self, i: int, j: int) -> bool:
        """Object i fits through the opening of container j."""
        return fit_width(self.ext[i], self.scene.objects[i].shape) <= self.aff[j].opening * self.fit_margin

    def falls_in(self, i: int, j: int) -> float:
        """How far object i falls when it is let go lowered into container j: 0 where the fingers
        holding it pass j's opening, else j's depth below i's height (the fingers stop on the rim)."""
        ex, ey, ez = self.ext[i]
        if max(ex, ey) + 2 * self.finger <= self.aff[j].opening:
            return 0.0
        return max(0.0, self.aff[j].depth - ez)

    def shatters_in(self, i: int, j: int) -> bool:
        """Object i, fragile, let go lowered into container j falls farther than it survives."""
        return self.aff[i].fragile and self.falls_in(i, j) > self.safe_drop

    def fits_under_lid(self, i: int, j: int) -> bool:
        return self.ext[i][2] <= self.aff[j].depth


def fit_width(bbox, shape: str) -> float:
    """The opening a part needs: its wider side, or for a cuboid its diagonal (held flat, the hand
    does not turn its sides to the opening: a 13.5 cm square board in a 14.8 cm round pot rested
    on the rim and the lid on it, catalogue version 4)."""
    ex, ey = bbox[0], bbox[1]
    return math.hypot(ex, ey) if shape == "cuboid" else max(ex, ey)


def group(s: State, i: int) -> frozenset:
    """i, what it rests on, and what rests on or in it: the objects that move as one."""
    root = _root(s, i)
    return frozenset(j for j in range(len(s.support)) if _root(s, j) == root)


def _root(s: State, j: int) -> int:
    """The table-standing object under j. Supports never form a cycle (release refuses
    to put an object on or in what it carries); the bound only guards that invariant."""
    for _ in range(len(s.support)):
        if s.support[j] < 0:
            return j
        j = s.support[j]
    raise AssertionError(f"support cycle through object {j}: {s.support}")


def descendants(s: State, i: int) -> tuple:
    """Objects resting on or in i, directly or not (not i itself)."""
    out = []
    for j in range(len(s.support)):
        k = s.support[j]
        while k >= 0:
            if k == i:
                out.append(j)
                break
            k = s.support[k]
    return tuple(out)


def enclosing_closed(w: World, s: State, i: int) -> int:
    """The closed lidded container that i is inside, or -1."""
    k, child = s.support[i], i
    while k >= 0:
        if ("inside", child, k) in s.facts and w.aff[k].lid and ("open", k) not in s.facts:
            return k
        child, k = k, s.support[k]
    return -1


def rot90(yaw: float) -> float:
    return (yaw + math.pi / 2.0) % (2.0 * math.pi)
