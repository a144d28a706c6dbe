"""The primitives as registered handlers: preconditions, then effects.

Each handler is ``handler(world, state, arg) -> State`` and raises
:class:`Fail` with an error code and a message naming the broken condition.
A new primitive is one function and one ``@primitive`` line.  This module holds the registry, the
shared checks and the arm's moves; :mod:`engine.handling` the hand's primitives (grasp, release,
lids, measuring, held motions, appliances), registered when this module is imported.
"""
from __future__ import annotations

import contextlib

from .world import HOME, NONE, POINT, State, World, descendants, enclosing_closed, group

PRIMITIVES: dict = {}
_NO = frozenset()
_new = tuple.__new__  # _new(State, fields) is State(*fields) without its Python-level __new__
# the handlers build states from positional slices (s[:6] pos, s[:7] yaw, s[:9] facts): hold the layout
if State._fields[6:] != ("pos", "yaw", "support", "facts"):  # pragma: no cover
    raise ImportError(f"engine.primitives builds states by position; State fields are {State._fields}")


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
def _up(s: State) -> None:
    if s.down:
        raise Fail("arm_down", "the arm is lowered; move::up first")


def _down(s: State) -> None:
    if not s.down:
        raise Fail("arm_up", "the arm is up; move::down next to the object first")


def _empty(s: State) -> None:
    if s.held != NONE:
        raise Fail("gripper_full", f"the gripper holds object {s.held}; release it first")


def _holding_up(s: State) -> int:
    if s.held == NONE:
        raise Fail("gripper_empty", "nothing is held")
    if s.down:
        raise Fail("arm_down", "the held object must be raised; move::up first")
    return s.held


def _touching(w: World, s: State) -> int:
    """The object next to the lowered, empty gripper."""
    if not s.down:
        _down(s)
    if s.held != NONE:
        _empty(s)
    i = s.arm
    if i < 0:
        raise Fail("no_object", "the arm is not next to an object")
    if ("shattered", i) in s.facts:
        raise Fail("shattered", f"object {i} is shattered")
    return i


def _require_avoided(s: State, close, what: str) -> None:
    if not close:
        return
    missing = sorted(j for j in close if j not in s.avoid)
    if missing:
        toks = " ".join(f"avoid::{j}" for j in missing)
        raise Fail("not_avoided", f"{what} passes close to object(s) {missing}; add {toks} first")


def _close_to(w: World, s: State, key, fp, skip: frozenset) -> tuple:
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


def _held_group(s: State) -> frozenset:
    return frozenset((s.held,) + descendants(s, s.held)) if s.held != NONE else frozenset()


def _moved(s: State, i: int, xy) -> tuple:
    """Positions with i and everything resting on or in it moved to xy."""
    dx, dy = xy[0] - s.pos[i][0], xy[1] - s.pos[i][1]
    pos = list(s.pos)
    pos[i] = xy
    for j in descendants(s, i):
        pos[j] = (_snap(pos[j][0] + dx), _snap(pos[j][1] + dy))
    return tuple(pos)


def _snap(v: float) -> float:
    """Positions live on a 1e-9 m grid: a step and its reverse give the same float again."""
    return round(v, 9)


def _with(seq: tuple, i: int, v) -> tuple:
    return seq[:i] + (v,) + seq[i + 1:]


def _over(s: State) -> int:
    return s.arm if s.arm >= 0 and s.arm != s.held else NONE


# ---------------------------------------------------------------- primitives
@primitive("avoid")
def avoid(w: World, s: State, i: int) -> State:
    arm, xy, down, held, grip, av, pos, yaw, support, facts = s
    return _new(State, (arm, xy, down, held, grip, av | {i}, pos, yaw, support, facts))


@primitive("move_to")
def move_to(w: World, s: State, i: int) -> State:
    arm, xy, down, held, grip, av, pos, yaw, support, facts = s
    if down:
        _up(s)
    if i == held:
        raise Fail("is_held", f"object {i} is in the gripper")
    return _new(State, (i, pos[i], False, held, grip, _NO, pos, yaw, support, facts))


@primitive("move_dir")
def move_dir(w: World, s: State, d: str) -> State:
    if not s.down:
        xy = _travel(w, s.xy, d)
        if xy is None:
            raise Fail("out_of_reach", f"one step {d} leaves the workspace")
        _, _, down, held, grip, _, pos, yaw, support, facts = s
        return _new(State, (POINT, xy, down, held, grip, _NO, pos, yaw, support, facts))
    dx, dy = w.dirs[d]
    return _push(w, s, d, dx, dy)


