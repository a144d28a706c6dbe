"""Run a plan through the engine and return a typed verdict."""
from __future__ import annotations

from typing import NamedTuple

from . import tasks as tasks_mod
from .errors import ParseError
from .primitives import PRIMITIVES, Fail
from .tokens import INVALID, parse_token, split
from .world import State, World


class Verdict(NamedTuple):
    success: bool  # ran without error and (with a task) the task is done
    done: bool  # the task's goal holds in the final state
    error: str | None  # None, "parse", or a primitive's failure code
    step: int | None  # 0-based index of the failing token
    token: str | None
    message: str
    state: State | None  # final state (the state before the failing step on error)

    def as_dict(self) -> dict:
        return {"success": self.success, "done": self.done, "error": self.error,
                "step": self.step, "token": self.token, "message": self.message}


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
    t = tasks_mod.get(task) if task else None
    if t is not None:
        targets, params = tasks_mod.validate(t, targets, params, w.n)
    try:
        toks = split(plan)
        if toks == [INVALID]:
            return _judge_invalid(w, t, targets, params)
        if not toks:
            raise ParseError("the plan is empty; write INVALID for an impossible instruction")
        ops = parse_tokens(toks, w.n)
    except ParseError as e:
        return Verdict(False, False, "parse", e.position if e.position >= 0 else None,
                       e.token or None, str(e), None)
    s, k, fail = run(w, ops)
    if fail is not None:
        return Verdict(False, False, fail.code, k, toks[k], f"step {k} ({toks[k]}): {fail.message}", s)
    if t is None:
        return Verdict(True, True, None, None, None, "ran without error", s)
    done = bool(t.done(w, s, targets, params))
    return Verdict(done, done, None, None, None, "done" if done else f"the plan ran but {t.name} is not done", s)


_PARSED: dict = {}


def parse_tokens(toks, n: int) -> tuple:
    """Parse tokens for an n-object scene, memoised per (token, n)."""
    out = []
    for k, tok in enumerate(toks):
        hit = _PARSED.get((tok, n)) if isinstance(tok, str) else None
        if hit is None:
            hit = parse_token(tok, k, n)
            if len(_PARSED) < 100_000:
                _PARSED[(tok, n)] = hit
        out.append(hit)
    return tuple(out)


def _judge_invalid(w: World, t, targets, params) -> Verdict:
    if t is None:
        return Verdict(False, False, None, None, None, "INVALID with no task to judge", None)
    from .planner import solve
    impossible = solve(w, t.name, targets, params).plan is None
    msg = "the task is impossible here" if impossible else "the task is possible; INVALID is wrong"
    return Verdict(impossible, False, None, None, None, msg, w.initial)


__all__ = ["Verdict", "check", "run", "parse_tokens"]
