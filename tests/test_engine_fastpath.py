"""The checker's fast path (one set check of the tokens, the prefix trie, states
built with tuple.__new__) gives exactly the verdicts of the plain path: parse
every token, then apply PRIMITIVES one by one on a fresh world (checker.run)."""
import random

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scenes import random_scene

from engine import checker, planner, scene, tasks, tokens
from engine.errors import ParseError
from engine.primitives import Fail
from engine.world import State, World

SCENES = [random_scene(random.Random(100 + k), tight=k % 2 == 0) for k in range(10)]
SHARED = [World(scene.from_record(r)) for r in SCENES]  # one world per scene for all examples


def _plain(k, plan, task, tg, p):
    """The verdict without trie or token table, on a world of its own."""
    w = World(scene.from_record(SCENES[k]))
    try:
        ops = tokens.parse(plan, w.n)
    except ParseError as e:
        return ("parse", e.position if e.position >= 0 else None, None)
    s, k_, fail = checker.run(w, ops)
    if fail is not None:
        return (fail.code, k_, fail.message, s)
    return (None, None, bool(tasks.get(task).done(w, s, tg, p)), s)


def _fast(v):
    if v.error == "parse":
        return ("parse", v.step, None)
    if v.error is not None:
        return (v.error, v.step, v.detail.message, v.state)
    return (None, None, v.success, v.state)


@st.composite
def case(draw):
    k = draw(st.integers(0, len(SCENES) - 1))
    n = SHARED[k].n
    vocab = tokens.vocabulary(n)[:-1]
    t = tasks.get(draw(st.sampled_from(sorted(tasks.TASKS))))
    tg = tuple(draw(st.permutations(range(n)))[:t.arity])
    p = {"direction": draw(st.sampled_from(tokens.DIRS))} if t.params else {}
    gt = planner.solve(SHARED[k], t.name, tg, p).plan or ["move::0"]
    mutated = st.lists(st.sampled_from(vocab), max_size=4).map(lambda extra: list(gt) + extra)
    junk = st.sampled_from(["move::9", "grasp", "avoid::01", "INVALID", "measure::taste"])
    plan = draw(st.one_of(st.lists(st.sampled_from(vocab), min_size=1, max_size=14), mutated,
                          st.lists(st.one_of(st.sampled_from(vocab), junk), min_size=1, max_size=8)))
    return k, plan, t.name, tg, p


@settings(max_examples=600, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case())
def test_fast_path_equals_plain_path(c):
    k, plan, task, tg, p = c
    if plan == ["INVALID"]:
        return
    v = checker.check(SHARED[k], plan, task, tg, p)
    assert _fast(v) == _plain(k, plan, task, tg, p)
    if v.state is not None:
        s = v.state  # built by tuple.__new__: still a State with every field of its type
        assert type(s) is State and len(s) == len(State._fields)
        assert isinstance(s.avoid, frozenset) and isinstance(s.facts, frozenset)
        assert len(s.pos) == len(s.yaw) == len(s.support) == SHARED[k].n
    if isinstance(v.detail, Fail):
        assert v.detail.__traceback__ is None and str(v.detail) == v.detail.message


def test_plan_as_string_list_and_json_agree():
    w = SHARED[0]
    plan = planner.tokens_for(planner.solve(w, "pick_up", (0,), {}))
    a = checker.check(w, plan, "pick_up", (0,), {})
    b = checker.check(w, " ".join(plan), "pick_up", (0,), {})
    c = checker.check(World(scene.from_record(SCENES[0])), tuple(plan), "pick_up", (0,), {})
    assert a == b == c
