"""The dm_env form of the environment: dm_env's own conformance tests, and the same episodes as Gymnasium's."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("dm_env")
pytest.importorskip("mujoco")
pytest.importorskip("tree")  # dm_env.test_utils needs dm-tree

from absl.testing import absltest
from dm_env import StepType, test_utils

from control_cases import case

pytestmark = pytest.mark.render


def _items(task="pick_up"):
    rec, tg, p, plan = case(task)
    return [(rec, {"id": "d0", "task": task, "targets": list(tg), "params": p, "valid": True,
                   "gt_plan": list(plan), "instruction": f"please do {task.replace('_', ' ')}!"})]


class V2ADmEnvConformance(test_utils.EnvironmentTestMixin, absltest.TestCase):
    def make_object_under_test(self):
        from v2a_sim.dm_env import V2ADmEnv
        return V2ADmEnv(items=_items(), width=64, height=48, seed=0)

    def make_action_sequence(self):
        plan = _items()[0][1]["gt_plan"]
        tokens = self.environment.tokens
        for _ in range(2):  # two whole episodes: LAST, then FIRST again
            yield from (np.int64(tokens.index(t)) for t in plan)


def test_ground_truth_episode_matches_the_gymnasium_form():
    from v2a_sim.dm_env import V2ADmEnv
    from v2a_sim.envs import V2AEnv
    items = _items()
    plan = items[0][1]["gt_plan"]
    dm, gym = V2ADmEnv(items=items, width=64, height=48, seed=0), V2AEnv(items=items, width=64, height=48)
    ts = dm.reset()
    obs, _ = gym.reset(seed=0)
    assert ts.first() and ts.reward is None and str(ts.observation["instruction"]) == "please do pick up!"
    np.testing.assert_array_equal(ts.observation["rgb"], obs["rgb"])
    for k, tok in enumerate(plan):
        ts = dm.step(tok)  # a token string is an action too
        obs, reward, term, _, info = gym.step(gym.tokens.index(tok))
        assert ts.reward == reward and dm.info["physical"] == info["physical"]
        np.testing.assert_array_equal(ts.observation["rgb"], obs["rgb"])
        assert ts.step_type == (StepType.LAST if k == len(plan) - 1 else StepType.MID)
    assert ts.reward == 1.0 and ts.discount == 0.0 and dm.info["symbolic"]["done"]
    assert dm.step(0).first()  # after LAST: the next episode
    dm.close()
    gym.close()


def test_physics_is_dm_control_over_the_live_twin():
    from v2a_sim.dm_env import V2ADmEnv
    from v2a_sim.sim import arm
    env = V2ADmEnv(items=_items(), width=64, height=48, seed=0)
    with pytest.raises(RuntimeError):
        _ = env.physics  # no episode yet
    env.reset()
    data = env._env._ph.data
    before = data.sensordata.copy()
    q = env.physics.named.data.qpos[list(arm.JOINTS)]
    np.testing.assert_array_equal(q, data.qpos[:7])
    np.testing.assert_array_equal(data.sensordata, before)  # building it left the state as it was
    env.step("move::0")
    np.testing.assert_array_equal(env.physics.named.data.qpos[list(arm.JOINTS)], data.qpos[:7])
    env.close()


def test_truncation_keeps_the_discount():
    from v2a_sim.dm_env import V2ADmEnv
    env = V2ADmEnv(items=_items(), width=64, height=48, max_steps=1, seed=0)
    env.reset()
    ts = env.step("move::0")
    assert ts.last() and ts.discount == 1.0 and ts.reward == 0.0
    env.close()
