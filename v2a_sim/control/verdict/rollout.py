"""A plan executed physically, beside the symbolic verdict on the same plan.

``rollout(src, task, targets, params, plan)`` builds (or reuses) the twin,
runs every token through its controller in :data:`CONTROLLERS`, stops at the
first physical failure, then judges the task's "done" from the simulated
state (:mod:`v2a_sim.control.verdict.facts`).  The result is a JSON-ready dict.
"""
from __future__ import annotations

import time
from typing import NamedTuple

from engine import checker, tasks
from engine.errors import ParseError
from engine.tokens import INVALID, split
from engine.world import World

from ..errors import PhysFail
from ..motion.rig import Rig
from ..primitives import CONTROLLERS
from ..twin.physics import Physics, new
from . import facts

SETTLE_TICKS = 10


class PhysVerdict(NamedTuple):
    success: bool
    done: bool
    error: str | None
    step: int | None
    token: str | None
    message: str

    def as_dict(self) -> dict:
        return self._asdict()


def _physics(src) -> Physics:
    return src if isinstance(src, Physics) else new(src)


def execute(ph: Physics, ops, toks, recorder=None) -> tuple:
    """Run parsed ops on a fresh rig; returns (rig, steps, PhysFail or None, failing index)."""
    rig = Rig(ph, recorder)
    rig.tick(SETTLE_TICKS, watch=False)
    rig.tare = ph.wrist_force()
    steps = []
    for k, o in enumerate(ops):
        op, arg = o[0], o[1]
        rig.begin()
        t0 = ph.sim_time
        rig.notes = []
        try:
            out = CONTROLLERS[op](rig, arg)
        except PhysFail as f:
            steps.append({"token": toks[k], "ok": False, "error": f.code, "message": f.message,
                          "sim_s": round(ph.sim_time - t0, 3), "notes": rig.notes})
            return rig, steps, f, k
        steps.append({"token": toks[k], "ok": True, "sim_s": round(ph.sim_time - t0, 3),
                      "notes": rig.notes, **out})
    return rig, steps, None, None


def physical(ph: Physics, plan, task: str, targets, params, recorder=None) -> tuple:
    """(PhysVerdict, steps, rig or None) of a plan rolled out on ``ph``."""
    try:
        toks = split(plan)
        if toks == [INVALID]:
            return PhysVerdict(False, False, "not_applicable", None, INVALID,
                               "INVALID is a claim about every plan; a rollout cannot test it"), [], None
        if not toks:
            raise ParseError("the plan is empty")
        ops = checker.parse_tokens(toks, ph.n)
    except ParseError as e:
        return PhysVerdict(False, False, "parse", None, e.token or None, str(e)), [], None
    rig, steps, fail, k = execute(ph, ops, toks, recorder)
    if fail is not None:
        return PhysVerdict(False, False, fail.code, k, toks[k], f"step {k} ({toks[k]}): {fail.message}"), steps, rig
    ok = facts.done(rig, task, targets, params)
    msg = "done (judged from the simulated state)" if ok else f"the plan ran but {task} is not done physically"
    return PhysVerdict(ok, ok, None, None, None, msg), steps, rig


def rollout(src, task: str, targets, params=None, plan=None, recorder=None, world=None) -> dict:
    """Symbolic and physical verdicts of one plan, with steps and timings."""
    t0 = time.perf_counter()
    ph = _physics(src)
    t_build = time.perf_counter() - t0
    w = world or World(ph.scene)
    t = tasks.get(task)
    targets, params = tasks.validate(t, targets, params or {}, w.n)
    sym = checker.check(w, plan, t.name, targets, params)
    t1 = time.perf_counter()
    pv, steps, rig = physical(ph, plan, t.name, targets, params, recorder)
    wall = time.perf_counter() - t1
    return {"task": t.name, "targets": list(targets), "params": params,
            "plan": split(plan) if not isinstance(plan, list) else plan,
            "symbolic": sym.as_dict(), "physical": pv.as_dict(),
            "agree": bool(sym.success) == bool(pv.success) if pv.error != "not_applicable" else None,
            "steps": steps, "facts": facts.summary(rig) if rig is not None else {},
            "sim_s": round(ph.sim_time, 3), "wall_s": round(wall, 4), "build_s": round(t_build, 4),
            "mj_steps": ph.time_steps}
