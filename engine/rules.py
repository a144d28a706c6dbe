"""What every primitive module shares: the registry, ``Fail``, and the checks and state edits
the handlers are written with (:mod:`engine.primitives`, :mod:`engine.handling`).

A handler is ``handler(world, state, arg) -> State``; it raises :class:`Fail` with a stable error
code and a message naming the broken condition, and is registered by one ``@primitive`` line.
"""
from __future__ import annotations

from .world import NONE, State, World, descendants

PRIMITIVES: dict = {}
NOTHING = frozenset()
new_state = tuple.__new__  # new_state(State, fields) is State(*fields) without its Python-level __new__
# the handlers build states from positional slices (s[:6] pos, s[:7] yaw, s[:9] facts): hold the layout
if State._fields[6:] != ("pos", "yaw", "support", "facts"):  # pragma: no cover
    raise ImportError(f"engine.rules builds states by position; State fields are {State._fields}")


class Fail(Exception):
    """A precondition failed; ``code`` is stable, ``message`` is for people."""

    def __init__(self, code: str, message: str):
        self.args = (message,)  # what Exception.__init__(message) does
        self.code = code
        self.message = message

    def __eq__(self, other) -> bool:
        return isinstance(other, Fail) and (self.code, self.message) == (other.code, other.message)

    def __hash__(self) -> int:
        return hash((self.code, self.message))


def primitive(op: str):
    def deco(fn):
        PRIMITIVES[op] = fn
        return fn
    return deco


# ---------------------------------------------------------------- helpers
def require_up(s: State) -> None:
    if s.down:
        raise Fail("arm_down", "the arm is lowered; move::up first")


def require_down(s: State) -> None:
    if not s.down:
        raise Fail("arm_up", "the arm is up; move::down next to the object first")


def require_empty(s: State) -> None:
    if s.held != NONE:
        raise Fail("gripper_full", f"the gripper holds object {s.held}; release it first")


def holding_up(s: State) -> int:
    if s.held == NONE:
        raise Fail("gripper_empty", "nothing is held")
    if s.down:
        raise Fail("arm_down", "the held object must be raised; move::up first")
    return s.held


def touching(w: World, s: State) -> int:
    """The object next to the lowered, empty gripper."""
    if not s.down:
        require_down(s)
    if s.held != NONE:
        require_empty(s)
    i = s.arm
    if i < 0:
        raise Fail("no_object", "the arm is not next to an object")
    if ("shattered", i) in s.facts:
        raise Fail("shattered", f"object {i} is shattered")
    return i


def require_avoided(s: State, close, what: str) -> None:
    if not close:
        return
    missing = sorted(j for j in close if j not in s.avoid)
    if missing:
        toks = " ".join(f"avoid::{j}" for j in missing)
        raise Fail("not_avoided", f"{what} passes close to object(s) {missing}; add {toks} first")


def close_to(w: World, s: State, key, fp, skip: frozenset) -> tuple:
    """(overlapping, close) objects around a footprint (memo key ``key``), ignoring ``skip``."""
    over, close = [], []
    for j in range(w.n):
        if j in skip:
            continue
        g = w.gap(key, fp, j, s)
        if g < 0.0:
            over.append(j)
        elif g < w.clearance:
            close.append(j)
    return over, close


def held_group(s: State) -> frozenset:
    return frozenset((s.held,) + descendants(s, s.held)) if s.held != NONE else frozenset()


def moved(s: State, i: int, xy) -> tuple:
    """Positions with i and everything resting on or in it moved to xy."""
    dx, dy = xy[0] - s.pos[i][0], xy[1] - s.pos[i][1]
    pos = list(s.pos)
    pos[i] = xy
    for j in descendants(s, i):
        pos[j] = (snap(pos[j][0] + dx), snap(pos[j][1] + dy))
    return tuple(pos)


def snap(v: float) -> float:
    """Positions live on a 1e-9 m grid: a step and its reverse give the same float again."""
    return round(v, 9)


def with_at(seq: tuple, i: int, v) -> tuple:
    return seq[:i] + (v,) + seq[i + 1:]


def over_object(s: State) -> int:
    return s.arm if s.arm >= 0 and s.arm != s.held else NONE
