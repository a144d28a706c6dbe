"""The primitives as registered handlers: preconditions, then effects.

Each handler is ``handler(world, state, arg) -> State`` and raises
:class:`Fail` with an error code and a message naming the broken condition.
A new primitive is one function and one ``@primitive`` line.
"""
from __future__ import annotations

from .world import HOME, NONE, POINT, State, World, descendants, enclosing_closed, group, rot90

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
        try:
            out.update(t()[0])
        except Fail:
            pass
    return frozenset(out)


@primitive("grasp")
def grasp(w: World, s: State, grip: str) -> State:
    i = _touching(w, s)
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
        return _new(State, (arm, xy, down, i, grip, av, pos, yaw, support, facts))
    facts = frozenset(f for f in facts if not (f[0] in ("inside", "on_top") and f[1] == i))
    return _new(State, (arm, xy, down, i, grip, av, pos, yaw, _with(support, i, -1), facts))


@primitive("release")
def release(w: World, s: State, _=None) -> State:
    h = s.held
    if h == NONE:
        raise Fail("gripper_empty", "nothing is held")
    j = _over(s)
    if not s.down and w.aff[h].fragile:
        return _land(w, s, h, -1, s.facts | {("shattered", h)}, arm=POINT)
    if j >= 0:
        rel = _placement(w, s, h, j, dropped=not s.down)
        return _land(w, s, h, j, s.facts | {(rel, h, j)}, arm=j)
    if not s.down:
        key = (h, s.xy, s.yaw[h])
        over, _ = _close_to(w, s, key, w.fp(*key), _held_group(s))
        if over:
            raise Fail("blocked", f"object {h} would fall onto object(s) {sorted(over)}")
    return _land(w, s, h, -1, s.facts, arm=h)


def _placement(w: World, s: State, h: int, j: int, dropped: bool) -> str:
    if j in _held_group(s):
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
    return _new(State, (arm, hand, down, NONE, "", av, tuple(pos), yaw, _with(support, h, j), facts))


def _lidded(w: World, s: State) -> int:
    i = _touching(w, s)
    if not w.aff[i].lid:
        raise Fail("no_lid", f"object {i} has no lid")
    return i


@primitive("open")
def open_(w: World, s: State, _=None) -> State:
    i = _lidded(w, s)
    if ("open", i) in s.facts:
        raise Fail("already_open", f"object {i} is already open")
    return _new(State, s[:9] + (s.facts | {("open", i)},))


@primitive("close")
def close(w: World, s: State, _=None) -> State:
    i = _lidded(w, s)
    if ("open", i) not in s.facts:
        raise Fail("already_closed", f"object {i} is already closed")
    out = [k for k in range(w.n) if ("inside", k, i) in s.facts and not w.fits_under_lid(k, i)]
    if out:
        raise Fail("sticks_out", f"object(s) {out} stick out of object {i}; the lid cannot close")
    return _new(State, s[:9] + (s.facts - {("open", i)},))


@primitive("measure")
def measure(w: World, s: State, prop: str) -> State:
    if prop == "weight":
        i = _holding_up(s)
    else:
        i = _touching(w, s)
        if prop == "stiffness" and not w.aff[i].squeezable:
            raise Fail("not_squeezable", f"object {i} does not fit between the fingers to be squeezed")
        if prop == "elasticity" and w.aff[i].fragile:
            raise Fail("fragile", f"object {i} is fragile; pressing it to measure elasticity would break it")
    return _new(State, s[:9] + (s.facts | {("measured", prop, i)},))


@primitive("shake")
def shake(w: World, s: State, _=None) -> State:
    h = _holding_up(s)
    return _new(State, s[:9] + (s.facts | {("shaken", h, _over(s))},))


@primitive("rotate")
def rotate(w: World, s: State, _=None) -> State:
    h = _holding_up(s)
    return _new(State, s[:7] + (_with(s.yaw, h, rot90(s.yaw[h])), s.support, s.facts | {("rotated", h)}))


@primitive("flip")
def flip(w: World, s: State, _=None) -> State:
    """A wrist half turn and back: the contents spill, the object ends upright."""
    h = _holding_up(s)
    spilled = [k for k in range(w.n) if ("inside", k, h) in s.facts]
    facts = set(s.facts)
    facts.discard(("filled", h))
    facts.add(("flipped", h, _over(s)))
    support, pos = list(s.support), list(s.pos)
    for k in spilled:
        facts.discard(("inside", k, h))
        support[k], pos[k] = -1, s.xy
        if w.aff[k].fragile:
            facts.add(("shattered", k))
    return _new(State, s[:6] + (tuple(pos), s.yaw, tuple(support), frozenset(facts)))


@primitive("press_button")
def press_button(w: World, s: State, _=None) -> State:
    i = _touching(w, s)
    if not w.aff[i].powered:
        raise Fail("not_powered", f"object {i} has no power button")
    return _new(State, s[:9] + (s.facts ^ {("on", i)},))


@primitive("fill")
def fill(w: World, s: State, _=None) -> State:
    i = _touching(w, s)
    a = w.aff[i]
    if not a.fillable:
        raise Fail("not_fillable", f"object {i} cannot hold liquid")
    if a.lid and ("open", i) not in s.facts:
        raise Fail("lid_closed", f"object {i} is closed; open it first")
    if ("filled", i) in s.facts:
        raise Fail("already_filled", f"object {i} is already full")
    return _new(State, s[:9] + (s.facts | {("filled", i)},))
