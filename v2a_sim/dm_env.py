"""The environment in its ``dm_env`` form (DeepMind's interface), beside the Gymnasium one.

``V2ADmEnv`` takes the same arguments as :class:`v2a_sim.envs.V2AEnv` and runs
the same pieces under it (the instruction draw, one plan token per step on the
MuJoCo twin and on the symbolic state, the same reward), so both forms give the
same episodes. What changes is the interface:

- ``reset()`` returns a ``dm_env.TimeStep`` of type FIRST (no reward, no
  discount); ``step(action)`` one of type MID, or LAST when the episode ends:
  discount 0 when it terminated (task done or a primitive failed), 1 when it
  was cut at ``max_steps``. A step after LAST, or on a fresh environment,
  starts the next episode (the dm_env contract).
- The action is an index into :attr:`tokens` (``action_spec()`` is a
  ``DiscreteArray``); a token string such as ``"move::0"`` is accepted too.
- ``observation_spec()``: ``rgb`` (uint8, height x width x 3) and
  ``instruction`` (a string).
- :attr:`info` is the last step's verdicts (symbolic and physical), as the
  Gymnasium form's ``info``; :attr:`physics` is a ``dm_control.mujoco.Physics``
  over the twin's live state (named indexing, ``physics.render``), built on
  first use and shared, never copied.
"""
from __future__ import annotations

import dm_env
import numpy as np
from dm_env import specs


class V2ADmEnv(dm_env.Environment):
    def __init__(self, data=None, split: str = "test", items=None, width: int = 160, height: int = 120,
                 max_steps: int = 24, limit: int | None = None, seed: int | None = None):
        from v2a_sim.envs import V2AEnv
        self._env = V2AEnv(data=data, split=split, items=items, width=width, height=height,
                           max_steps=max_steps, limit=limit)
        self.tokens = self._env.tokens
        self._seed = seed
        self._next_is_first = True
        self._physics = None
        self.info: dict = {}

    def reset(self) -> dm_env.TimeStep:
        obs, info = self._env.reset(seed=self._seed)
        self._seed = None  # seeded once: later episodes continue the same draw
        self._next_is_first, self._physics = False, None
        self.info = info
        return dm_env.restart(self._observation(obs))

    def step(self, action) -> dm_env.TimeStep:
        if self._next_is_first:
            return self.reset()
        index = self.tokens.index(action) if isinstance(action, str) else int(action)
        obs, reward, terminated, truncated, info = self._env.step(index)
        self.info = info
        if terminated or truncated:
            self._next_is_first = True
            end = dm_env.termination if terminated else dm_env.truncation
            return end(float(reward), self._observation(obs))
        return dm_env.transition(float(reward), self._observation(obs))

    def observation_spec(self) -> dict:
        return {"rgb": specs.BoundedArray((self._env.height, self._env.width, 3), np.uint8, 0, 255, name="rgb"),
                "instruction": specs.StringArray((), name="instruction")}

    def action_spec(self) -> specs.DiscreteArray:
        return specs.DiscreteArray(len(self.tokens), dtype=np.int64, name="token")

    def reward_spec(self) -> specs.Array:
        return specs.Array((), np.float64, name="reward")

    @property
    def physics(self):
        """A ``dm_control.mujoco.Physics`` over the current episode's twin (the same MjData, not a copy)."""
        if getattr(self._env, "_ph", None) is None:
            raise RuntimeError("no episode yet: call reset() first")
        if self._physics is None:
            import copy

            import mujoco
            from dm_control.mujoco import Physics
            from dm_control.mujoco.wrapper import MjData
            data = self._env._ph.data  # the twin the Gymnasium form steps
            saved = copy.copy(data)
            self._physics = Physics(MjData(data))
            mujoco.mj_copyData(data, data.model, saved)  # Physics() runs mj_forward: undo it, bit for bit
        return self._physics

    def close(self) -> None:
        self._env.close()

    def _observation(self, obs: dict) -> dict:
        return {"rgb": obs["rgb"], "instruction": np.asarray(obs["instruction"], dtype=object)}
