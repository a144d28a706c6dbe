"""The 22 tasks of the paper (Table 2) as registered goal and validity rules.

A task is one :class:`Task` entry: its ``done`` is a pure function of the
world, the final state, the targets and the parameters; its ``impossible``
returns the reason the request cannot be done in this scene, or None.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from collections.abc import Callable

from .errors import TaskError, choices
from .tokens import DIRS
from .world import State, World

BASE_OPS = frozenset({"avoid", "move_to", "move_up", "move_down"})


@dataclass(frozen=True)
class Task:
    id: int
    name: str
    arity: int
    params: tuple
    done: Callable
    impossible: Callable
    ops: frozenset  # primitives the planner may use beside BASE_OPS
    measure: str = ""  # the one property a measuring task may measure
    visit: tuple = (0, 1)  # which targets the arm may travel to in a search
    pushes: bool = False  # whether a search may push (move::<dir> with the arm down)


TASKS: dict = {}


def task(id, name, arity=1, params=(), ops=(), measure="", visit=(0, 1), pushes=False):
    def deco(done, impossible):
        TASKS[name] = Task(id, name, arity, tuple(params), done, impossible,
                           BASE_OPS | frozenset(ops), measure, tuple(visit[:arity]), pushes)
        return TASKS[name]
    return deco


def get(name: str) -> Task:
    try:
        return TASKS[name]
    except KeyError:
        raise TaskError(f"unknown task {name!r}; valid: {choices(sorted(TASKS, key=lambda n: TASKS[n].id))}") from None


def by_id(tid: int) -> Task:
    for t in TASKS.values():
        if t.id == tid:
            return t
    raise TaskError(f"unknown task id {tid}; valid: 1..{len(TASKS)}")


def validate(t: Task, targets, params: dict, n_objects: int) -> tuple:
    """Targets and parameters checked against the task; returns (targets, params)."""
    key = (t.name, tuple(targets), n_objects, tuple(params.items()) if params else ())
    hit = _VALID.get(key)
    if hit is None:
        hit = _validate(t, targets, params, n_objects)
        if len(_VALID) < 100_000:
            _VALID[key] = hit
    return hit


_VALID: dict = {}


def _validate(t: Task, targets, params: dict, n_objects: int) -> tuple:
    try:
        targets = tuple(int(x) for x in targets)
    except (TypeError, ValueError):
        raise TaskError(f"targets must be object indices, got {targets!r}") from None
    if len(targets) != t.arity:
        raise TaskError(f"task {t.name} takes {t.arity} target(s), got {len(targets)}")
    for x in targets:
        if not 0 <= x < n_objects:
            raise TaskError(f"target {x} is out of range (the scene has objects 0..{n_objects - 1})")
    if len(set(targets)) != len(targets):
        raise TaskError(f"task {t.name} needs two different objects, got {targets[0]} twice")
    params = dict(params or {})
    for key in t.params:
        if key not in params:
            raise TaskError(f"task {t.name} needs --param {key}=... ({choices(DIRS)})")
        if params[key] not in DIRS:
            raise TaskError(f"{key} must be one of {choices(DIRS)}, got {params[key]!r}")
    extra = sorted(set(params) - set(t.params))
    if extra:
        raise TaskError(f"task {t.name} takes no parameter {extra[0]!r}"
                        + (f"; valid: {choices(t.params)}" if t.params else ""))
    return targets, params


# ---------------------------------------------------------------- state reads
def held_up(s: State, i: int) -> bool:
    return s.held == i and not s.down


def _shifted(w: World, i: int, d: str) -> tuple:
    x, y = w.initial.pos[i]
    dx, dy = w.dirs[d]
    return (x + dx, y + dy)


def _near(a, b) -> bool:
    return abs(a[0] - b[0]) < 1e-6 and abs(a[1] - b[1]) < 1e-6


def _closer(w: World, s: State, a: int, b: int) -> bool:
    """a nearer b by at least the catalogue's push gain: a push across the line between them
    gains fractions of a millimetre in exact positions, which no physical push shows."""
    return (math.dist(w.initial.pos[a], w.initial.pos[b]) - math.dist(s.pos[a], s.pos[b])
            >= w.push_gain - 1e-9)


def _slid(s: State, i: int) -> bool:
    return s.held != i and s.support[i] < 0 and ("pushed", i) in s.facts and ("lifted", i) not in s.facts


def _event(s: State, kind: str, i: int, over: int | None = None) -> bool:
    return any(f[0] == kind and f[1] == i and (over is None or f[2] == over) for f in s.facts)


def _put_in_reason(w: World, a: int, b: int):
    if not w.aff[a].liftable:
        return f"object {a} is not liftable"
    if not w.aff[b].container:
        return f"object {b} is not a container"
    if not w.fits(a, b):
        return f"object {a} does not fit into object {b}"
    if w.shatters_in(a, b):
        return (f"object {a} is fragile and would fall {w.falls_in(a, b) * 100:.0f} cm into object {b} "
                "(the fingers holding it do not pass the opening)")
    return None


def _needs(flag: str, what: str):
    def reason(w: World, t, p):
        return None if getattr(w.aff[t[0]], flag) else f"object {t[0]} {what}"
    return reason


_LIFT = _needs("liftable", "is not liftable")


def _NEVER(w, t, p):
    return None


# ---------------------------------------------------------------- the 22 tasks
task(1, "pick_up", ops=["grasp"])((lambda w, s, t, p: held_up(s, t[0])), _LIFT)
task(2, "open", ops=["open"])((lambda w, s, t, p: ("open", t[0]) in s.facts), _needs("lid", "has no lid"))
task(3, "measure_weight", ops=["grasp", "measure"], measure="weight")(
    (lambda w, s, t, p: ("measured", "weight", t[0]) in s.facts), _LIFT)
task(4, "measure_stiffness", ops=["measure"], measure="stiffness")(
    (lambda w, s, t, p: ("measured", "stiffness", t[0]) in s.facts), _needs("squeezable", "cannot be squeezed"))
task(5, "measure_roughness", ops=["measure"], measure="roughness")(
    (lambda w, s, t, p: ("measured", "roughness", t[0]) in s.facts), _NEVER)
task(6, "measure_elasticity", ops=["measure"], measure="elasticity")(
    (lambda w, s, t, p: ("measured", "elasticity", t[0]) in s.facts),
    (lambda w, t, p: f"object {t[0]} is fragile" if w.aff[t[0]].fragile else None))
task(7, "empty", ops=["grasp", "flip"])(
    (lambda w, s, t, p: _event(s, "flipped", t[0])),
    (lambda w, t, p: _LIFT(w, t, p) or (None if w.aff[t[0]].container else f"object {t[0]} is not a container")))
task(8, "fill", ops=["fill", "open"])((lambda w, s, t, p: ("filled", t[0]) in s.facts),
                                      _needs("fillable", "cannot hold liquid"))
task(9, "turn_on", ops=["press_button"])((lambda w, s, t, p: ("on", t[0]) in s.facts),
                                        _needs("powered", "is not powered"))
task(10, "boil", ops=["fill", "open", "press_button"])(
    (lambda w, s, t, p: ("filled", t[0]) in s.facts and ("on", t[0]) in s.facts),
    (lambda w, t, p: None if (w.aff[t[0]].heater and w.aff[t[0]].fillable and w.aff[t[0]].powered)
     else f"object {t[0]} cannot heat liquid"))
task(11, "shatter", ops=["grasp", "release"])(
    (lambda w, s, t, p: ("shattered", t[0]) in s.facts),
    (lambda w, t, p: _LIFT(w, t, p) or (None if w.aff[t[0]].fragile else f"object {t[0]} is not fragile")))
task(12, "check_moving_parts", ops=["grasp", "shake"])((lambda w, s, t, p: _event(s, "shaken", t[0])), _LIFT)
task(13, "check_other_side", ops=["grasp", "flip"])((lambda w, s, t, p: _event(s, "flipped", t[0])), _LIFT)
task(14, "pick_up_move_dir", params=["direction"], ops=["grasp", "move_dir"])(
    (lambda w, s, t, p: held_up(s, t[0]) and _near(s.xy, _shifted(w, t[0], p["direction"]))), _LIFT)
task(15, "pick_up_move_over", arity=2, ops=["grasp"])(
    (lambda w, s, t, p: held_up(s, t[0]) and s.arm == t[1]), _LIFT)
task(16, "push_dir", params=["direction"], ops=["move_dir"], pushes=True)(
    (lambda w, s, t, p: _slid(s, t[0]) and _near(s.pos[t[0]], _shifted(w, t[0], p["direction"]))), _NEVER)
task(17, "push_towards", arity=2, ops=["move_dir"], visit=(0,), pushes=True)(
    (lambda w, s, t, p: _slid(s, t[0]) and s.pos[t[1]] == w.initial.pos[t[1]] and _closer(w, s, *t)), _NEVER)
task(18, "stack", arity=2, ops=["grasp", "release"])(
    (lambda w, s, t, p: ("on_top", t[0], t[1]) in s.facts and s.held != t[0]),
    (lambda w, t, p: _LIFT(w, t, p) or (None if w.aff[t[0]].stackable else f"object {t[0]} is not stackable")
     or (None if w.aff[t[1]].stack_base else f"object {t[1]} is no stack base")))
task(19, "put_in", arity=2, ops=["grasp", "release", "open"])(
    (lambda w, s, t, p: ("inside", t[0], t[1]) in s.facts), (lambda w, t, p: _put_in_reason(w, *t)))
task(20, "hide_in", arity=2, ops=["grasp", "release", "open", "close"])(
    (lambda w, s, t, p: ("inside", t[0], t[1]) in s.facts and ("open", t[1]) not in s.facts),
    (lambda w, t, p: _put_in_reason(w, *t) or (None if w.aff[t[1]].lid else f"object {t[1]} has no lid")
     or (None if w.fits_under_lid(*t) else f"object {t[0]} is too tall for object {t[1]}'s lid")))
task(21, "flip_shake_over", arity=2, ops=["grasp", "flip", "shake"])(
    (lambda w, s, t, p: _event(s, "flipped", t[0], t[1]) and _event(s, "shaken", t[0], t[1])),
    (lambda w, t, p: _LIFT(w, t, p) or (None if w.aff[t[1]].container else f"object {t[1]} is not a container")))
task(22, "rotate_put_in", arity=2, ops=["grasp", "rotate", "release", "open"])(
    (lambda w, s, t, p: ("rotated", t[0]) in s.facts and ("inside", t[0], t[1]) in s.facts),
    (lambda w, t, p: _put_in_reason(w, *t)))
