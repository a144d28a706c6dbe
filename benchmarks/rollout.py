"""Rollout speed: wall time of ground-truth rollouts and the controllers' overhead over bare mj_step.

For each supported task's fixed conformance case (tests/control_cases.py) the
twin is built once, the ground-truth plan rolled out ``--repeat`` times, and
the same number of bare ``mj_step`` calls timed on the same model and data
in the same run.  Prints one JSON line: median and p90 wall seconds per
rollout (model build excluded, reported apart), simulated seconds, and
``overhead`` = rollout wall / the wall of bare ``mj_step`` replaying the
rollout's recorded controls open loop on the same model and data (the same
motion and contacts, without the controllers' Python).
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))


def bare(ph, ctrls) -> float:
    """Bare mj_step replaying the rollout's recorded controls open loop (same motion, same contacts)."""
    import mujoco
    from v2a_sim.control.physics import SUBSTEPS
    ph.reset()
    m, d = ph.model, ph.data
    t0 = time.perf_counter()
    for c in ctrls:
        d.ctrl[:] = c
        mujoco.mj_step(m, d, nstep=SUBSTEPS)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    import control_cases as cc
    from engine import tasks
    from v2a_sim.control.physics import new
    from v2a_sim.control.rollout import physical
    names = [t for t in sorted(tasks.TASKS, key=lambda n: tasks.TASKS[n].id) if t not in cc.UNSUPPORTED]
    walls, sims, ratios, builds, ok = [], [], [], [], 0
    for name in names:
        rec, tg, p, plan = cc.case(name)
        t0 = time.perf_counter()
        ph = new(rec)
        builds.append(time.perf_counter() - t0)
        for _ in range(args.repeat):
            ph.ctrl_log = None
            t0 = time.perf_counter()
            v, _, _ = physical(ph, list(plan), name, tg, p)
            w = time.perf_counter() - t0
            walls.append(w)
            sims.append(ph.sim_time)
            ph.ctrl_log = []
            physical(ph, list(plan), name, tg, p)  # again, recording the controls for the baseline
            ctrls, ph.ctrl_log = ph.ctrl_log, None
            ratios.append(w / bare(ph, ctrls))
            ok += bool(v.success)
    walls.sort()
    print(json.dumps({
        "rollouts": len(walls), "tasks": len(names), "physical_success": ok,
        "median_wall_s": round(statistics.median(walls), 4), "p90_wall_s": round(walls[int(0.9 * (len(walls) - 1))], 4),
        "median_sim_s": round(statistics.median(sims), 3), "median_build_s": round(statistics.median(builds), 3),
        "overhead_vs_mj_step": round(statistics.median(ratios), 3), "target_median_wall_s": 0.5,
        "target_overhead": 1.3}))


if __name__ == "__main__":
    main()
