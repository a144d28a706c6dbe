"""The hand's primitives: grasp and release (with where a released part lands), open and close,
the touch measurements, the held motions (shake, rotate, flip) and the appliances (press_button,
fill).  Registered in :data:`engine.rules.PRIMITIVES` by the same ``@primitive`` line."""
from __future__ import annotations

from .rules import Fail, close_to, held_group, holding_up, new_state, over_object, primitive, touching, with_at
from .world import NONE, POINT, State, World, descendants, rot90


@primitive("grasp")
def grasp(w: World, s: State, grip: str) -> State:
    i = touching(w, s)
    a = w.aff[i]
    if not a.liftable:
        raise Fail("not_liftable", f"object {i} cannot be lifted: not portable, or wider than the fingers close "
                   f"({w.grasp_width * 100:.1f} cm) with no open rim")
    if grip != a.grip:
        raise Fail("wrong_grip", f"object {i} needs grasp::{a.grip}, not grasp::{grip}")
    if i in s.support:
        on_top = [j for j in range(w.n) if s.support[j] == i and ("on_top", j, i) in s.facts]
        if on_top:
            raise Fail("blocked", f"object(s) {on_top} rest on object {i}")
    arm, xy, down, _, _, av, pos, yaw, support, facts = s
    if support[i] < 0:
        return new_state(State, (arm, xy, down, i, grip, av, pos, yaw, support, facts))
    facts = frozenset(f for f in facts if not (f[0] in ("inside", "on_top") and f[1] == i))
    return new_state(State, (arm, xy, down, i, grip, av, pos, yaw, with_at(support, i, -1), facts))


@primitive("release")
def release(w: World, s: State, _=None) -> State:
    h = s.held
    if h == NONE:
        raise Fail("gripper_empty", "nothing is held")
    j = over_object(s)
    if not s.down and w.aff[h].fragile:
        return _land(w, s, h, -1, s.facts | {("shattered", h)}, arm=POINT)
    if j >= 0:
        rel = _placement(w, s, h, j, dropped=not s.down)
        if rel == "inside" and w.shatters_in(h, j):
            return _land(w, s, h, -1, s.facts | {("shattered", h)}, arm=POINT)
        return _land(w, s, h, j, s.facts | {(rel, h, j)}, arm=j)
    if not s.down:
        key = (h, s.xy, s.yaw[h])
        over, _ = close_to(w, s, key, w.fp(*key), held_group(s))
        if over:
            raise Fail("blocked", f"object {h} would fall onto object(s) {sorted(over)}")
    return _land(w, s, h, -1, s.facts, arm=h)


def _placement(w: World, s: State, h: int, j: int, dropped: bool) -> str:
    if j in held_group(s):
        raise Fail("cannot_place", f"object {j} is carried with object {h}; it cannot go on or in it")
    a = w.aff[j]
    empty = not any(("inside", k, j) in s.facts for k in range(w.n))
    if a.container and (not a.lid or ("open", j) in s.facts) and empty and w.fits(h, j):
        return "inside"
    if dropped:
        raise Fail("unstable_drop", f"object {h} dropped onto object {j} would topple; lower it first")
    free = not any(("on_top", k, j) in s.facts for k in range(w.n))
    if a.stack_base and w.aff[h].stackable and free and ("shattered", j) not in s.facts:
        return "on_top"
    why = "closed" if a.container and a.lid and ("open", j) not in s.facts else "not a fitting container or a free base"
    raise Fail("cannot_place", f"object {h} cannot be placed on or in object {j} ({why})")


def _land(w: World, s: State, h: int, j: int, facts, arm: int) -> State:
    xy = s.pos[j] if j >= 0 else s.xy
    pos = list(s.pos)
    for k in (h,) + descendants(s, h):
        pos[k] = xy
    _, hand, down, _, _, av, _, yaw, support, _ = s
    return new_state(State, (arm, hand, down, NONE, "", av, tuple(pos), yaw, with_at(support, h, j), facts))


def _lidded(w: World, s: State) -> int:
    i = touching(w, s)
    if not w.aff[i].lid:
        raise Fail("no_lid", f"object {i} has no lid")
    return i


@primitive("open")
def open_(w: World, s: State, _=None) -> State:
    i = _lidded(w, s)
    if ("open", i) in s.facts:
        raise Fail("already_open", f"object {i} is already open")
    return new_state(State, s[:9] + (s.facts | {("open", i)},))


@primitive("close")
def close(w: World, s: State, _=None) -> State:
    i = _lidded(w, s)
    if ("open", i) not in s.facts:
        raise Fail("already_closed", f"object {i} is already closed")
    out = [k for k in range(w.n) if ("inside", k, i) in s.facts and not w.fits_under_lid(k, i)]
    if out:
        raise Fail("sticks_out", f"object(s) {out} stick out of object {i}; the lid cannot close")
    return new_state(State, s[:9] + (s.facts - {("open", i)},))


@primitive("measure")
def measure(w: World, s: State, prop: str) -> State:
    if prop == "weight":
        i = holding_up(s)
    else:
        i = touching(w, s)
        if prop == "stiffness" and not w.aff[i].squeezable:
            raise Fail("not_squeezable", f"object {i} does not fit between the fingers to be squeezed")
        if prop == "elasticity" and w.aff[i].fragile:
            raise Fail("fragile", f"object {i} is fragile; pressing it to measure elasticity would break it")
    return new_state(State, s[:9] + (s.facts | {("measured", prop, i)},))


@primitive("shake")
def shake(w: World, s: State, _=None) -> State:
    h = holding_up(s)
    return new_state(State, s[:9] + (s.facts | {("shaken", h, over_object(s))},))


@primitive("rotate")
def rotate(w: World, s: State, _=None) -> State:
    h = holding_up(s)
    return new_state(State, s[:7] + (with_at(s.yaw, h, rot90(s.yaw[h])), s.support, s.facts | {("rotated", h)}))


@primitive("flip")
def flip(w: World, s: State, _=None) -> State:
    """A wrist half turn and back: the contents spill, the object ends upright."""
    h = holding_up(s)
    spilled = [k for k in range(w.n) if ("inside", k, h) in s.facts]
    facts = set(s.facts)
    facts.discard(("filled", h))
    facts.add(("flipped", h, over_object(s)))
    support, pos = list(s.support), list(s.pos)
    for k in spilled:
        facts.discard(("inside", k, h))
        support[k], pos[k] = -1, s.xy
        if w.aff[k].fragile:
            facts.add(("shattered", k))
    return new_state(State, s[:6] + (tuple(pos), s.yaw, tuple(support), frozenset(facts)))


@primitive("press_button")
def press_button(w: World, s: State, _=None) -> State:
    i = touching(w, s)
    if not w.aff[i].powered:
        raise Fail("not_powered", f"object {i} has no power button")
    return new_state(State, s[:9] + (s.facts ^ {("on", i)},))


@primitive("fill")
def fill(w: World, s: State, _=None) -> State:
    i = touching(w, s)
    a = w.aff[i]
    if not a.fillable:
        raise Fail("not_fillable", f"object {i} cannot hold liquid")
    if a.lid and ("open", i) not in s.facts:
        raise Fail("lid_closed", f"object {i} is closed; open it first")
    if ("filled", i) in s.facts:
        raise Fail("already_filled", f"object {i} is already full")
    return new_state(State, s[:9] + (s.facts | {("filled", i)},))
