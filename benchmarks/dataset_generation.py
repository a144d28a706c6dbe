"""Dataset generation speed and memory.

Runs ``v2a generate`` (the library call behind it) on a preset in a temporary
folder with K workers and prints one JSON line: instructions per second (wall
and per CPU second), peak memory (the parent's and the largest worker's resident
set; their sum bounds the run), and the paper preset's time extrapolated from
the measured rate when a smaller preset ran. Baseline, measured in the same run:
the engine's planner alone (fresh World + planner.solve) on the generated
train instructions, so ``overhead_vs_planner`` says what sampling scenes,
references, programs and files cost on top of the planning itself.

    python benchmarks/dataset_generation.py [--preset medium|paper|small] [--workers 2]
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from engine import planner
from engine import scene as scene_mod
from engine.world import World
from v2a_sim.dataset import pipeline, runner

PAPER = sum(pipeline.PRESETS["paper"].instructions.values())


def planner_only(out: Path, limit: int) -> float:
    """Instructions per second of fresh World + planner.solve alone on the train split."""
    scenes = [json.loads(x) for x in (out / "train" / "scenes.jsonl").read_text().splitlines()]
    ins = [json.loads(x) for x in (out / "train" / "instructions.jsonl").read_text().splitlines()][:limit]
    t = time.perf_counter()
    worlds = {}
    for r in ins:
        k = r["scene_index"]
        if k not in worlds:
            worlds = {k: World(scene_mod.from_record(scenes[k]))}
        planner.solve(worlds[k], r["task"], r["targets"], r["params"])
    return len(ins) / (time.perf_counter() - t)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--preset", default="medium")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="v2a-bench-") as tmp:
        out = Path(tmp) / "data"
        cpu0, t0 = os.times(), time.perf_counter()
        meta = runner.generate(out, preset=a.preset, seed=a.seed, workers=a.workers, progress=False)
        wall = time.perf_counter() - t0
        cpu1 = os.times()
        cpu = (cpu1.user - cpu0.user) + (cpu1.system - cpu0.system) + \
              (cpu1.children_user - cpu0.children_user) + (cpu1.children_system - cpu0.children_system)
        n = sum(c["instructions"] for c in meta["counts"].values())
        base = planner_only(out, 3000)
        disk = sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
    parent = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    child = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    rate = n / wall
    print(json.dumps({
        "preset": a.preset, "workers": a.workers, "instructions": n, "wall_s": round(wall, 1),
        "cpu_s": round(cpu, 1), "instructions_per_s": round(rate, 1), "instructions_per_cpu_s": round(n / cpu, 1),
        "planner_only_instructions_per_s": round(base, 1), "overhead_vs_planner": round(base / (n / cpu), 2),
        "peak_rss_parent_mb": round(parent, 1), "peak_rss_worker_mb": round(child, 1),
        "peak_rss_bound_mb": round(parent + a.workers * child, 1), "disk_mb": round(disk / 2**20, 1),
        "paper_minutes_extrapolated": round(PAPER / rate / 60, 2) if a.preset != "paper" else round(wall / 60, 2),
        "extrapolated": a.preset != "paper", "load_avg_1min": round(os.getloadavg()[0], 2),
        "cpus": os.cpu_count(),
    }))


if __name__ == "__main__":
    main()
