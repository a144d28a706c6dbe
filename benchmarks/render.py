"""Render speed of the twin: RGB + segmentation frames per second, and the ratio
to a bare ``mujoco.Renderer`` doing the same two passes on the same model.

Prints one JSON line.  Timings interleave ours and the bare renderer in rounds
so that load from other processes affects both alike.
"""
from __future__ import annotations

import json
import os
import random
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault("MUJOCO_GL", "egl")

from v2a_sim.sim import render as R
from v2a_sim.sim import sampler
from v2a_sim.sim import scene as sc

import mujoco

FRAMES, ROUNDS = 30, 4


def _ours(r, data):
    def go():
        r.render(data, rgb=True, depth=False, seg=True)
    return go


def _bare(model, data, w, h):
    br = mujoco.Renderer(model, h, w)

    def go():
        br.update_scene(data, camera="scene_cam")
        br.disable_segmentation_rendering()
        br.render()
        br.enable_segmentation_rendering()
        br.render()
    return go


def _time(fn, n):
    t = time.perf_counter()
    for _ in range(n):
        fn()
    return time.perf_counter() - t


def measure(twin, data, w, h) -> dict:
    r = R.Renderer(twin, w, h)
    ours, bare = _ours(r, data), _bare(twin.model, data, w, h)
    ours(), bare()  # warm up
    t_ours = t_bare = 0.0
    for _ in range(ROUNDS):
        t_ours += _time(ours, FRAMES)
        t_bare += _time(bare, FRAMES)
    n = FRAMES * ROUNDS
    r.close()
    return {"fps": round(n / t_ours, 1), "bare_fps": round(n / t_bare, 1), "ratio": round(t_ours / t_bare, 3)}


def main() -> None:
    rec = sampler.random_scene(random.Random(7), n=5)
    twin = sc.build(rec)
    data = sc.home_data(twin)
    out = {"benchmark": "render", "backend": os.environ.get("MUJOCO_GL"), "objects": len(rec["objects"]),
           "mesh_source": sorted(set(twin.mesh_source)), "what": "RGB + segmentation, scene_cam"}
    for w, h in ((480, 320), (640, 480)):
        m = measure(twin, data, w, h)
        out.update({f"fps_{w}x{h}": m["fps"], f"bare_fps_{w}x{h}": m["bare_fps"], f"ratio_{w}x{h}": m["ratio"]})
    out["target"] = {"fps_480x320": ">=60", "ratio": "<=1.2"}
    out["load_avg_1min"] = round(os.getloadavg()[0], 2)  # other processes share the 2 cores
    print(json.dumps(out))


if __name__ == "__main__":
    main()
