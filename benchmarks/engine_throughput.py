"""Engine throughput: plans checked per second, and shortest plans found per second.

Workload: random 3-6-object scenes (half of them packed so that avoid
matters), every task with random targets; the planner's ground-truth plans
plus mutated copies (a token deleted, two swapped, one replaced). Checking
runs on freshly built worlds (cold caches, construction timed), with the
cyclic GC on: that is the headline ``plans_per_s``, the best of ``passes``
passes (the machine is shared; the best pass is the one its neighbours slowed
least), and ``plans_per_s_median`` the median pass; ``plans_per_s_cpu_time``
divides by the best pass's CPU time instead (the time it waited for a core
left out). ``plans_per_s_gc_frozen``
is the same after ``gc.freeze()`` (as ``v2a evaluate`` does once its data is
loaded), and ``plans_per_s_repeat_memoised`` re-checks the same plans on the
same worlds, so it measures the prefix-trie memo, not the rules. The baseline
is a bare frozenset replay of the same plans (one set update per token), run
right after each pass: ``ratio_vs_frozenset_replay`` is best against best,
``ratio_median_of_passes`` the median of each pass's own ratio. Prints one
JSON line. Targets: >= 100,000 plans/s checked, >= 500 shortest plans/s.
"""
from __future__ import annotations

import gc
import json
import random
import statistics
import sys
import time
from pathlib import Path

sys.path[:0] = [str(Path(__file__).resolve().parents[1]), str(Path(__file__).resolve().parents[1] / "tests")]

from scenes import random_scene

from engine import checker, planner, scene, tasks, tokens
from engine.world import World


def mutate(rng, plan, vocab):
    p = list(plan)
    kind = rng.randrange(3)
    k = rng.randrange(len(p))
    if kind == 0 and len(p) > 1:
        del p[k]
    elif kind == 1 and len(p) > 1:
        j = rng.randrange(len(p))
        p[k], p[j] = p[j], p[k]
    else:
        p[k] = rng.choice(vocab)
    return p


def workload(n_scenes: int, seed: int):
    rng = random.Random(seed)
    recs = [random_scene(rng, tight=k % 2 == 0) for k in range(n_scenes)]
    jobs = []
    for rec in recs:
        n = len(rec["objects"])
        for t in tasks.TASKS.values():
            tg = tuple(rng.sample(range(n), t.arity))
            p = {"direction": rng.choice(tokens.DIRS)} if t.params else {}
            jobs.append((rec, t.name, tg, p))
    return rng, recs, jobs


def time_planner(jobs):
    t0 = time.perf_counter()
    out, valid_t, n_valid, world, last = [], 0.0, 0, None, None
    for rec, name, tg, p in jobs:
        if rec is not last:
            world, last = World(scene.from_record(rec)), rec
        a = time.perf_counter()
        r = planner.solve(world, name, tg, p)
        if r.plan:
            valid_t += time.perf_counter() - a
            n_valid += 1
        out.append(r)
    return out, time.perf_counter() - t0, valid_t, n_valid


def time_checks(by_scene, warm):
    """(plans, steps, wall seconds, CPU seconds of this process) of one pass."""
    steps, n, t0, c0 = 0, 0, time.perf_counter(), time.process_time()
    for rec, plans in by_scene:
        w = warm[id(rec)] if warm else World(scene.from_record(rec))
        for name, tg, p, plan in plans:
            v = checker.check(w, plan, name, tg, p)
            steps += len(plan) if v.step is None else v.step + 1
            n += 1
    return n, steps, time.perf_counter() - t0, time.process_time() - c0


def frozenset_replay(by_scene):
    n, t0 = 0, time.perf_counter()
    for _, plans in by_scene:
        for _, _, _, plan in plans:
            s = frozenset()
            for tok in plan:
                s = (s - {tok}) | {tok}
            n += 1
    return n / (time.perf_counter() - t0)


def main(n_scenes: int = 300, seed: int = 0, passes: int = 3) -> dict:
    rng, recs, jobs = workload(n_scenes, seed)
    results, plan_s, valid_s, n_valid = time_planner(jobs)
    grouped = {}
    for (rec, name, tg, p), r in zip(jobs, results):
        if r.plan:
            vocab = list(tokens.vocabulary(len(rec["objects"]))[:-1])
            plans = [r.plan] + [mutate(rng, r.plan, vocab) for _ in range(9)]
            grouped.setdefault(id(rec), (rec, []))[1].extend((name, tg, p, pl) for pl in plans)
    by_scene = list(grouped.values())
    time_checks(by_scene, None)  # warm the process-wide token and affordance memos once
    cold, cpu, base = [], [], []
    for _ in range(passes):  # interleaved, so a busy moment of the machine hits both
        n, steps, t, c = time_checks(by_scene, None)
        cold.append(t)
        cpu.append(c)
        base.append(frozenset_replay(by_scene))
    gc.collect()
    gc.freeze()  # what v2a evaluate does after loading: long-lived objects leave the GC's scans
    frozen = min(time_checks(by_scene, None)[2] for _ in range(passes))
    gc.unfreeze()
    warm_worlds = {id(rec): World(scene.from_record(rec)) for rec, _ in by_scene}
    time_checks(by_scene, warm_worlds)
    warm = min(time_checks(by_scene, warm_worlds)[2] for _ in range(passes))
    best, med = min(cold), statistics.median(cold)
    out = {"benchmark": "engine_throughput", "scenes": n_scenes, "plans_checked": n, "passes": passes,
           "plans_per_s": round(n / best), "plans_per_s_median": round(n / med),
           "plans_per_s_cpu_time": round(n / min(cpu)),
           "plans_per_s_gc_frozen": round(n / frozen),
           "plans_per_s_repeat_memoised": round(n / warm),
           "us_per_step": round(best / steps * 1e6, 3),
           "plans_per_s_planner": round(len(jobs) / plan_s),
           "plans_per_s_planner_valid_only": round(n_valid / valid_s) if valid_s else None,
           "valid_share": round(n_valid / len(jobs), 3),
           "baseline_frozenset_replay_per_s": round(max(base)),
           "ratio_vs_frozenset_replay": round(n / best / max(base), 3),
           "ratio_median_of_passes": round(statistics.median(n / c / b for c, b in zip(cold, base)), 3),
           "targets": {"plans_per_s": 100000, "plans_per_s_planner": 500}}
    print(json.dumps(out))
    return out


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 300)
