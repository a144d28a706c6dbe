"""The engine's memos hold no reference cycles: a World and everything it
memoised (trie states, failures, lowering checks) is freed by reference
counting alone, so the cyclic garbage collector has nothing to scan for."""
import gc
import random
import weakref

from scenes import random_scene

from engine import checker, planner, scene, tasks, tokens
from engine.world import World


def _exercise(w, rng):
    vocab = tokens.vocabulary(w.n)[:-1]
    for _ in range(300):
        checker.check(w, [rng.choice(vocab) for _ in range(rng.randint(1, 8))])
    for t in list(tasks.TASKS.values())[:8]:
        tg = tuple(rng.sample(range(w.n), t.arity))
        p = {"direction": "left"} if t.params else {}
        r = planner.solve(w, t.name, tg, p)
        checker.check(w, planner.tokens_for(r), t.name, tg, p)


def test_world_is_freed_without_the_cycle_collector():
    rng = random.Random(3)
    gc.collect()
    gc.disable()
    try:
        refs = []
        for k in range(6):
            w = World(scene.from_record(random_scene(rng, tight=k % 2 == 0)))
            _exercise(w, rng)
            assert w.trie_size > 0
            refs.append(weakref.ref(w))
            del w
        assert all(r() is None for r in refs)
        assert gc.collect() == 0
    finally:
        gc.enable()


def test_failing_verdict_keeps_no_traceback():
    w = World(scene.from_record(random_scene(random.Random(1))))
    for _ in range(2):  # computed, then memoised
        v = checker.check(w, ["move::down"])
        assert v.error == "no_object" and v.detail.__traceback__ is None