def _travel(w: World, xy, d: str):
    """The hand's point one step towards d, or None out of the workspace (memoised)."""
    key = (xy, d)
    out = w.steps.get(key, key)
    if out is key:
        dx, dy = w.dirs[d]
        out = (_snap(xy[0] + dx), _snap(xy[1] + dy))
        out = w.steps[key] = out if w.in_reach(out) else None
    return out


def _push(w: World, s: State, d: str, dx: float, dy: float) -> State:
    close, xy, i = _pushing(w, s, d, dx, dy)
    if close:
        _require_avoided(s, close, f"pushing object {i} {d}")
    arm, _, down, held, grip, _, pos, yaw, support, facts = s
    return _new(State, (arm, xy, down, held, grip, _NO, _moved(s, i, xy), yaw, support, facts | {("pushed", i)}))


def _pushing(w: World, s: State, d: str, dx: float, dy: float) -> tuple:
    """(objects to avoid, new position, pushed object) of one push; Fail if it cannot."""
    i = _touching(w, s)
    if s.support[i] >= 0:
        raise Fail("not_on_table", f"object {i} rests on object {s.support[i]}; only table objects slide")
    x, y = s.pos[i]
    xy = (_snap(x + dx), _snap(y + dy))
    if not w.in_reach(xy):
        raise Fail("out_of_reach", f"pushing object {i} {d} leaves the workspace")
    key = ("sweep", i, s.pos[i], s.yaw[i], d)
    over, close = _close_to(w, s, key, w.fp_swept(i, s.pos[i], s.yaw[i], d), group(s, i))
    if over:
        raise Fail("blocked", f"object(s) {sorted(over)} stand in the way of pushing object {i} {d}")
    return close, xy, i


@primitive("move_up")
def move_up(w: World, s: State, _=None) -> State:
    arm, xy, down, held, grip, av, pos, yaw, support, facts = s
    if not down:
        _down(s)
    if held != NONE:
        facts = facts | {("lifted", held)}
    return _new(State, (arm, xy, False, held, grip, _NO, pos, yaw, support, facts))


@primitive("move_down")
def move_down(w: World, s: State, _=None) -> State:
    close, what = lowering(w, s)
    if close:
        _require_avoided(s, close, what)
    arm, xy, down, held, grip, av, pos, yaw, support, facts = s
    return _new(State, (arm, xy, True, held, grip, _NO, pos, yaw, support, facts))


def lowering(w: World, s: State) -> tuple:
    """(objects to avoid, description) for lowering the arm here; Fail if it cannot."""
    arm, xy, down, held, _, _, pos, yaw, support, facts = s
    if down:
        _up(s)
    key = (arm, held, xy, pos, yaw, support, facts)
    hit = w.memo.get(key)
    if hit is None:
        try:
            hit = w.memo[key] = (True,) + _lowering(w, s)
        except Fail as f:  # kept as (code, message): a kept exception would keep its
            hit = w.memo[key] = (False, f.code, f.message)  # traceback's frames, a cycle
    if not hit[0]:
        raise Fail(hit[1], hit[2])
    return hit[1:]


def _lowering(w: World, s: State) -> tuple:
    target = _over(s)
    if target >= 0:
        if target in _held_group(s):
            raise Fail("is_held", f"object {target} is carried with the held object {s.held}")
        if ("shattered", target) in s.facts:
            raise Fail("shattered", f"object {target} is shattered")
        c = enclosing_closed(w, s, target)
        if c >= 0:
            raise Fail("lid_closed", f"object {target} is inside object {c}, whose lid is closed")
        skip = group(s, target) | _held_group(s)
        xy, yaw = s.pos[target], s.yaw[target]
        _, close = _close_to(w, s, (target, xy, yaw), w.fp(target, xy, yaw), skip)
        return close, f"lowering at object {target}"
    if s.arm == HOME:
        raise Fail("no_object", "the arm is at home; move over an object first")
    if s.held != NONE:
        key = (s.held, s.xy, s.yaw[s.held])
        fp = w.fp(*key)
    else:
        key, fp = ("hand", s.xy), w.fp_hand(s.xy)
    over, close = _close_to(w, s, key, fp, _held_group(s))
    if over:
        raise Fail("blocked", f"lowering here lands on object(s) {sorted(over)}")
    return close, "lowering here"


def avoid_needs(w: World, s: State) -> frozenset:
    """Every object some next move::down or push from s would need avoided."""
    out = set()
    tries = ((lambda: lowering(w, s)),) if not s.down else tuple(
        (lambda d=d: _pushing(w, s, d, *w.dirs[d])) for d in w.dirs)
    for t in tries:
        with contextlib.suppress(Fail):
            out.update(t()[0])
    return frozenset(out)


from . import handling  # noqa: E402,F401  (registers the hand's primitives; it imports the helpers above)
