"""Physics speed of the twin: steps per second of a 5-object scene with the arm
holding home, through ``v2a_sim.sim.scene.step`` (mj_step plus the divergence
check), against bare ``mujoco.mj_step`` on the same model in the same run.

Prints one JSON line.
"""
from __future__ import annotations

import json
import os
import random
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import mujoco

from v2a_sim.sim import sampler
from v2a_sim.sim import scene as sc

STEPS, ROUNDS = 2000, 5


def _rate(fn, model, data) -> float:
    mujoco.mj_resetDataKeyframe(model, data, 0)
    t = time.perf_counter()
    for _ in range(STEPS):
        fn(model, data)
    return STEPS / (time.perf_counter() - t)


def _best_of(ours, bare, model, data):
    """Best rate of each over interleaved rounds (load from other processes hits both)."""
    a = b = 0.0
    for _ in range(ROUNDS):
        a = max(a, _rate(ours, model, data))
        b = max(b, _rate(bare, model, data))
    return a, b


def main() -> None:
    rec = sampler.random_scene(random.Random(7), n=5)
    twin = sc.build(rec)
    m = twin.model
    d = mujoco.MjData(m)
    ours, bare = _best_of(lambda mm, dd: sc.step(mm, dd), mujoco.mj_step, m, d)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    mujoco.mj_step(m, d, nstep=500)
    print(json.dumps({
        "benchmark": "physics", "objects": len(rec["objects"]), "mesh_source": sorted(set(twin.mesh_source)),
        "nbody": m.nbody, "ngeom": m.ngeom, "nv": m.nv, "contacts_at_rest": int(d.ncon),
        "timestep_s": m.opt.timestep, "steps_per_s": round(ours), "bare_steps_per_s": round(bare),
        "ratio": round(bare / ours, 3), "realtime_factor": round(ours * m.opt.timestep, 1),
        "target": {"steps_per_s": ">=10000"}, "load_avg_1min": round(os.getloadavg()[0], 2)}))


if __name__ == "__main__":
    main()
