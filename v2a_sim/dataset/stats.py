"""Counts of a generated dataset: per split, task, template and validity; a PNG histogram."""
from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

from engine.errors import V2AError

from .pipeline import SPLITS


def read_jsonl(path: Path):
    with open(path) as f:
        for n, line in enumerate(f, 1):
            try:
                yield json.loads(line)
            except ValueError:
                raise V2AError(f"{path}:{n} is not a JSON line") from None


def _split_stats(d: Path, split: str) -> dict:
    scenes = sum(1 for _ in read_jsonl(d / split / "scenes.jsonl"))
    task, tpl, tv = Counter(), Counter(), Counter()
    valid = total = 0
    per_scene = Counter()
    for r in read_jsonl(d / split / "instructions.jsonl"):
        total += 1
        valid += bool(r["valid"])
        task[r["task"]] += 1
        tpl[r["template_id"]] += 1
        tv[(r["template_id"], bool(r["valid"]))] += 1
        per_scene[r["scene_index"]] += 1
    return {
        "scenes": scenes, "instructions": total, "valid": valid, "invalid": total - valid,
        "valid_share": round(valid / total, 4) if total else 0.0,
        "instructions_per_scene": round(total / scenes, 3) if scenes else 0.0,
        "per_scene_min": min(per_scene.values(), default=0), "per_scene_max": max(per_scene.values(), default=0),
        "tasks": dict(sorted(task.items())),
        "templates": {str(k): {"total": tpl[k], "valid": tv[(k, True)], "invalid": tv[(k, False)]}
                      for k in sorted(tpl)},
    }


def compute(data) -> dict:
    """Statistics of every split present in ``data`` (a folder made by ``v2a generate``)."""
    d = Path(data)
    if not (d / "dataset.json").is_file():
        raise V2AError(f"{d} holds no dataset.json; run v2a generate --out {d} first")
    meta = json.loads((d / "dataset.json").read_text())
    splits = {s: _split_stats(d, s) for s in SPLITS if (d / s / "instructions.jsonl").is_file()}
    if not splits:
        raise V2AError(f"{d} holds no <split>/instructions.jsonl")
    tpl_totals = Counter()
    for st in splits.values():
        for k, v in st["templates"].items():
            tpl_totals[k] += v["total"]
    summary = {
        "instructions": sum(s["instructions"] for s in splits.values()),
        "valid": sum(s["valid"] for s in splits.values()),
        "templates_used": len(tpl_totals),
        "tasks_used": len({t for s in splits.values() for t in s["tasks"]}),
        "template_min": min(tpl_totals.values()), "template_max": max(tpl_totals.values()),
    }
    return {"data": str(d), "seed": meta.get("seed"), "preset": meta.get("preset"),
            "close_neighbour_share": meta.get("close_neighbour_share"), "summary": summary, "splits": splits}


def plot(st: dict, path) -> None:
    """Stacked valid/invalid bars per template (top) and per task (bottom), all splits together."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from engine import tasks as tasks_mod

    tv, ti = Counter(), Counter()
    kv, ki = Counter(), Counter()
    for sp in st["splits"].values():
        for k, v in sp["templates"].items():
            tv[int(k)] += v["valid"]
            ti[int(k)] += v["invalid"]
    ids = sorted(set(tv) | set(ti))
    from .language import templates
    task_of = {t.id: t.task for t in templates()}
    for k in ids:
        kv[task_of[k]] += tv[k]
        ki[task_of[k]] += ti[k]
    names = sorted(kv.keys() | ki.keys(), key=lambda n: tasks_mod.get(n).id)
    fig, (a, b) = plt.subplots(2, 1, figsize=(16, 9))
    a.bar(ids, [tv[k] for k in ids], label="valid", color="#3a7")
    a.bar(ids, [ti[k] for k in ids], bottom=[tv[k] for k in ids], label="invalid", color="#c54")
    a.set_xlabel("template id")
    a.set_ylabel("instructions")
    a.set_title(f"V2A-Sim dataset ({st['preset']}, seed {st['seed']}): {st['summary']['instructions']} instructions")
    a.legend()
    x = range(len(names))
    b.bar(x, [kv[n] for n in names], color="#3a7")
    b.bar(x, [ki[n] for n in names], bottom=[kv[n] for n in names], color="#c54")
    b.set_xticks(list(x), names, rotation=45, ha="right")
    b.set_ylabel("instructions")
    fig.tight_layout()
    tmp = Path(path).with_name(f".{Path(path).name}.tmp.png")
    fig.savefig(tmp, dpi=80)
    plt.close(fig)
    tmp.replace(path)
