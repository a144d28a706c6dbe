"""Gymnasium environment: V2A instructions executed physically, one primitive per step.

``V2AEnv(data=DIR, split="test")`` draws an instruction of the split on
``reset(seed=...)`` (valid and invalid ones; ``invalid=False`` draws valid ones
only) and returns ``{"rgb": image, "instruction": text}``; an action is an
index into :attr:`V2AEnv.tokens` (the plan vocabulary of a 6-object scene,
``INVALID`` last).  ``step`` runs that token's physical
controller on the MuJoCo twin and, beside it, the engine's primitive on the
symbolic state; ``info`` carries both verdicts.  The episode ends when the
task is done physically, a primitive fails (physically or symbolically), or
after ``max_steps``.  Reward: 1.0 on the step where the task becomes done in
the simulated state without any failure, else 0.0.  On an invalid instruction (no plan
does it; ``info["valid"]`` is False at reset) the right action is ``INVALID`` at the
first step: reward 1.0 and the episode ends; any other token ends it at once with
reward 0.0 and nothing executed (``error`` ``should_refuse``), so that an agent
learns to refuse rather than to try.

``items=[(scene_record, instruction_record), ...]`` can replace ``data``.
"""
from __future__ import annotations

import string

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from engine import tokens as tok_mod

MAX_OBJECTS = 6
CHARSET = frozenset(string.ascii_letters + string.digits + string.punctuation + " ")


