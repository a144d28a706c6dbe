"""A Physics reused for many rollouts (as ``v2a compare`` reuses one per scene and worker) gives
every rollout the result a fresh one gives: nothing of an earlier rollout survives ``reset``."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from v2a_sim.control.twin import vacuum
from v2a_sim.control.twin.physics import new
from v2a_sim.control.verdict.rollout import rollout
from v2a_sim.sim import meshes

CASE = json.loads((Path(__file__).parent / "data" / "reuse_scene.json").read_text())


def _run(ph, q) -> dict:
    return rollout(ph, q["task"], q["targets"], q["params"] or {}, q["gt_plan"])


def test_reset_forgets_the_suction_seal():
    """A rollout that ends with a part on the cup leaves a seal; the reset drops it (the next
    rollout sealing the same part later in its own time took that seal's orientation)."""
    ph = new(CASE["scene"])
    pick = next(q for q in CASE["before"] if q["gt_plan"][-2:] == ["grasp::attach", "move::up"])
    _run(ph, pick)
    assert ph.data in vacuum._SEAL
    ph.reset()
    assert ph.data not in vacuum._SEAL


@pytest.mark.slow
@pytest.mark.skipif(meshes.mode() == "procedural" or meshes.pack_dir() is None,
                    reason="the case's outcome was recorded with the pack's meshes")
def test_a_reused_physics_gives_the_fresh_result():
    """test-0004196 of the paper test split: after four other plans of its scene on the same
    Physics (one ends holding a part on the cup) its final state is the fresh one's to the bit
    (a compare sweep read its lid at 1.26 rad with one worker and 1.25 with two)."""
    fresh = new(CASE["scene"])
    a = _run(fresh, CASE["plan"])
    reused = new(CASE["scene"])
    for q in CASE["before"]:
        _run(reused, q)
    b = _run(reused, CASE["plan"])
    assert a["physical"] == b["physical"]
    assert np.array_equal(fresh.snapshot(), reused.snapshot())


def test_a_worker_reuses_a_scenes_twin_but_never_across_scenes():
    """Two datasets can share scene indices: the per-process twin is keyed by the record, not its index."""
    from control_cases import case

    from v2a_sim.control.twin.physics import reused
    a, b = case("pick_up")[0], case("stack")[0]
    first = reused(a)
    assert reused(json.loads(json.dumps(a))) is first  # the same scene again: the same twin
    other = reused(b)
    assert other is not first and other.n == len(b["objects"])
    assert reused(a, key="k") is not first  # a key names the scene for callers that hash it themselves
