"""The primitives as registered handlers: preconditions, then effects.

Each handler is ``handler(world, state, arg) -> State`` and raises
:class:`Fail` with an error code and a message naming the broken condition.
A new primitive is one function and one ``@primitive`` line.  The registry, ``Fail`` and the
shared checks live in :mod:`engine.rules`; this module holds the arm's moves, and
:mod:`engine.handling` the hand's primitives (grasp, release, lids, measuring, held motions,
appliances), registered when this module is imported.
"""
from __future__ import annotations

import contextlib

from .rules import (NOTHING, PRIMITIVES, Fail, close_to, held_group, moved, new_state, over_object, primitive,
                    require_avoided, require_down, require_up, snap, touching)
from .world import HOME, NONE, POINT, State, World, enclosing_closed, group

__all__ = ["PRIMITIVES", "Fail", "avoid_needs", "lowering", "primitive"]

# ---------------------------------------------------------------- primitives
@primitive("avoid")
def avoid(w: World, s: State, i: int) -> State:
    arm, xy, down, held, grip, av, pos, yaw, support, facts = s
    return new_state(State, (arm, xy, down, held, grip, av | {i}, pos, yaw, support, facts))


@primitive("move_to")
def move_to(w: World, s: State, i: int) -> State:
    arm, xy, down, held, grip, av, pos, yaw, support, facts = s
    if down:
        require_up(s)
    if i == held:
        raise Fail("is_held", f"object {i} is in the gripper")
    return new_state(State, (i, pos[i], False, held, grip, NOTHING, pos, yaw, support, facts))


@primitive("move_dir")
def move_dir(w: World, s: State, d: str) -> State:
    if not s.down:
        xy = _travel(w, s.xy, d)
        if xy is None:
            raise Fail("out_of_reach", f"one step {d} leaves the workspace")
        _, _, down, held, grip, _, pos, yaw, support, facts = s
        return new_state(State, (POINT, xy, down, held, grip, NOTHING, pos, yaw, support, facts))
    dx, dy = w.dirs[d]
    return _push(w, s, d, dx, dy)


def _travel(w: World, xy, d: str):
    """The hand's point one step towards d, or None out of the workspace (memoised)."""
    key = (xy, d)
    out = w.steps.get(key, key)
    if out is key:
        dx, dy = w.dirs[d]
        out = (snap(xy[0] + dx), snap(xy[1] + dy))
        out = w.steps[key] = out if w.in_reach(out) else None
    return out


def _push(w: World, s: State, d: str, dx: float, dy: float) -> State:
    close, xy, i = _pushing(w, s, d, dx, dy)
    if close:
        require_avoided(s, close, f"pushing object {i} {d}")
    arm, _, down, held, grip, _, pos, yaw, support, facts = s
    return new_state(State, (arm, xy, down, held, grip, NOTHING, moved(s, i, xy), yaw, support,
                              facts | {("pushed", i)}))


def _pushing(w: World, s: State, d: str, dx: float, dy: float) -> tuple:
    """(objects to avoid, new position, pushed object) of one push; Fail if it cannot."""
    i = touching(w, s)
    if s.support[i] >= 0:
        raise Fail("not_on_table", f"object {i} rests on object {s.support[i]}; only table objects slide")
    x, y = s.pos[i]
    xy = (snap(x + dx), snap(y + dy))
    if not w.in_reach(xy):
        raise Fail("out_of_reach", f"pushing object {i} {d} leaves the workspace")
    key = ("sweep", i, s.pos[i], s.yaw[i], d)
    over, close = close_to(w, s, key, w.fp_swept(i, s.pos[i], s.yaw[i], d), group(s, i))
    if over:
        raise Fail("blocked", f"object(s) {sorted(over)} stand in the way of pushing object {i} {d}")
    return close, xy, i


@primitive("move_up")
def move_up(w: World, s: State, _=None) -> State:
    arm, xy, down, held, grip, av, pos, yaw, support, facts = s
    if not down:
        require_down(s)
    if held != NONE:
        facts = facts | {("lifted", held)}
    return new_state(State, (arm, xy, False, held, grip, NOTHING, pos, yaw, support, facts))


@primitive("move_down")
def move_down(w: World, s: State, _=None) -> State:
    close, what = lowering(w, s)
    if close:
        require_avoided(s, close, what)
    arm, xy, down, held, grip, av, pos, yaw, support, facts = s
    return new_state(State, (arm, xy, True, held, grip, NOTHING, pos, yaw, support, facts))


def lowering(w: World, s: State) -> tuple:
    """(objects to avoid, description) for lowering the arm here; Fail if it cannot."""
    arm, xy, down, held, _, _, pos, yaw, support, facts = s
    if down:
        require_up(s)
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
    target = over_object(s)
    if target >= 0:
        if target in held_group(s):
            raise Fail("is_held", f"object {target} is carried with the held object {s.held}")
        if ("shattered", target) in s.facts:
            raise Fail("shattered", f"object {target} is shattered")
        c = enclosing_closed(w, s, target)
        if c >= 0:
            raise Fail("lid_closed", f"object {target} is inside object {c}, whose lid is closed")
        skip = group(s, target) | held_group(s)
        xy, yaw = s.pos[target], s.yaw[target]
        _, close = close_to(w, s, (target, xy, yaw), w.fp(target, xy, yaw), skip)
        return close, f"lowering at object {target}"
    if s.arm == HOME:
        raise Fail("no_object", "the arm is at home; move over an object first")
    if s.held != NONE:
        key = (s.held, s.xy, s.yaw[s.held])
        fp = w.fp(*key)
    else:
        key, fp = ("hand", s.xy), w.fp_hand(s.xy)
    over, close = close_to(w, s, key, fp, held_group(s))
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
