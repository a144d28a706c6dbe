"""Property tests: on random scenes and random plans the checker never raises,
its verdicts are deterministic, and its state invariants hold."""
import random

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scenes import random_scene

from engine import checker, planner, scene, tasks, tokens
from engine.world import NONE, World

SCENES = [random_scene(random.Random(k), tight=k % 2 == 0) for k in range(12)]
WORLDS = [World(scene.from_record(r)) for r in SCENES]
SETTINGS = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def scene_and_plan(draw):
    k = draw(st.integers(0, len(WORLDS) - 1))
    vocab = tokens.vocabulary(WORLDS[k].n)
    junk = st.sampled_from(["move::9", "grasp", "", "move::-1", "INVALID", "measure::taste"])
    tok = st.one_of(st.sampled_from(vocab), junk) if draw(st.booleans()) else st.sampled_from(vocab[:-1])
    return k, draw(st.lists(tok, min_size=0, max_size=16))


def _task_args(k, rnd):
    t = tasks.get(rnd.choice(sorted(tasks.TASKS)))
    tg = tuple(rnd.sample(range(WORLDS[k].n), t.arity))
    return t.name, tg, ({"direction": "left"} if t.params else {})


@SETTINGS
@given(scene_and_plan(), st.integers(0, 10**6))
def test_checker_never_raises_and_is_deterministic(case, seed):
    k, plan = case
    name, tg, p = _task_args(k, random.Random(seed))
    v1 = checker.check(WORLDS[k], plan, name, tg, p)
    v2 = checker.check(World(scene.from_record(SCENES[k])), list(plan), name, tg, p)
    assert v1 == v2
    assert isinstance(v1.success, bool)
    assert (v1.error is None) == (v1.step is None) or v1.error == "parse"
    if v1.error is not None:
        assert not v1.success


@SETTINGS
@given(scene_and_plan())
def test_state_invariants_after_any_executable_prefix(case):
    k, plan = case
    w = WORLDS[k]
    v = checker.check(w, [t for t in plan if t in tokens.vocabulary(w.n)[:-1]] or ["move::0"])
    s = v.state
    if s is None:
        return
    assert (s.held == NONE) == (s.grip == "")
    if s.held != NONE:
        assert s.support[s.held] == -1 and w.aff[s.held].grip == s.grip
    for i, j in enumerate(s.support):
        assert j != i
        if j >= 0:
            assert ("inside", i, j) in s.facts or ("on_top", i, j) in s.facts
    for i in range(w.n):
        if i != s.held and s.support[i] < 0 and ("shattered", i) not in s.facts:
            assert w.in_reach(s.pos[i])


@settings(max_examples=60, deadline=None)
@given(st.integers(0, len(WORLDS) - 1), st.integers(0, 10**6))
def test_planner_plans_always_pass_the_checker(k, seed):
    name, tg, p = _task_args(k, random.Random(seed))
    r = planner.solve(WORLDS[k], name, tg, p)
    assert checker.check(WORLDS[k], planner.tokens_for(r), name, tg, p).success
