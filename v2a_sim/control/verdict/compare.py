"""Symbolic against physical verdicts over a dataset split (``v2a compare``).

Jobs are the split's valid instructions (an INVALID ground truth claims that
no plan works, which one rollout cannot test; those are counted as skipped),
each with its ground-truth plan and ``corrupt`` corrupted plans (one token
deleted or two neighbours swapped, chosen by a generator seeded from the
instruction id, so reruns give the same plans).  Scenes are built once per
worker and reused for every plan in them.
"""
from __future__ import annotations

import hashlib
import json
import random
import statistics
from collections import Counter, defaultdict
from pathlib import Path

UNSUPPORTED = "unsupported"


def load_split(data, split: str) -> tuple:
    """(scene records, instruction records) of one split."""
    from engine.errors import V2AError
    d = Path(data) / split
    try:
        scenes = [json.loads(x) for x in (d / "scenes.jsonl").read_text().splitlines() if x.strip()]
        insts = [json.loads(x) for x in (d / "instructions.jsonl").read_text().splitlines() if x.strip()]
    except FileNotFoundError as exc:
        raise V2AError(f"split {split!r} not found under {data}: {exc.filename}") from None
    return scenes, insts


def corruptions(plan, key: str, k: int) -> list:
    """k corrupted copies of ``plan``: a token deleted or two adjacent tokens swapped."""
    rng = random.Random(int(hashlib.sha256(key.encode()).hexdigest()[:12], 16))
    out = []
    for _ in range(k):
        p = list(plan)
        if len(p) > 1 and rng.random() < 0.5:
            j = rng.randrange(len(p) - 1)
            p[j], p[j + 1] = p[j + 1], p[j]
            kind = f"swap {j},{j + 1}"
        else:
            j = rng.randrange(len(p))
            del p[j]
            kind = f"delete {j}"
        out.append((kind, p))
    return out


def jobs(scenes, insts, limit: int | None, corrupt: int, skip: int = 0) -> list:
    """(scene index, job dict) list: ground truth and corrupted plans of valid instructions
    (after the first ``skip``, at most ``limit`` of them)."""
    out = []
    valid = [q for q in insts if q.get("valid") and q.get("gt_plan") != ["INVALID"]][skip:]
    for q in valid[:limit] if limit else valid:
        base = {"id": q["id"], "task": q["task"], "targets": q["targets"], "params": q.get("params") or {},
                "scene_index": q["scene_index"]}
        out.append({**base, "kind": "gt", "plan": q["gt_plan"]})
        for kind, p in corruptions(q["gt_plan"], q["id"], corrupt):
            if p:
                out.append({**base, "kind": "corrupt", "corruption": kind, "plan": p})
    return out


def run_job(args) -> dict:
    """One rollout on this process's twin of its scene (``twin.physics.reused``: built once per scene)."""
    scene_rec, job = args
    from v2a_sim.control.twin.physics import reused
    from v2a_sim.control.verdict.rollout import rollout
    ph = reused(scene_rec)
    try:
        r = rollout(ph, job["task"], job["targets"], job["params"], job["plan"])
    except Exception as exc:  # a crash is a result to report, not a reason to stop the sweep
        return {**job, "symbolic": None, "physical": {"success": False, "error": "crash", "message": repr(exc)},
                "agree": False, "wall_s": 0.0, "sim_s": 0.0}
    return {**job, "symbolic": r["symbolic"], "physical": r["physical"], "agree": r["agree"],
            "wall_s": r["wall_s"], "sim_s": r["sim_s"], "steps": r["steps"]}


def sweep(data, split: str, limit=None, corrupt: int = 1, workers: int = 1, progress: bool = True,
          skip: int = 0, backend: str = "local", address: str | None = None) -> tuple:
    """(results sorted by (id, kind), number of skipped invalid instructions); ``backend`` and
    ``address`` as :func:`v2a_sim.backends.map` takes them."""
    scenes, insts = load_split(data, split)
    js = jobs(scenes, insts, limit, corrupt, skip)
    js.sort(key=lambda j: (j["scene_index"], j["id"], j["kind"] != "gt", j.get("corruption", "")))
    work = [(scenes[j["scene_index"]], j) for j in js]
    from tqdm import tqdm

    from v2a_sim import backends
    bar = tqdm(total=len(work), desc="rollouts", unit="plan", disable=not progress, file=None)
    results = backends.map(run_job, work, key=lambda w: w[1]["scene_index"], workers=workers, backend=backend,
                           address=address, progress=bar.update)
    bar.close()
    skipped = sum(1 for q in insts if not q.get("valid") or q.get("gt_plan") == ["INVALID"])
    return results, skipped


def _conf(rows) -> dict:
    c = Counter((bool(r["symbolic"] and r["symbolic"]["success"]), bool(r["physical"]["success"])) for r in rows)
    return {"sym_ok_phys_ok": c[(True, True)], "sym_ok_phys_fail": c[(True, False)],
            "sym_fail_phys_ok": c[(False, True)], "sym_fail_phys_fail": c[(False, False)]}


