"""The reference-baseline table in the layout of the paper's Table 6.

``python -m v2a_sim.evaluation.table --data DIR [--splits test,benchmark] [--seed 0] [--work DIR2]``
writes each baseline's predictions (as ``v2a baseline`` does) under ``--work``,
evaluates them (as ``v2a evaluate`` does) and prints a Markdown table with the
paper's published rows (spec section 7) beside ours.
"""
from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from . import baselines, data, metrics
from .report import headline_row, TABLE_HEAD

# Table 6 of the paper, in %, E as a ratio (docs/spec.md section 7).
PAPER = (("paper: Text LSTM (test)", {"SR": .321, "VSR": .031, "ISR": .611, "HSR": .059, "E_score": 1.09,
                                      "A_acc": .124}),
         ("paper: MAM, GT attributes (test)", {"SR": .449, "VSR": .249, "ISR": .650, "HSR": .360,
                                               "E_score": 1.04, "A_acc": .384}))


def rows(data_dir, splits, seed: int, work: Path) -> list:
    out = []
    for split in splits:
        for kind in baselines.KINDS:
            sp = data.load_split(data_dir, split, scenes=kind in baselines.NEEDS_SCENES)
            pred = work / f"{split}-{kind}.jsonl"
            data.write_predictions(pred, baselines.predict(kind, sp, seed))
            r = metrics.evaluate_files(data_dir, split, pred)
            if metrics.problems(r):
                raise SystemExit(f"{kind} on {split}: prediction problems {metrics.problems(r)}")
            out.append((f"{kind} ({split})", r))
    return out


def markdown(ours: list, meta: dict, seed: int = 0) -> str:
    lines = [TABLE_HEAD] + [headline_row(label, r) for label, r in PAPER]
    lines += [headline_row(label, r) for label, r in ours]
    counts = "; ".join(f"{label.split('(')[1][:-1]} {r['n']} ({r['n_valid']} valid)"
                       for label, r in ours if label.startswith("oracle"))
    head = (f"Dataset: preset {meta.get('preset', '?')}, seed {meta.get('seed', '?')}, version "
            f"{meta.get('version', '?')}; random baseline seed {seed}; instructions: {counts}. "
            "Rates in %, E = mean len(p)/len(gt) over valid successes, — where undefined.")
    return head + "\n\n" + "\n".join(lines) + "\n"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", required=True)
    ap.add_argument("--splits", default="test,benchmark")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--work", help="folder for the predictions files (default: a temporary one)")
    ap.add_argument("--json", help="also write every report as one JSON file")
    a = ap.parse_args(argv)
    work = Path(a.work or tempfile.mkdtemp(prefix="v2a_baselines_"))
    work.mkdir(parents=True, exist_ok=True)
    ours = rows(a.data, a.splits.split(","), a.seed, work)
    meta = data.load_split(a.data, a.splits.split(",")[0], scenes=False).meta
    if a.json:
        Path(a.json).write_text(json.dumps({label: r for label, r in ours}) + "\n")
    print(markdown(ours, meta, a.seed), end="")


if __name__ == "__main__":
    main()
