"""CLEVR-style functional programs: referring expressions, program nodes, executor.

A program is a list of nodes ``{"function", "inputs", "side_inputs"}``; a
node's inputs are indices of earlier nodes. Functions:

- ``scene`` -> every object index;
- ``filter_<attr>`` (name, size, colour, material, shape, weight, movability),
  side input the value -> the objects of the input set with that value;
- ``relate`` (side input left/right/front/behind) on one object i -> the
  objects standing in that relation to i (``engine.scene.Scene.relate``);
- ``unique`` -> the one object of a set (an error when it is not one);
- the last node is the task itself (function = task name), inputs the target
  objects in order, side inputs the task's parameter values.

:func:`execute` runs a program on a scene and returns the task, targets and
parameters it denotes.
"""
from __future__ import annotations

from typing import NamedTuple

from engine import scene as scene_mod
from engine import tasks as tasks_mod
from engine.errors import V2AError

ATTRS = ("name", "size", "colour", "material", "shape", "weight", "movability")


class ProgramError(V2AError):
    """A program that does not run on a scene (bad node, not unique, ...)."""


class Ref(NamedTuple):
    """How one object is referred to: filters over a base set, the base set's origin."""

    filters: tuple  # ((attr, value), ...) applied in order
    noun: str  # "name" | "generic" | "shape": what the head noun of the phrase is
    relation: str | None = None  # base set = relate(anchor, relation); None = the scene
    anchor: Ref | None = None
    plural: bool = False  # "the red one of the mugs"


class Executed(NamedTuple):
    task: str
    targets: tuple
    params: dict


def attr_of(obj, attr: str) -> str:
    return getattr(obj, attr)


def apply_filters(scene, base, filters) -> tuple:
    out = tuple(base)
    for attr, value in filters:
        out = tuple(i for i in out if attr_of(scene.objects[i], attr) == value)
    return out


def base_set(scene, ref: Ref) -> tuple:
    """The set a reference's filters act on (evaluated without the program)."""
    if ref.relation is None:
        return tuple(range(len(scene)))
    return scene.relate(resolve(scene, ref.anchor), ref.relation)


def resolve(scene, ref: Ref) -> int:
    hits = apply_filters(scene, base_set(scene, ref), ref.filters)
    if len(hits) != 1:
        raise ProgramError(f"reference matches {len(hits)} objects, not one")
    return hits[0]


# ---------------------------------------------------------------- programs
def _add(prog: list, function: str, inputs=(), side=()) -> int:
    prog.append({"function": function, "inputs": list(inputs), "side_inputs": list(side)})
    return len(prog) - 1


def _emit(prog: list, ref: Ref) -> int:
    if ref.relation is None:
        cur = _add(prog, "scene")
    else:
        cur = _add(prog, "relate", [_emit(prog, ref.anchor)], [ref.relation])
    for attr, value in ref.filters:
        cur = _add(prog, f"filter_{attr}", [cur], [value])
    return _add(prog, "unique", [cur])


def build(task: str, refs, params: dict) -> list:
    """The program of one instruction: each reference, then the task node."""
    prog: list = []
    outs = [_emit(prog, r) for r in refs]
    t = tasks_mod.get(task)
    _add(prog, task, outs, [params[k] for k in t.params])
    return prog


# ---------------------------------------------------------------- executor
def _node(scene, fn: str, args: list, side: list):
    if fn == "scene":
        return tuple(range(len(scene)))
    if fn.startswith("filter_"):
        attr = fn[len("filter_"):]
        if attr not in ATTRS or len(args) != 1 or len(side) != 1:
            raise ProgramError(f"bad node {fn}")
        return apply_filters(scene, _set(args[0]), ((attr, side[0]),))
    if fn == "unique":
        s = _set(args[0])
        if len(s) != 1:
            raise ProgramError(f"unique got {len(s)} objects")
        return s[0]
    if fn == "relate":
        if side[0] not in scene_mod.RELATIONS:
            raise ProgramError(f"unknown relation {side[0]!r}")
        return scene.relate(_obj(args[0]), side[0])
    if fn in tasks_mod.TASKS:
        t = tasks_mod.TASKS[fn]
        if len(side) != len(t.params):
            raise ProgramError(f"{fn} takes {len(t.params)} side input(s)")
        return Executed(fn, tuple(_obj(a) for a in args), dict(zip(t.params, side)))
    raise ProgramError(f"unknown function {fn!r}")


def _set(v) -> tuple:
    if not isinstance(v, tuple):
        raise ProgramError("expected a set of objects")
    return v


def _obj(v) -> int:
    if not isinstance(v, int):
        raise ProgramError("expected one object")
    return v


def execute(program: list, scene) -> Executed:
    """Run a program on a scene (engine Scene or scene record)."""
    if isinstance(scene, dict):
        scene = scene_mod.from_record(scene)
    values: list = []
    for k, node in enumerate(program):
        try:
            args = [values[j] for j in node.get("inputs", [])]
        except (IndexError, TypeError):
            raise ProgramError(f"node {k} refers to a later or missing node") from None
        values.append(_node(scene, node["function"], args, list(node.get("side_inputs", []))))
    if not values or not isinstance(values[-1], Executed):
        raise ProgramError("a program must end with a task node")
    return values[-1]
