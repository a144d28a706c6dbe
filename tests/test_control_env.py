"""The Gymnasium environment: checker, a ground-truth episode, verdicts in info."""
from __future__ import annotations

import pytest

from control_cases import case

pytest.importorskip("gymnasium")
pytest.importorskip("mujoco")


def _items(*tasks):
    out = []
    for k, t in enumerate(tasks):
        rec, tg, p, plan = case(t)
        out.append((rec, {"id": f"e{k}", "task": t, "targets": list(tg), "params": p, "valid": True,
                          "gt_plan": list(plan), "instruction": f"please do {t.replace('_', ' ')}!"}))
    return out


@pytest.mark.render
def test_env_passes_gymnasium_checker():
    from gymnasium.utils.env_checker import check_env
    from v2a_sim.envs import V2AEnv
    env = V2AEnv(items=_items("pick_up", "fill"), width=96, height=64)
    check_env(env, skip_render_check=True)
    env.close()


@pytest.mark.render
def test_env_ground_truth_episode_is_rewarded_and_carries_both_verdicts():
    from v2a_sim.envs import V2AEnv
    items = _items("pick_up")
    env = V2AEnv(items=items, width=96, height=64)
    obs, info = env.reset(seed=0)
    assert obs["rgb"].shape == (64, 96, 3) and obs["instruction"] == "please do pick up!"
    plan = items[0][1]["gt_plan"]
    for k, tok in enumerate(plan):
        obs, reward, term, trunc, info = env.step(env.tokens.index(tok))
        assert info["symbolic"]["ok"] and info["physical"]["ok"], info
        assert term == (k == len(plan) - 1) and not trunc
    assert reward == 1.0 and info["physical"]["done"] and info["symbolic"]["done"]
    env.reset(seed=0)
    obs, reward, term, trunc, info = env.step(env.tokens.index("grasp::hard"))  # arm up: fails both ways
    assert term and reward == 0.0 and not info["physical"]["ok"] and not info["symbolic"]["ok"]
    env.close()


def test_env_needs_data():
    from engine.errors import V2AError
    from v2a_sim.envs import V2AEnv
    with pytest.raises(V2AError):
        V2AEnv()
