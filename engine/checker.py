"""Run a plan through the engine and return a typed verdict."""
from __future__ import annotations

from typing import NamedTuple

from . import tasks as tasks_mod
from .errors import ParseError
from .primitives import PRIMITIVES, Fail
from .tokens import INVALID, PLAN_MAX, parse_token, split, vocabulary
from .world import State, World


class Verdict(NamedTuple):
    success: bool  # ran without error and (with a task) the task is done
    done: bool  # the task's goal holds in the final state
    error: str | None  # None, "parse", or a primitive's failure code
    step: int | None  # 0-based index of the failing token
    token: str | None
    detail: object  # the primitive's Fail, or the message text
    state: State | None  # final state (the state before the failing step on error)

    @property
    def message(self) -> str:
        d = self.detail
        return f"step {self.step} ({self.token}): {d.message}" if isinstance(d, Fail) else str(d)

    def as_dict(self) -> dict:
        return {"success": self.success, "done": self.done, "error": self.error,
                "step": self.step, "token": self.token, "message": self.message}


_new = tuple.__new__  # _new(Verdict, fields) is Verdict(*fields) without its Python-level __new__
_NOT_DONE = {name: f"the plan ran but {name} is not done" for name in tasks_mod.TASKS}


def run(w: World, ops, state: State | None = None) -> tuple:
    """Apply parsed (op, arg) steps. Returns (state, k, Fail) with Fail None on success."""
    s = w.initial if state is None else state
    for k, (op, arg) in enumerate(ops):
        try:
            s = PRIMITIVES[op](w, s, arg)
        except Fail as f:
            return s, k, f
    return s, len(ops), None


def check(w: World, plan, task: str | None = None, targets=(), params=None) -> Verdict:
    """The engine's verdict on a plan; never raises for a bad plan."""
    hit = _TASK_ARGS.get((task, targets, w.n)) if not params and type(targets) is tuple else None
    if hit is not None:  # the common call: a task name, a targets tuple, no parameters
        t, targets, params = hit
    else:
        t = tasks_mod.get(task) if task else None
        if t is not None:
            targets, params = tasks_mod.validate(t, targets, params, w.n)
            if not params and len(_TASK_ARGS) < 100_000:
                _TASK_ARGS[(task, targets, w.n)] = (t, targets, params)
    try:
        toks = plan if type(plan) is list else split(plan)  # read only: no copy needed
        if len(toks) == 1 and toks[0] == INVALID:
            return _judge_invalid(w, t, targets, params)
        if not toks:
            raise ParseError("the plan is empty; write INVALID for an impossible instruction")
        if len(toks) > PLAN_MAX:
            raise ParseError(f"the plan has {len(toks)} tokens; at most {PLAN_MAX} are read")
        vocab = _VOCAB.get(w.n) or _vocab(w.n)
        try:
            known = vocab.issuperset(toks)  # every token valid here: nothing to report
        except TypeError:  # an unhashable "token"
            known = False
        if not known:
            parse_tokens(toks, w.n)  # raises, naming the first bad token
    except ParseError as e:
        return _new(Verdict, (False, False, "parse", e.position if e.position >= 0 else None,
                         e.token or None, str(e), None))
    s, k, fail = _walk(w, toks)
    if fail is not None:
        return _new(Verdict, (False, False, fail.code, k, toks[k], fail, s))
    if t is None:
        return _new(Verdict, (True, True, None, None, None, "ran without error", s))
    if t.done(w, s, targets, params):
        return _new(Verdict, (True, True, None, None, None, "done", s))
    return _new(Verdict, (False, False, None, None, None, _NOT_DONE[t.name], s))


_TASK_ARGS: dict = {}  # (task, targets, n) -> (Task, targets, params) once validated without params
TRIE_LIMIT = 200_000  # memoised steps per world
_VOCAB: dict = {}  # n -> frozenset of every valid token of an n-object scene (INVALID aside)


_OPS: dict = {}  # every token of those vocabularies -> (op, arg)


def _vocab(n: int) -> frozenset:
    toks = vocabulary(n)[:-1]
    _OPS.update((tok, parse_token(tok, 0, n)) for tok in toks)
    _VOCAB[n] = frozenset(toks)
    return _VOCAB[n]


def _walk(w: World, toks) -> tuple:
    """run() through the world's prefix trie: plans sharing a prefix share its steps.

    ``toks`` are valid tokens of the scene (so _OPS knows them). Each trie entry is (state after the
    step, children, Fail or None); every primitive is a pure function of
    (world, state, argument), so a memoised step is exactly the step recomputed.
    """
    node, s = w.trie, w.initial
    for k, tok in enumerate(toks):
        e = node.get(tok)
        if e is None:
            op, arg = _OPS[tok]
            try:
                e = (PRIMITIVES[op](w, s, arg), {}, None)
            except Fail as f:
                f.__traceback__ = None  # a kept traceback holds frames: a reference cycle per failure
                e = (s, None, f)
            if w.trie_size < TRIE_LIMIT:
                node[tok] = e
                w.trie_size += 1
        if e[2] is not None:
            return s, k, e[2]
        s, node = e[0], e[1]
    return s, len(toks), None


_PARSED: dict = {}
_INDEXED = ("move_to", "avoid")


def parse_tokens(toks, n: int) -> list:
    """Parse tokens for an n-object scene; token forms are memoised, ranges checked each time.

    The memo maps a token to (op, arg, objects it needs): the third entry is
    the object index plus one for indexed tokens, so one comparison checks it.
    """
    out = []
    get = _PARSED.get
    for k, tok in enumerate(toks):
        try:
            hit = get(tok)
        except TypeError:  # an unhashable "token": let the parser name it
            hit = None
        if hit is None or hit[2] > n:
            op, arg = parse_token(tok, k, n)
            hit = (op, arg, arg + 1 if op in _INDEXED else 0)
            if len(_PARSED) < 100_000:
                _PARSED[tok] = hit
        out.append(hit)
    return out


def _judge_invalid(w: World, t, targets, params) -> Verdict:
    if t is None:
        return Verdict(False, False, None, None, None, "INVALID with no task to judge", None)
    from .planner import solve
    impossible = solve(w, t.name, targets, params).plan is None
    msg = "the task is impossible here" if impossible else "the task is possible; INVALID is wrong"
    return Verdict(impossible, False, None, None, None, msg, w.initial)


__all__ = ["Verdict", "check", "run", "parse_tokens"]
