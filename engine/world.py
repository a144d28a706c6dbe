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
        self.opening = k["gripper_max_opening_m"]
        self.fit_margin = k["fit_margin"]
        self.x_range = tuple(k["workspace_x_m"])
        self.y_range = tuple(k["workspace_y_m"])
        self.dirs = {d: (v[0] * self.step, v[1] * self.step) for d, v in DIRECTIONS.items()}
        self._poly = {}
        self._gap = {}
        self.memo = {}  # lowering checks by state; a scene sees few distinct ones
        self.trie, self.trie_size = {}, 0  # the checker's memo of plan prefixes
        pos = tuple((o.x, o.y) for o in scene.objects)
        yaw = tuple(o.yaw for o in scene.objects)
        self.initial = State(HOME, HOME_XY, False, NONE, "", frozenset(), pos, yaw,
                             (-1,) * self.n, frozenset())

    def poly(self, i: int, xy, yaw) -> tuple:
        key = (i, xy, yaw)
        p = self._poly.get(key)
        if p is None:
            ex, ey, _ = self.ext[i]
            p = self._poly[key] = geo.rect(xy[0], xy[1], yaw, ex, ey)
        return p

    def frame(self, i: int, xy, yaw) -> tuple:
        ex, ey, _ = self.ext[i]
        return geo.frame(xy[0], xy[1], yaw, ex, ey)

    def swept(self, i: int, xy, yaw, dx: float, dy: float) -> tuple:
        key = ("sweep", i, xy, yaw, dx, dy)
        p = self._poly.get(key)
        if p is None:
            p = self._poly[key] = geo.sweep(self.poly(i, xy, yaw), dx, dy)
        return p

    def gap(self, a_key, a_poly, a_disc, j: int, s: State, a_frame=None) -> float:
        """Footprint gap to object j: exact below the clearance, else a lower bound.
        ``a_frame`` (geometry.frame) marks a rectangle, for the cheaper exact distance."""
        key = (a_key, j, s.pos[j], s.yaw[j])
        g = self._gap.get(key)
        if g is None:
            (cx, cy, r), (x, y) = a_disc, s.pos[j]
            g = math.hypot(x - cx, y - cy) - r - self.radius[j]
            if g < self.clearance:
                b = self.poly(j, s.pos[j], s.yaw[j])
                g = geo.box_gap(a_poly, b)
                if g < self.clearance:
                    g = (geo.rect_gap(a_frame, a_poly, self.frame(j, s.pos[j], s.yaw[j]), b)
                         if a_frame else geo.gap(a_poly, b))
            self._gap[key] = g
        return g

    def in_reach(self, xy) -> bool:
        return self.x_range[0] <= xy[0] <= self.x_range[1] and self.y_range[0] <= xy[1] <= self.y_range[1]

    def fits(self, i: int, j: int) -> bool:
        """Object i fits through the opening of container j."""
        ex, ey, _ = self.ext[i]
        return max(ex, ey) <= self.aff[j].opening * self.fit_margin

    def fits_under_lid(self, i: int, j: int) -> bool:
        return self.ext[i][2] <= self.aff[j].depth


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
