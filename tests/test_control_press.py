"""press_button beside the robot base: the finger yaw along the body is taken of the two (yaw, yaw + pi)
that the arm reaches pointing down over the button (test scenes 961 and 1022: the nearer one was past
joint 7's range there, and the press was ``unreachable``)."""
from __future__ import annotations

import math

import pytest

pytest.importorskip("mujoco")

from test_control_grasp import scene
from v2a_sim.control.primitives import appliances
from v2a_sim.control.twin.physics import new
from v2a_sim.control.verdict.rollout import rollout

BY_THE_BASE = [("coffee_maker1", 0.4695, -0.1691, 3.3572, "large"), ("blender1", 0.4419, -0.1299, 5.1352, "large")]


@pytest.mark.slow
@pytest.mark.parametrize("placed", BY_THE_BASE, ids=lambda p: p[0])
def test_press_beside_the_base_turns_the_appliance_on(placed, monkeypatch):
    taken = []
    pick = appliances.press_yaw

    def spy(rig, yaw, way):
        taken.append(pick(rig, yaw, way))
        assert all(rig.reaches(p, appliances.ik_mod.down_mat(taken[-1])) for p in way)
        return taken[-1]
    monkeypatch.setattr(appliances, "press_yaw", spy)
    out = rollout(new(scene(placed)), "turn_on", [0], {}, "move::0 move::down press_button")
    assert out["physical"]["success"], out["physical"]
    assert out["symbolic"]["success"] and len(taken) == 1
    step = [s for s in out["steps"] if s["token"] == "press_button"][0]
    assert step["on"] is True and step["travel_mm"] >= 6.0, step


def test_press_yaw_takes_the_other_way_round_only_where_the_nearer_is_out_of_reach():
    import numpy as np
    down = appliances.ik_mod.down_mat

    class R:  # rig.yaw 0.3: of 1.5 and 1.5 - pi the nearer is 1.5
        yaw = 0.3
        ok = ()

        def reaches(self, p, mat):
            return any(np.allclose(mat, down(y)) for y in self.ok)
    r, way = R(), [(0.4, 0.0, 0.2), (0.45, -0.1, 0.2)]
    r.ok = (1.5, 1.5 - math.pi)
    assert appliances.press_yaw(r, 1.5, way) == 1.5
    r.ok = (1.5 - math.pi,)
    assert appliances.press_yaw(r, 1.5, way) == 1.5 - math.pi
    assert appliances.press_yaw(r, 1.5 + math.pi, way) == 1.5 - math.pi  # the same two yaws
    r.ok = ()
    assert appliances.press_yaw(r, 1.5, way) == 1.5  # neither: the nearer, whose failure is reported