def _rate(rows) -> float | None:
    return round(sum(bool(r["agree"]) for r in rows) / len(rows), 4) if rows else None


def by_symbolic_error(rows) -> dict:
    """Corrupted rollouts by the engine's verdict (its error code, or "success"): how many and how
    often the physics agrees; a deleted avoid (``not_avoided``) is the one a hand that touched
    nothing cannot confirm."""
    groups = defaultdict(list)
    for r in rows:
        sym = r["symbolic"] or {}
        groups["success" if sym.get("success") else (sym.get("error") or "none")].append(r)
    return {k: {"n": len(v), "agreement": _rate(v)}
            for k, v in sorted(groups.items(), key=lambda kv: (-len(kv[1]), kv[0]))}


def report(results, skipped: int) -> dict:
    gt = [r for r in results if r["kind"] == "gt"]
    co = [r for r in results if r["kind"] == "corrupt"]
    supported = lambda rows: [r for r in rows if r["physical"].get("error") != UNSUPPORTED]  # noqa: E731
    per_task = defaultdict(list)
    for r in results:
        per_task[r["task"]].append(r)
    walls = [r["wall_s"] for r in gt if r["wall_s"]]
    errs = Counter(r["physical"].get("error") for r in gt if not r["physical"]["success"])
    return {
        "rollouts": len(results), "gt": len(gt), "corrupt": len(co), "skipped_invalid": skipped,
        "agreement_gt": _rate(gt), "agreement_corrupt": _rate(co),
        "agreement_gt_supported": _rate(supported(gt)), "agreement_corrupt_supported": _rate(supported(co)),
        "unsupported_gt": len(gt) - len(supported(gt)),
        "confusion_gt": _conf(gt), "confusion_corrupt": _conf(co),
        "physical_failures_gt": dict(errs.most_common()),
        "corrupt_by_symbolic_error": by_symbolic_error(co),
        "per_task": {t: {"n": len(rs), "agreement": _rate(rs),
                         "gt_phys_success": sum(r["physical"]["success"] for r in rs if r["kind"] == "gt")}
                     for t, rs in sorted(per_task.items())},
        "median_wall_s_gt": round(statistics.median(walls), 4) if walls else None,
        "median_sim_s_gt": round(statistics.median(r["sim_s"] for r in gt), 3) if gt else None,
        "disagreements": [{k: r.get(k) for k in ("id", "kind", "corruption", "task", "targets", "params", "plan",
                                                 "scene_index")}
                          | {"symbolic": r["symbolic"], "physical": r["physical"]}
                          for r in results if not r["agree"]],
    }


def markdown(rep: dict, data, split: str) -> str:
    c1, c2 = rep["confusion_gt"], rep["confusion_corrupt"]
    lines = [f"# Symbolic vs physical verdicts: {data} / {split}", "",
             f"{rep['gt']} ground-truth and {rep['corrupt']} corrupted rollouts; "
             f"{rep['skipped_invalid']} invalid instructions skipped (INVALID cannot be rolled out).", "",
             "| plans | agreement | agreement (supported primitives only) |", "|---|---|---|",
             f"| ground truth | {rep['agreement_gt']} | {rep['agreement_gt_supported']} |",
             f"| corrupted | {rep['agreement_corrupt']} | {rep['agreement_corrupt_supported']} |", "",
             "| confusion (symbolic, physical) | gt | corrupted |", "|---|---|---|"]
    for k in c1:
        lines.append(f"| {k} | {c1[k]} | {c2[k]} |")
    lines += ["", f"Median wall time per ground-truth rollout: {rep['median_wall_s_gt']} s "
              f"(simulated {rep['median_sim_s_gt']} s).", "",
              "Physical failures of ground-truth plans: " + ", ".join(f"{k} {v}" for k, v in
                                                                      rep["physical_failures_gt"].items()), "",
              "| corrupted plans by the engine's verdict | rollouts | agreement |", "|---|---|---|"]
    lines += [f"| {k} | {v['n']} | {v['agreement']} |" for k, v in rep.get("corrupt_by_symbolic_error", {}).items()]
    lines += ["", "| task | rollouts | agreement | gt physical successes |", "|---|---|---|---|"]
    for t, v in rep["per_task"].items():
        lines.append(f"| {t} | {v['n']} | {v['agreement']} | {v['gt_phys_success']} |")
    lines += ["", "## Disagreements", "", "| id | kind | task | plan | symbolic | physical |",
              "|---|---|---|---|---|---|"]
    for d in rep["disagreements"]:
        sym = d["symbolic"] or {}
        lines.append(f"| {d['id']} | {d['kind']} {d.get('corruption') or ''} | {d['task']} | `{' '.join(d['plan'])}` | "
                     f"{sym.get('success')} {sym.get('error') or ''} | {d['physical']['success']} "
                     f"{d['physical'].get('error') or ''}: {d['physical'].get('message', '')[:90]} |")
    return "\n".join(lines) + "\n"