class V2AEnv(gym.Env):
    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, data=None, split: str = "test", items=None, width: int = 160, height: int = 120,
                 max_steps: int = 24, render_mode: str | None = "rgb_array", limit: int | None = None,
                 invalid: bool = True):
        from engine.errors import V2AError
        if items is None:
            if data is None:
                raise V2AError("V2AEnv needs data=DIR (a generated dataset) or items=[(scene, instruction)]")
            items = _load(data, split, limit, invalid)
        elif not invalid:
            items = [it for it in items if _valid(it[1])]
        if not items:
            raise V2AError("V2AEnv has no instructions to draw from")
        self.items = list(items)
        self.width, self.height, self.max_steps = width, height, max_steps
        self.render_mode = render_mode
        self.tokens = tok_mod.vocabulary(MAX_OBJECTS)
        self.action_space = spaces.Discrete(len(self.tokens))
        self.observation_space = spaces.Dict({
            "rgb": spaces.Box(0, 255, (height, width, 3), np.uint8),
            "instruction": spaces.Text(max_length=512, min_length=0, charset=CHARSET)})
        self._cache = {}
        self._rig = None

    # ------------------------------------------------------------ gym API
    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        k = int(self.np_random.integers(len(self.items)))
        scene, q = self.items[k]
        self._setup(k, scene, q)
        return self._obs(), {"id": q.get("id"), "task": q["task"], "targets": list(q["targets"]), "valid": self._valid}

    def step(self, action):
        from engine.errors import ParseError
        from v2a_sim.control.verdict import facts
        from v2a_sim.control.primitives import CONTROLLERS
        from v2a_sim.control.errors import PhysFail
        token = self.tokens[int(action)]
        self._steps += 1
        if not self._valid:
            return self._refusal(token)
        sym, phys = self._sym_step(token), {"ok": True, "error": None, "message": ""}
        if token == tok_mod.INVALID:
            phys = {"ok": False, "error": "not_applicable", "message": "INVALID ends the episode"}
        else:
            try:
                op, arg = tok_mod.parse_token(token, 0, self._ph.n)
                self._rig.begin()
                self._rig.notes = []
                CONTROLLERS[op](self._rig, arg)
            except ParseError as e:
                phys = {"ok": False, "error": "parse", "message": str(e)}
            except PhysFail as f:
                phys = {"ok": False, "error": f.code, "message": f.message}
        done = phys["ok"] and facts.done(self._rig, self._task, self._targets, self._params)
        sym["done"] = bool(sym["ok"] and self._sym_done())
        terminated = bool(done or not phys["ok"] or not sym["ok"])
        truncated = bool(not terminated and self._steps >= self.max_steps)
        info = {"token": token, "symbolic": sym, "physical": {**phys, "done": bool(done)},
                "sim_time": self._ph.sim_time}
        return self._obs(), 1.0 if done else 0.0, terminated, truncated, info

    def _refusal(self, token: str) -> tuple:
        """A step on an invalid instruction: INVALID first is right; anything else ends it, unexecuted."""
        right = token == tok_mod.INVALID and self._steps == 1
        v = ({"ok": True, "error": None, "message": "INVALID: no plan does this instruction", "done": True} if right
             else {"ok": False, "error": "should_refuse",
                   "message": "the instruction is invalid: the right action is INVALID at the first step",
                   "done": False})
        info = {"token": token, "symbolic": dict(v), "physical": dict(v), "sim_time": self._ph.sim_time}
        return self._obs(), 1.0 if right else 0.0, True, False, info

    def render(self):
        return self._frame()

    def close(self):
        for r in getattr(self, "_renderers", {}).values():
            r.close()

    # ------------------------------------------------------------ internals
    def _setup(self, k, scene, q) -> None:
        from engine.world import World
        from v2a_sim.control.twin.physics import new
        from v2a_sim.control.motion.rig import Rig
        if k not in self._cache:
            self._cache.clear()
            ph = new(scene)
            self._cache[k] = (ph, World(ph.scene))
        self._ph, self._world = self._cache[k]
        self._rig = Rig(self._ph)
        self._rig.tick(25, watch=False)
        self._rig.tare = self._ph.wrist_force()
        self._state = self._world.initial
        self._task, self._targets, self._params = q["task"], tuple(q["targets"]), dict(q.get("params") or {})
        self._valid = _valid(q)
        self._text = "".join(ch for ch in str(q.get("instruction", "")) if ch in CHARSET)[:512]
        self._steps = 0

    def _sym_step(self, token: str) -> dict:
        from engine.errors import ParseError
        from engine.primitives import PRIMITIVES, Fail
        if token == tok_mod.INVALID:
            return {"ok": False, "error": "invalid_token", "message": "INVALID is only a whole plan"}
        try:
            op, arg = tok_mod.parse_token(token, 0, self._world.n)
            self._state = PRIMITIVES[op](self._world, self._state, arg)
        except ParseError as e:
            return {"ok": False, "error": "parse", "message": str(e)}
        except Fail as f:
            return {"ok": False, "error": f.code, "message": f.message}
        return {"ok": True, "error": None, "message": ""}

    def _sym_done(self) -> bool:
        from engine import tasks
        return bool(tasks.get(self._task).done(self._world, self._state, self._targets, self._params))

    def _frame(self) -> np.ndarray:
        from v2a_sim.sim import render
        if not hasattr(self, "_renderers"):
            self._renderers = {}
        key = id(self._ph.model)
        if key not in self._renderers:
            for r in self._renderers.values():
                r.close()
            self._renderers = {key: render.Renderer(self._ph.twin, self.width, self.height)}
        return self._renderers[key].render(self._ph.data, rgb=True, depth=False, seg=False).rgb

    def _obs(self) -> dict:
        return {"rgb": self._frame(), "instruction": self._text}


def _valid(q: dict) -> bool:
    return bool(q.get("valid", True)) and q.get("gt_plan") != [tok_mod.INVALID]


def _load(data, split: str, limit, invalid: bool = True) -> list:
    from v2a_sim import control
    scenes, insts = control.load_split(data, split)
    out = [(scenes[q["scene_index"]], q) for q in insts if invalid or _valid(q)]
    return out[:limit] if limit else out


gym.register(id="V2A-v0", entry_point="v2a_sim.envs:V2AEnv")
