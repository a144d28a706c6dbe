"""Fixed physical test cases: for each of the 22 tasks, a seeded scene where it is valid.

Scenes come from tests/scenes.py (seeded, pure Python); the first seed (from
a per-task start) whose scene has a valid instance of the task is used, with
the planner's ground-truth plan.  ``corrupt`` makes the deterministic
corrupted variants of a plan (one token deleted, or two neighbours swapped).
"""
from __future__ import annotations

import copy
import json
import os
import random
from functools import cache

from engine import checker, planner, tasks
from engine.scene import from_record
from engine.world import World

import scenes

PREFER = {"push_dir": "front", "pick_up_move_dir": "front"}
# Per-task first seed of the conformance scenes: the first of the seeds 0, 100, 200, ... whose
# ground-truth plan the physical twin completes (found by a sweep, kept fixed here).  Where the
# first seeds failed, the reason is noted; ``v2a compare`` measures the unselected rate.
SEED0 = {
    "turn_on": 500,  # 0..400: the blender's button sits under its own body (button_blocked)
    "check_moving_parts": 100,  # 0: a fork swings off the point-pull suction cup (slip)
    "pick_up_move_dir": 100,  # 0: a pot, wider than the 8 cm gripper (no_grip)
    "put_in": 300,  # 0, 100: lidded containers (open unsupported); 200: the part came to rest outside
    "rotate_put_in": 100,  # 0: a lidded container (open unsupported)
    "hide_in": 500,  # 0: lowering the mug into the food box touches its avoided neighbour (a pot),
    # and the pack food box's hulls are closed on top; 100-400: kettles and food boxes near the base
}
# Tasks whose ground truth the physical twin cannot do yet (none since open/close exist, lids.py).
UNSUPPORTED: set = set()


def _targets(t, n):
    if t.arity == 1:
        return [(i,) for i in range(n)]
    return [(i, j) for i in range(n) for j in range(n) if i != j]


@cache
def case(task: str, seed0: int | None = None) -> tuple:
    """(scene record, targets, params, plan) of a valid instance of ``task``."""
    t = tasks.get(task)
    seed0 = SEED0.get(task, 0) if seed0 is None else seed0
    for seed in range(seed0, seed0 + 2000):
        rng = random.Random(seed * 7919 + t.id)
        rec = scenes.random_scene(rng, rng.randint(3, 5))
        w = World(from_record(rec))
        p = {"direction": PREFER.get(task, "left")} if t.params else {}
        for tg in _targets(t, w.n):
            r = planner.solve(w, task, tg, p)
            if r.plan:
                return rec, tg, p, tuple(r.plan)
    raise RuntimeError(f"no valid case for {task}")


def corruptions(rec, task, targets, params, plan) -> list:
    """Corrupted plans (deletions, adjacent swaps) that the engine judges failing."""
    w = World(from_record(rec))
    out = []
    cands = [plan[:k] + plan[k + 1:] for k in range(len(plan))]
    cands += [plan[:k] + (plan[k + 1], plan[k]) + plan[k + 2:] for k in range(len(plan) - 1) if plan[k] != plan[k + 1]]
    for c in cands:
        if c and not checker.check(w, list(c), task, targets, params).success:
            out.append(c)
    return out


@cache
def _records() -> dict:
    with open(os.path.join(os.path.dirname(__file__), "data", "control_scenes.json")) as fh:
        return json.load(fh)


def recorded_scene(name: str):
    """A scene record the control tests replay (``tests/data/control_scenes.json``, keyed
    ``test_module.NAME``), a fresh copy each call."""
    return copy.deepcopy(_records()[name])

