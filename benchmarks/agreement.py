"""Agreement of the symbolic and the physical verdicts against the project's targets.

Runs the ``v2a compare`` sweep (ground-truth plans and ``--corrupt`` corrupted copies of the
first ``--limit`` valid instructions of a split) and prints one JSON line: both agreements, the
number of rollouts, the median wall time of a ground-truth rollout, and each target with
whether it is met (GT agreement >= 0.97, corrupted >= 0.95, median GT rollout <= 0.5 s, at
least 500 instructions). There is no baseline to take a ratio against: the engine is the reference.

    python benchmarks/agreement.py --data DIR [--split test] [--skip K] [--limit 600] [--workers 2] [--out REPORT]

``--out`` also writes REPORT.json / REPORT.md as ``v2a compare --out`` does. A paper-preset
dataset (``v2a generate --preset paper``) has enough valid test instructions; the medium
preset's test split has 475, and they are the paper preset's first 475 (its first 100 test
scenes are the medium preset's): ``--skip 475`` measures on scenes the medium split never shows.
"""
from __future__ import annotations

import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))

TARGETS = {"agreement_gt": 0.97, "agreement_corrupt": 0.95, "median_wall_s_gt": 0.5, "instructions": 500}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", help="a generated dataset (default: the small preset, generated once)")
    ap.add_argument("--split", default="test")
    ap.add_argument("--limit", type=int, default=600)
    ap.add_argument("--skip", type=int, default=0, help="skip the first K valid instructions (those tuned on)")
    ap.add_argument("--corrupt", type=int, default=1)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out")
    a = ap.parse_args()
    from engine.errors import V2AError
    from v2a_sim.dataset.runner import cached
    from v2a_sim.control.verdict.compare import markdown, report, sweep
    try:
        a.data = a.data or cached()
        results, skipped = sweep(a.data, a.split, a.limit, a.corrupt, a.workers, progress=True, skip=a.skip)
    except (V2AError, OSError) as exc:
        print(f"agreement: error: {exc}", file=sys.stderr)
        sys.exit(2)
    rep = report(results, skipped)
    if a.out:
        from v2a_sim.commands.compare import _write
        _write(a.out + ".json", json.dumps(rep, indent=1) + "\n")
        _write(a.out + ".md", markdown(rep, a.data, a.split))
    figures = {k: rep[k] for k in ("agreement_gt", "agreement_corrupt", "median_wall_s_gt")}
    figures["instructions"] = rep["gt"]
    met = {k: (figures[k] is not None and (figures[k] <= v if k == "median_wall_s_gt" else figures[k] >= v))
           for k, v in TARGETS.items()}
    print(json.dumps({**figures, "corrupt_rollouts": rep["corrupt"],
                      "physical_failures_gt": rep["physical_failures_gt"],
                      "confusion_corrupt": rep["confusion_corrupt"],
                      "corrupt_by_symbolic_error": rep["corrupt_by_symbolic_error"], "targets": TARGETS, "met": met,
                      "all_met": all(met.values())}))


if __name__ == "__main__":
    main()
