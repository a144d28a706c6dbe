"""Shortest plans by breadth-first search, and proofs of impossibility.

The search runs over the task's relevant primitives (``Task.ops``) and
targets, in a canonical form that loses no shortest plan: avoid tokens stand
right before the move that consumes them, in increasing index order, and name
only objects that move would need avoided (docs/engine.md argues each cut).
Breadth-first order makes the first plan found a shortest one.
"""
from __future__ import annotations

from typing import NamedTuple

from . import tasks as tasks_mod
from .primitives import PRIMITIVES, Fail, avoid_needs
from .tokens import DIRS, fmt
from .world import NONE, World

MAX_DEPTH = 40
MAX_STATES = 200_000


class Plan(NamedTuple):
    plan: list | None  # tokens, or None when impossible
    reason: str  # why it is impossible ("" when a plan exists)
    expanded: int  # states expanded by the search (0 when a rule decided)


def solve(w: World, task: str, targets, params=None, max_depth: int = MAX_DEPTH) -> Plan:
    """The shortest plan for the task, or Plan(None, reason) when none exists."""
    t = tasks_mod.get(task)
    targets, params = tasks_mod.validate(t, targets, params, w.n)
    key = (t.name, targets, tuple(sorted(params.items())), max_depth)
    cache = w.__dict__.setdefault("_plans", {})
    if key not in cache:
        reason = t.impossible(w, targets, params)
        cache[key] = Plan(None, reason, 0) if reason else _bfs(w, t, targets, params, max_depth)
    return cache[key]


def tokens_for(plan: Plan) -> list:
    return list(plan.plan) if plan.plan is not None else ["INVALID"]


def _bfs(w: World, t, targets, params, max_depth: int) -> Plan:
    start = w.initial
    if t.done(w, start, targets, params):
        return Plan([], "", 0)
    seen = {start}
    layer = [(start, ())]
    expanded = 0
    for _ in range(max_depth):
        nxt = []
        for s, path in layer:
            expanded += 1
            for op, arg in _actions(w, s, t, targets, params):
                try:
                    s2 = PRIMITIVES[op](w, s, arg)
                except Fail:
                    continue
                if s2 in seen:
                    continue
                seen.add(s2)
                p2 = path + ((op, arg),)
                if t.done(w, s2, targets, params):
                    return Plan([fmt(o, a) for o, a in p2], "", expanded)
                nxt.append((s2, p2))
        if not nxt:
            return Plan(None, "no sequence of primitives reaches the goal in this scene", expanded)
        if len(seen) > MAX_STATES:
            break
        layer = nxt
    return Plan(None, f"no plan of at most {max_depth} steps reaches the goal", expanded)


def _actions(w: World, s, t, targets, params) -> list:
    ops = t.ops
    dirs = (params["direction"],) if "direction" in params else DIRS
    moves = [("move_down", None)] if not s.down else (
        [("move_dir", d) for d in dirs] if t.pushes and s.held == NONE else [])
    last = max(s.avoid) if s.avoid else -1
    avoids = [("avoid", k) for k in sorted(avoid_needs(w, s)) if k > last]
    if s.avoid:
        return avoids + moves
    acts = avoids + moves
    if s.down:
        acts.append(("move_up", None))
        if s.held == NONE and s.arm >= 0:
            acts += _touch_actions(w, s, t)
    else:
        acts += [("move_to", targets[v]) for v in t.visit if targets[v] not in (s.arm, s.held)]
        if "move_dir" in ops and s.held != NONE:
            acts += [("move_dir", d) for d in dirs]
        if s.held != NONE:
            acts += [(op, None) for op in ("shake", "rotate", "flip") if op in ops]
            if t.measure == "weight":
                acts.append(("measure", "weight"))
    if s.held != NONE and "release" in ops:
        acts.append(("release", None))
    return acts


def _touch_actions(w: World, s, t) -> list:
    """Actions on the object next to the lowered, empty gripper."""
    acts = []
    if "grasp" in t.ops:
        acts.append(("grasp", w.aff[s.arm].grip))
    acts += [(op, None) for op in ("open", "close", "press_button", "fill") if op in t.ops]
    if t.measure and t.measure != "weight":
        acts.append(("measure", t.measure))
    return acts
