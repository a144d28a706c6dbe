"""An independent, unpruned shortest-plan search used to test the planner.

It expands every token of the scene's vocabulary (no relevant-action cuts,
no canonical avoid order) and merges states only when they differ in
measurements the task does not ask for, which no precondition reads.
"""
from __future__ import annotations

from engine import tokens
from engine.primitives import PRIMITIVES, Fail
from engine.tasks import get


def _key(s, keep: str):
    facts = frozenset(f for f in s.facts if f[0] != "measured" or f[1] == keep)
    return s._replace(facts=facts)


def shortest_length(w, task: str, targets, params, max_depth: int, max_states: int = 400_000):
    """Length of the shortest successful plan up to max_depth, or None; raises when too big."""
    t = get(task)
    ops = [tokens.parse_token(tok, 0, w.n) for tok in tokens.vocabulary(w.n)[:-1]]
    layer = [w.initial]
    seen = {_key(w.initial, t.measure)}
    if t.done(w, w.initial, targets, params):
        return 0
    for depth in range(1, max_depth + 1):
        nxt = []
        for s in layer:
            for op, arg in ops:
                try:
                    s2 = PRIMITIVES[op](w, s, arg)
                except Fail:
                    continue
                k = _key(s2, t.measure)
                if k in seen:
                    continue
                if t.done(w, s2, targets, params):
                    return depth
                seen.add(k)
                nxt.append(s2)
        if len(seen) > max_states:
            raise RuntimeError(f"oracle search too large at depth {depth}")
        layer = nxt
    return None
