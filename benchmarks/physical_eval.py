"""Speed of ``v2a evaluate --physical``: 1,000 predictions (about half not INVALID) at 2 workers.

Usage: ``python benchmarks/physical_eval.py --data DIR [--split test] --predictions FILE [--n 1000]
[--workers 2] [--eff-rollouts 100] [--no-ray] [--no-eff]``.

The split and its predictions are tiled (copies get new ids and scene indices, so
nothing is shared through the cache) or cut to ``--n`` instructions.  Without
``--predictions`` the blind-prior baseline's are used (and ``predictions`` says so);
the targets are stated for a learned model's.  Without ``--data`` a synthetic split
is written under /tmp.

Prints one JSON line:

Every timed run is the command ``v2a evaluate --physical`` as a user runs it
(interpreter start, reading, judging, rollouts, report), in a subprocess.

* ``wall_s``: with a fresh cache at ``--workers`` local processes; ``rollouts``;
  ``rollouts_per_core_s`` (rollouts / (wall x workers)), the cost model's rate;
* ``cache_rerun_s``: the same evaluation again, every rollout from the cache,
  in-process, and ``cache_rerun_cli_s``: the command;
* ``ray_wall_s``: the first run again (no cache) on ``--workers`` Ray actors of a
  private local instance started by the command, and ``ray_overhead`` =
  ray_wall_s / wall_s - 1 (Ray's start inside it);
* ``efficiency_local``: on the predictions up to the ``--eff-rollouts``-th plan,
  t(1 worker) / (2 t(2 workers)), and ``efficiency_ray`` the same on Ray actors;
  the Ray figures are absent (and ``ray`` says why) when Ray is not installed;
* ``same_report`` / ``same_report_subset``: the reports of every run were equal;
* ``load_average_1min`` before and after, ``cpu_count``: a busy machine's figures
  are not the code's.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from v2a_sim.evaluation import baselines, data, physical, synthetic


def tiled(src, split: str, preds: dict, n: int, out: Path) -> Path:
    """The split (and its predictions) copied or cut to n instructions under out; returns the predictions file."""
    sp = data.load_split(src, split)
    scenes, insts, rows, copy = [], [], [], 0
    while len(insts) < n:
        used = set()
        for q in sp.instructions:
            if len(insts) >= n:
                break
            k = copy * (max(sp.scenes) + 1) + q["scene_index"]
            used.add(q["scene_index"])
            insts.append(dict(q, id=f"{q['id']}-c{copy}", scene_index=k))
            if str(q["id"]) in preds:
                rows.append((f"{q['id']}-c{copy}", preds[str(q["id"])]))
        for k in sorted(used):
            scenes.append(dict(sp.scenes[k], index=copy * (max(sp.scenes) + 1) + k))
        copy += 1
    synthetic.write_split(out, split, scenes, insts)
    meta = json.loads((out / "dataset.json").read_text())
    meta.update({k: sp.meta[k] for k in ("catalogue", "preset", "seed") if k in sp.meta})
    (out / "dataset.json").write_text(json.dumps(meta))
    p = out / "predictions.jsonl"
    data.write_predictions(p, rows)
    return p


def _cli(root, split, pred, workers, out: Path, backend="local", cache=None) -> tuple:
    """(wall seconds, report) of ``v2a evaluate --physical`` as a user runs it (interpreter start included)."""
    cmd = [sys.executable, "-m", "v2a_sim", "evaluate", "--data", str(root), "--split", split, "--predictions",
           str(pred), "--physical", "--workers", str(workers), "--backend", backend, "--quiet", "--json", str(out)]
    cmd += ["--cache", str(cache)] if cache else ["--no-cache"]
    t = time.perf_counter()
    subprocess.run(cmd, check=True, cwd=ROOT, stdout=subprocess.DEVNULL, env={**os.environ, "PYTHONPATH": str(ROOT)})
    wall = time.perf_counter() - t
    rep = json.loads(out.read_text())
    rep["predictions"].pop("file", None)
    return wall, rep


def _first(pred: Path, out: Path, k: int) -> Path:
    """The predictions file cut after its k-th plan that is not INVALID (the efficiency runs' subset)."""
    rows, n = [], 0
    for line in pred.read_text().splitlines():
        if n >= k:
            break
        rows.append(line)
        n += json.loads(line)["plan"] != ["INVALID"]
    out.write_text("\n".join(rows) + "\n")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data")
    ap.add_argument("--split", default="test")
    ap.add_argument("--predictions")
    ap.add_argument("--n", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--eff-rollouts", type=int, default=100)
    ap.add_argument("--no-eff", action="store_true", help="skip the efficiency and Ray runs")
    ap.add_argument("--no-ray", action="store_true")
    a = ap.parse_args()
    load0 = os.getloadavg()[0]
    tmp = Path(tempfile.mkdtemp(prefix="v2a_physbench_"))
    src = a.data
    if src is None:
        src = tmp / "synthetic"
        synthetic.write(src, a.split, n_scenes=max(1, a.n // 10), per_scene=10, seed=0)
    if a.predictions:
        preds = {pid: plan for pid, (_, plan) in data.load_predictions(a.predictions).plans.items() if plan}
        source = str(a.predictions)
    else:
        sp = data.load_split(src, a.split)
        preds = {pid: plan for pid, plan in baselines.predict("blind-prior", sp, 0)}
        source = "blind-prior baseline"
    root = tmp / "split"
    pred = tiled(src, a.split, preds, a.n, root)
    out = {"benchmark": "physical_eval", "predictions": source, "n": a.n, "workers": a.workers,
           "cpu_count": os.cpu_count(), "load_average_1min_before": round(load0, 2)}
    cache = tmp / "cache.jsonl"
    wall, rep = _cli(root, a.split, pred, a.workers, tmp / "r0.json", cache=cache)
    n_roll = len(cache.read_text().splitlines())
    out.update(wall_s=round(wall, 2), rollouts=n_roll,
               rollouts_per_core_s=round(n_roll / (wall * a.workers), 4) if wall else None)
    reps = [rep]
    t = time.perf_counter()
    rep2, run2 = physical.evaluate(root, a.split, pred, a.workers, "local", None, cache, progress=False)
    out["cache_rerun_s"] = round(time.perf_counter() - t, 3)
    assert run2["rollouts_run"] == 0
    rep2["predictions"].pop("file", None)
    reps.append(rep2)
    t, rep3 = _cli(root, a.split, pred, a.workers, tmp / "r1.json", cache=cache)
    out["cache_rerun_cli_s"] = round(t, 3)
    reps.append(rep3)
    try:
        import ray  # noqa: F401
        have_ray = not a.no_ray
    except ImportError as exc:
        have_ray = False
        out["ray"] = f"not installed: {exc}"
    if have_ray:
        tr, qr = _cli(root, a.split, pred, a.workers, tmp / "r2.json", "ray")
        reps.append(qr)
        out.update(ray_wall_s=round(tr, 2), ray_overhead=round(tr / wall - 1, 3))
    if not a.no_eff:
        sub = _first(pred, tmp / "subset.jsonl", a.eff_rollouts)
        sub_reps = []
        for backend in ("local", "ray") if have_ray else ("local",):
            t1, r1 = _cli(root, a.split, sub, 1, tmp / f"{backend}1.json", backend)
            t2, r2 = _cli(root, a.split, sub, 2, tmp / f"{backend}2.json", backend)
            out.update({f"{backend}_1w_s": round(t1, 2), f"{backend}_2w_s": round(t2, 2),
                        f"efficiency_{backend}": round(t1 / (2 * t2), 3)})
            sub_reps += [r1, r2]
        out["eff_rollouts"] = a.eff_rollouts
        out["same_report_subset"] = all(json.dumps(r, sort_keys=True) == json.dumps(sub_reps[0], sort_keys=True)
                                        for r in sub_reps)
    out["same_report"] = all(json.dumps(r, sort_keys=True) == json.dumps(reps[0], sort_keys=True) for r in reps)
    out["load_average_1min_after"] = round(os.getloadavg()[0], 2)
    out["physical_HSR"], out["symbolic_HSR"] = rep["physical"]["HSR"], rep["symbolic"]["HSR"]
    print(json.dumps(out))


if __name__ == "__main__":
    main()
