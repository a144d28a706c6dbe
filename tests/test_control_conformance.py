"""Conformance: the ground-truth plan of each of the 22 tasks, executed physically in fixed scenes.

Each task's scene is ``control_cases.case(task)``; its plan must succeed in
the engine and in the simulated state, and every corrupted copy of it (one
token deleted, or two neighbours swapped) that the engine rejects must fail
physically too, except those the engine rejects for a missing ``avoid``
(a deleted or misplaced avoid token): the controller then does not look for
that neighbour, and it is touched only when it stands in the hand's way (a
low tray beside a glass is not); ``v2a compare`` counts those cases.  Tasks in
``control_cases.UNSUPPORTED`` (none now that open/close turn the lid physically) would be strict
expected failures, so a fix shows up.
"""
from __future__ import annotations

import pytest

from control_cases import UNSUPPORTED, case, corruptions

pytest.importorskip("mujoco")

from engine import checker, tasks
from engine.world import World
from v2a_sim.control.twin.physics import new
from v2a_sim.control.verdict.rollout import physical, rollout

ALL = sorted(tasks.TASKS, key=lambda n: tasks.TASKS[n].id)


def _mark(t):
    if t in UNSUPPORTED:
        return pytest.param(t, marks=pytest.mark.xfail(strict=True, reason="open/close unsupported physically"))
    return t


@pytest.mark.slow
@pytest.mark.parametrize("task", [_mark(t) for t in ALL])
def test_ground_truth_succeeds_and_corruptions_fail(task):
    rec, tg, p, plan = case(task)
    ph = new(rec)
    out = rollout(ph, task, tg, p, list(plan))
    assert out["symbolic"]["success"]
    assert out["physical"]["success"], out["physical"]
    w = World(ph.scene)
    for bad in corruptions(rec, task, tg, p, plan):
        if checker.check(w, list(bad), task, tg, p).error == "not_avoided":
            continue  # fails physically only when the unlisted neighbour is in the hand's way (docs/control.md)
        v, _, _ = physical(ph, list(bad), task, tg, p)
        assert not v.success, (bad, v)


def test_every_task_has_a_case():
    assert len(ALL) == 22
    for t in ALL:
        assert case(t)[3], t
