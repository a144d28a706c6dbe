"""Rollout speed: wall time of ground-truth rollouts and the controllers' overhead over bare mj_step.

For each supported task's fixed conformance case (tests/control_cases.py) the
twin is built once, the ground-truth plan rolled out ``--repeat`` times, and
the same number of bare ``mj_step`` calls timed on the same model and data
in the same run.  Prints one JSON line: median and p90 wall seconds per
rollout (model build excluded, reported apart), simulated seconds, and
``overhead`` = rollout wall / the wall of bare ``mj_step`` replaying the
rollout's recorded inputs (controls, suction wrenches, and the run-time model
edits: grip force limits, arm gains, fills) open loop on the same model and data: the same motion and contacts
without the controllers' Python (``overhead_cpu``: the same ratio in process CPU
time, which other jobs on shared cores disturb less).  ``replay_max_dev`` is the largest
difference of the final qpos/qvel between a rollout and its replay (0 when
the replay is faithful).
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))


def bare(ph, log) -> float:
    """(wall, CPU) seconds of bare mj_step replaying a rollout's recorded inputs open loop.

    The same motion and contacts as the rollout, without the controllers' Python.

    Each logged tick is (ctrl, xfrc_applied or None, model edits or None), see
    ``Physics._record``: the controls, the suction wrenches and the run-time
    model edits (grip force limits, liquid fills) the controllers made, so the
    replay follows the rollout's trajectory (``replay_max_dev`` checks it).
    Applying a model edit (and its ``mj_setConst``) is not timed: it is not ``mj_step``.
    """
    from v2a_sim.control.twin.physics import advance
    ph.reset()
    m, d = ph.model, ph.data
    spent, pulled, prev, arm = np.zeros(2), False, ph.ctrl_prev, ph._arm_ctrl
    t0 = _clock()
    for c, x, e in log:
        if e is not None:
            spent += _clock() - t0
            ph.apply_edits(e)
            t0 = _clock()
        d.ctrl[:] = c
        if x is not None or pulled:
            d.xfrc_applied[:] = 0.0 if x is None else x
            pulled = x is not None
        prev = advance(m, d, arm, prev)  # mj_step over the tick, the servo targets ramped as in the rollout
    return spent + _clock() - t0


def _clock() -> np.ndarray:
    """(wall, CPU) seconds: CPU time is less disturbed when other jobs share the cores."""
    return np.array([time.perf_counter(), time.process_time()])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    import control_cases as cc
    from engine import tasks
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.verdict.rollout import physical
    names = [t for t in sorted(tasks.TASKS, key=lambda n: tasks.TASKS[n].id) if t not in cc.UNSUPPORTED]
    walls, sims, ratios, cpu_ratios, builds, ok, dev = [], [], [], [], [], 0, 0.0
    for name in names:
        rec, tg, p, plan = cc.case(name)
        t0 = time.perf_counter()
        ph = new(rec)
        builds.append(time.perf_counter() - t0)
        for _ in range(args.repeat):
            ph.ctrl_log = None
            t0 = _clock()
            v, _, _ = physical(ph, list(plan), name, tg, p)
            w, cpu = _clock() - t0
            walls.append(w)
            sims.append(ph.sim_time)
            ph.ctrl_log = []
            physical(ph, list(plan), name, tg, p)  # again, recording the inputs for the baseline
            log, ph.ctrl_log = ph.ctrl_log, None
            end = ph.snapshot()
            b = bare(ph, log)
            ratios.append(w / b[0])
            cpu_ratios.append(cpu / b[1])
            dev = max(dev, float(np.abs(ph.snapshot() - end).max()))
            ok += bool(v.success)
    walls.sort()
    print(json.dumps({
        "rollouts": len(walls), "tasks": len(names), "physical_success": ok,
        "median_wall_s": round(statistics.median(walls), 4), "p90_wall_s": round(walls[int(0.9 * (len(walls) - 1))], 4),
        "median_sim_s": round(statistics.median(sims), 3), "median_build_s": round(statistics.median(builds), 3),
        "overhead_vs_mj_step": round(statistics.median(ratios), 3),
        "overhead_cpu": round(statistics.median(cpu_ratios), 3),
        "replay_max_dev": float(f"{dev:.3g}"), "target_median_wall_s": 0.5,
        "target_overhead": 1.3}))


if __name__ == "__main__":
    main()
