"""The paper's Table 6 for trained checkpoints: predict, write the JSONL, score with the evaluator.

    python -m models.table --data DIR --model "Text LSTM=ckpt1" --model "MAM=ckpt2" \\
        [--splits test,benchmark] [--preds-dir DIR] [--scenes-dir DIR]

For each model and split it writes ``<preds-dir>/<ckpt stem>.<split>.jsonl``
(the file ``v2a evaluate`` reads), scores it with ``v2a_sim.evaluation``
(the very code behind ``v2a evaluate``) and prints a Markdown table of SR,
VSR, ISR, HSR (percent), E and A_acc (percent), plus one JSON line per row on
stderr. ``--scenes-dir`` gives inferred scenes (``DIR/<split>/scenes.jsonl``)
for the models to read (object tokens mapped back through ``gt_index``,
``models.inferred``); the engine always judges on the ground truth.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def row(b, data_dir, split: str, out: Path, scenes_dir=None) -> dict:
    from v2a_sim.evaluation import data as ev_data, metrics

    from . import inferred
    path = Path(scenes_dir) / split / "scenes.jsonl" if scenes_dir else None
    items, plans, phantoms = inferred.predict_split(b, data_dir, split, path)
    ev_data.write_predictions(out, ((it.q["id"], p) for it, p in zip(items, plans)))
    r = metrics.evaluate(ev_data.load_split(data_dir, split), ev_data.load_predictions(out))
    return {**{k: r[k] for k in ("SR", "VSR", "ISR", "HSR", "E_score", "A_acc", "n")}, "phantom_plans": phantoms}


def _pct(v) -> str:
    return "-" if v is None else f"{100 * v:.1f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m models.table")
    ap.add_argument("--data", required=True)
    ap.add_argument("--model", action="append", required=True, metavar="LABEL=CKPT")
    ap.add_argument("--splits", default="test,benchmark")
    ap.add_argument("--preds-dir", default=".")
    ap.add_argument("--scenes-dir")
    ap.add_argument("--attributes", default="GT", help="label for the attribute column")
    a = ap.parse_args(argv)
    import torch

    from . import bundle
    torch.set_num_threads(1)
    print("| model | split | attributes | SR | VSR | ISR | HSR | E | A_acc | n |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for spec in a.model:
        label, _, ckpt = spec.partition("=")
        b = bundle.load(ckpt)
        for split in a.splits.split(","):
            out = Path(a.preds_dir) / f"{Path(ckpt).stem}.{split}.jsonl"
            r = row(b, a.data, split, out, a.scenes_dir)
            e = "-" if r["E_score"] is None else f"{r['E_score']:.2f}"
            print(f"| {label} | {split} | {a.attributes} | {_pct(r['SR'])} | {_pct(r['VSR'])} | {_pct(r['ISR'])} "
                  f"| {_pct(r['HSR'])} | {e} | {_pct(r['A_acc'])} | {r['n']} |", flush=True)
            print(json.dumps({"model": label, "checkpoint": ckpt, "split": split, "predictions": str(out), **r}),
                  file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
