"""Speed of ``v2a evaluate``: about 15,000 oracle predictions in at most 2 s.

Usage: ``python benchmarks/evaluate.py [--data DIR] [--split test] [--n 15000]``.
With ``--data`` the split's scenes and instructions are tiled (copies get new
scene indices and ids, so no World is shared between copies) until there are
``--n`` instructions; without it a synthetic dataset of ``--n`` instructions
(10 per scene, planner ground truth) is written once under /tmp and reused.

Prints one JSON line: ``seconds`` (load the split and the predictions file,
judge every prediction, aggregate: what ``v2a evaluate`` does in-process),
``predictions_per_s``, ``cli_seconds`` (the command end to end, interpreter
start included), and as the baseline measured in the same run
``naive_seconds``: the same with the World rebuilt per instruction; ``cpu_seconds``
(process CPU time) and ``load_average_1min`` tell a busy machine from a slow run. Each is
the best of two runs, alternating, so warm module caches favour neither.
"""
from __future__ import annotations

import argparse
import gc
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from v2a_sim.evaluation import baselines, data, metrics, synthetic


def tiled(src: Path, split: str, n: int, out: Path) -> tuple:
    """Copies of src's split until n instructions, written under out; returns (out, number of copies)."""
    sp = data.load_split(src, split)
    scenes, insts, copy = [], [], 0
    while len(insts) < n:
        for k, rec in sp.scenes.items():
            scenes.append(dict(rec, index=copy * len(sp.scenes) + k))
        for q in sp.instructions:
            if len(insts) < n:
                insts.append(dict(q, id=f"{q['id']}-c{copy}", scene_index=copy * len(sp.scenes) + q["scene_index"]))
        copy += 1
    synthetic.write_split(out, split, scenes, insts)
    return out, copy


def dataset(args) -> tuple:
    if args.data:
        out = Path(tempfile.mkdtemp(prefix="v2a_bench_eval_"))
        out, copies = tiled(Path(args.data), args.split, args.n, out)
        return out, f"{args.data}/{args.split}" + (f" tiled x{copies}" if copies > 1 else "")
    from engine import catalogue  # a cache from another catalogue version holds other plans
    out = Path(tempfile.gettempdir()) / f"v2a_bench_eval_synthetic_{args.n}_catalogue{catalogue.load().version}"
    if not (out / args.split / "instructions.jsonl").is_file():
        synthetic.write(out, args.split, n_scenes=args.n // 10, per_scene=10, seed=0)
    return out, "synthetic (v2a_sim.evaluation.synthetic, seed 0)"


def timed(root: Path, split: str, pred: Path, reuse: bool) -> tuple:
    """(seconds, report) of load + judge + aggregate, as ``v2a evaluate`` does it in-process."""
    t0, c0 = time.perf_counter(), time.process_time()
    r = metrics.evaluate_files(root, split, pred, reuse_worlds=reuse)
    secs, cpu = time.perf_counter() - t0, time.process_time() - c0
    gc.collect()  # the garbage of this run is not the next run's to pay for
    return secs, cpu, r


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data")
    ap.add_argument("--split", default="test")
    ap.add_argument("--n", type=int, default=15000)
    args = ap.parse_args()
    root, source = dataset(args)
    try:
        run(args, root, source)
    finally:
        if args.data:  # the tiled copy is this run's own
            shutil.rmtree(root, ignore_errors=True)


def run(args, root: Path, source: str) -> None:
    pred = root / f"oracle-{args.split}.jsonl"
    data.write_predictions(pred, baselines.predict("oracle", data.load_split(root, args.split)))

    runs = {True: [], False: []}
    for reuse in (True, False, True, False):  # best of two each, alternating, so warm caches favour neither
        secs, cpu, r = timed(root, args.split, pred, reuse)
        assert r["SR"] == 1.0 and r["A_acc"] == 1.0, "the oracle must score 1.0"
        runs[reuse].append((secs, cpu))
    (secs, cpu), (t_naive, cpu_naive) = min(runs[True]), min(runs[False])

    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "v2a_sim", "evaluate", "--data", str(root), "--split", args.split,
                    "--predictions", str(pred)], check=True, stdout=subprocess.DEVNULL, cwd=ROOT,
                   env=dict(os.environ, PYTHONPATH=str(ROOT)))
    cli = time.perf_counter() - t0
    print(json.dumps({"benchmark": "evaluate", "source": source, "split": args.split, "predictions": r["n"],
                      "valid": r["n_valid"], "seconds": round(secs, 3),
                      "predictions_per_s": round(r["n"] / secs), "cpu_seconds": round(cpu, 3),
                      "cli_seconds": round(cli, 3), "naive_seconds": round(t_naive, 3),
                      "naive_cpu_seconds": round(cpu_naive, 3), "speedup_vs_naive": round(t_naive / secs, 2),
                      "load_average_1min": round(os.getloadavg()[0], 2), "cores": os.cpu_count(),
                      "target_seconds": 2.0, "within_target": secs <= 2.0}))


if __name__ == "__main__":
    main()
