"""Tilted lowerings (v2a_sim/control/poses/tilt.py): an object beside a container whose lid stands open.

Layouts of paper-dataset test instructions (put_in / hide_in): the container is opened first and its
lid stands at its stop, leaning over the hinge side; the glass to put in stands a few cm beside it.
No pointing-down descent at the glass is clear (the 20 x 6 cm hand body meets the lid panel or its
lever at every yaw): the hand leans about its finger axis, grasps, rises (levelling on the way, the
kettle case first 2-4 cm aside), and the glass goes in.  Before tilt.py both failed touched:move:target.
"""
from __future__ import annotations

import json
import os

import pytest

mujoco = pytest.importorskip("mujoco")

from v2a_sim.control.poses import tilt
from v2a_sim.control.twin.physics import new
from v2a_sim.control.verdict.rollout import physical
from v2a_sim.sim import meshes

with open(os.path.join(os.path.dirname(__file__), "data", "tilt_scenes.json")) as fh:
    SCENES = json.load(fh)
CASES = {  # scene, task, targets, plan, the lowering at the glass (its step index)
    # since the lid's stop is 1.70 rad (was 1.85) the pot's open lid leans 2.6 cm less over glass3 and a
    # pointing-down straddle is clear: the plan must still pass, the lean is no longer needed (LEVEL)
    "pot1-glass3": ("put_in", [1, 0], "move::0 avoid::1 move::down open move::up move::1 avoid::0 move::down "
                    "grasp::hard move::up move::0 release", 7),
    "kettle1-glass4": ("hide_in", [4, 2], "move::2 avoid::3 avoid::4 move::down open move::up move::4 avoid::2 "
                       "move::down grasp::soft move::up move::2 avoid::3 move::down release close", 8),
    # a mug: the off-axis straddle beside its handle, leaning
    "pot1-mug1": ("hide_in", [1, 2], "move::2 avoid::1 move::down open move::up move::1 avoid::2 move::down "
                  "grasp::soft move::up move::2 move::down release close", 7),
}
LEVEL = {"pot1-glass3"}  # layouts whose lowering may be pointing down


@pytest.mark.skipif(meshes.pack_dir() is None or os.environ.get("V2A_MESHES") == "procedural",
                    reason="the layouts are the dataset's, on the pack meshes")
@pytest.mark.parametrize("name", sorted(CASES))
def test_leaning_grasp_beside_an_open_lid(name):
    task, targets, plan, k = CASES[name]
    ph = new(SCENES[name])
    v, steps, _ = physical(ph, plan, task, targets, {})
    assert v.success, (v, steps[-1])
    lowering = steps[k]
    assert lowering["token"] == "move::down", lowering
    if name not in LEVEL:
        assert abs(lowering.get("tilt", 0.0)) >= min(tilt.TILTS) - 1e-9, lowering


def test_knots_level_the_hand():
    import numpy as np
    poses = tilt.knot_poses([((0.5, 0.0, 0.05), 0.3, 0.4), ((0.5, 0.0, 0.15), 0.3, 0.4), ((0.5, 0.0, 0.30), 0.3, 0.0)])
    assert np.allclose(poses[-1][1], tilt.mat(0.3, 0.0)) and np.allclose(poses[0][1], tilt.mat(0.3, 0.4))
    assert np.allclose(poses[-1][0], (0.5, 0.0, 0.30))


@pytest.mark.skipif(meshes.pack_dir() is None or os.environ.get("V2A_MESHES") == "procedural",
                    reason="the layouts are the dataset's, on the pack meshes")
def test_leaning_descent_follows_its_checked_waypoints(monkeypatch):
    """The leaning hand goes down through the very points its kinematic check passed (lines of 4-10 cm
    steps swung the wrist 0.7 rad between IK waypoints the check never saw, and the pads met a kettle's
    lever the checked poses cleared by 1.7 cm)."""
    import numpy as np
    from v2a_sim.control.motion import rig as rig_mod
    task, targets, plan, k = CASES["kettle1-glass4"]
    checked, gone = [], []
    clear, go = tilt.descent_clear, rig_mod.Rig.go

    def spy_clear(rig, j, avoid, path, n_high, yaw, *a, mat=None, **kw):
        ok = clear(rig, j, avoid, path, n_high, yaw, *a, mat=mat, **kw)
        if ok and mat is not None:
            checked.append([np.asarray(p, float) for p in path])
        return ok

    def spy_go(self, pos, *a, **kw):
        gone.append(np.asarray(pos, float))
        return go(self, pos, *a, **kw)
    ph = new(SCENES["kettle1-glass4"])
    monkeypatch.setattr(tilt, "descent_clear", spy_clear)  # the leaning checks
    monkeypatch.setattr(rig_mod.Rig, "go", spy_go)
    v, steps, _ = physical(ph, " ".join(plan.split()[:k + 1]), task, targets, {})
    assert v.error is None and abs(steps[k].get("tilt", 0.0)) > 0, steps[k]
    path = checked[-1]
    tail = gone[-len(path):]
    assert len(tail) == len(path) and all(np.allclose(a, b, atol=1e-9) for a, b in zip(tail, path))
