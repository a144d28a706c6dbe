"""An independent, unpruned shortest-plan search used to test the planner.

It expands every token of the scene's vocabulary (no relevant-action cuts,
no canonical avoid order) and merges states only when they differ in facts
that no precondition reads and the task's goal does not read either (a
bisimulation, so no plan length is lost).
"""
from __future__ import annotations

from engine import tokens
from engine.primitives import PRIMITIVES, Fail
from engine.tasks import get


# facts some precondition reads (restated here, independently of the planner)
READ = {"open", "filled", "shattered", "inside", "on_top"}
# facts each task's goal reads beyond READ
GOAL = {"turn_on": {"on"}, "boil": {"on"}, "empty": {"flipped"}, "check_other_side": {"flipped"},
        "check_moving_parts": {"shaken"}, "flip_shake_over": {"flipped", "shaken"},
        "rotate_put_in": {"rotated"}, "push_dir": {"pushed", "lifted"},
        "push_towards": {"pushed", "lifted"}}


def _key(s, task: str, measure: str):
    kinds = READ | GOAL.get(task, set())
    facts = frozenset(f for f in s.facts if f[0] in kinds or (f[0] == "measured" and f[1] == measure))
    return s._replace(facts=facts)


def shortest_length(w, task: str, targets, params, max_depth: int, max_states: int = 400_000):
    """Length of the shortest successful plan up to max_depth, or None; raises when too big."""
    t = get(task)
    ops = [tokens.parse_token(tok, 0, w.n) for tok in tokens.vocabulary(w.n)[:-1]]
    layer = [w.initial]
    seen = {_key(w.initial, task, t.measure)}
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
                k = _key(s2, task, t.measure)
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
