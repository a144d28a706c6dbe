"""Merge several generated datasets (e.g. ``--preset small`` with seeds 1..6) into one.

    python -m models.merge --out DIR SRC1 SRC2 ...

Every split of every source is concatenated in the order given; scene
indices are shifted so they stay unique and instruction ids get the prefix
``s<k>-`` (k = the source's position). ``dataset.json`` lists the sources and
the merged counts. Used for the model runs when a medium-sized dataset is
wanted and the ``medium`` preset is not available.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from v2a_sim.files import atomic_write

SPLITS = ("train", "val", "test", "benchmark")


def _lines(path: Path) -> list:
    return [json.loads(x) for x in path.read_text().splitlines() if x.strip()]


def _write(path: Path, rows: list) -> None:
    atomic_write(path, "".join(json.dumps(r) + "\n" for r in rows))


def merge(out, sources: list) -> dict:
    out = Path(out)
    counts, meta = {}, {"version": "merged", "sources": []}
    for s in sources:
        p = Path(s) / "dataset.json"
        meta["sources"].append({"path": str(s), **({k: v for k, v in json.loads(p.read_text()).items()
                                                    if k in ("seed", "preset", "version")} if p.is_file() else {})})
    for split in SPLITS:
        scenes, insts, shift = [], [], 0
        for k, src in enumerate(sources):
            sc = _lines(Path(src) / split / "scenes.jsonl")
            for j, r in enumerate(sc):
                scenes.append(dict(r, index=r.get("index", j) + shift))
            for q in _lines(Path(src) / split / "instructions.jsonl"):
                insts.append(dict(q, id=f"s{k}-{q['id']}", scene_index=q["scene_index"] + shift))
            shift += 1 + max([r.get("index", j) for j, r in enumerate(sc)] or [-1])
        (out / split).mkdir(parents=True, exist_ok=True)
        _write(out / split / "scenes.jsonl", scenes)
        _write(out / split / "instructions.jsonl", insts)
        counts[split] = {"scenes": len(scenes), "instructions": len(insts), "valid": sum(q["valid"] for q in insts)}
    meta["counts"] = counts
    (out / "dataset.json").write_text(json.dumps(meta, indent=1) + "\n")
    return meta


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m models.merge", description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("sources", nargs="+")
    a = ap.parse_args(argv)
    try:
        print(json.dumps(merge(a.out, a.sources)["counts"]))
    except (OSError, ValueError, KeyError) as exc:
        print(f"merge: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
