"""V2AEnv draws invalid instructions too: INVALID at the first step is right, anything else ends it."""
from __future__ import annotations

import pytest

from control_cases import case

pytest.importorskip("gymnasium")
pytest.importorskip("mujoco")


def _items():
    rec, tg, p, plan = case("pick_up")
    q = {"task": "pick_up", "targets": list(tg), "params": p, "instruction": "pick it up"}
    return [(rec, {**q, "id": "ok", "valid": True, "gt_plan": list(plan)}),
            (rec, {**q, "id": "no", "valid": False, "gt_plan": ["INVALID"]})]


def _reset_to(env, want: str):
    for seed in range(50):
        obs, info = env.reset(seed=seed)
        if info["id"] == want:
            return obs, info
    raise AssertionError(f"no seed drew {want}")


@pytest.mark.render
def test_invalid_instruction_rewards_a_first_step_refusal_only():
    from v2a_sim.envs import V2AEnv
    env = V2AEnv(items=_items(), width=64, height=48)
    _, info = _reset_to(env, "no")
    assert info["valid"] is False
    _, reward, term, trunc, info = env.step(env.tokens.index("INVALID"))
    assert reward == 1.0 and term and not trunc and info["physical"]["done"]
    _reset_to(env, "no")
    _, reward, term, _, info = env.step(env.tokens.index("move::0"))
    assert reward == 0.0 and term and info["physical"]["error"] == "should_refuse"
    _, info = _reset_to(env, "ok")
    assert info["valid"] is True
    _, reward, term, _, info = env.step(env.tokens.index("INVALID"))
    assert reward == 0.0 and term  # refusing a valid instruction is wrong
    env.close()


def test_invalid_false_draws_valid_instructions_only():
    from v2a_sim.envs import V2AEnv
    env = V2AEnv(items=_items(), invalid=False)
    assert [q["id"] for _, q in env.items] == ["ok"]
