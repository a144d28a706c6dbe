"""A model's predictions scored twice: by the engine and by executing them in the MuJoCo twin.

``evaluate(data, split, predictions, ...)`` judges every prediction symbolically
(:mod:`.metrics`, unchanged) and rolls out in the twin every prediction that is a
plan in the plan language, whether the engine accepts it or not (the physics may
disagree, and that is what the report is for); an ``INVALID``, malformed or missing
prediction is not rolled out.  Physical outcome of a valid instruction:

* ``success``: the plan ran without a physical failure and the task is done in the
  simulated state; ``not_done``: it ran, the task is not done; ``error``: a
  controller failed (its failure code, e.g. ``slip``, ``touched``; ``crash`` for an
  exception in the simulator);
* ``said_invalid``, ``malformed``, ``missing``: as the engine's (nothing was run).

An invalid instruction succeeds physically exactly when it succeeds symbolically
(``INVALID`` is the right answer; a rollout cannot show that no plan works); a plan
predicted for one is rolled out all the same and the report counts those the
physics completes.  The six metrics are then computed on both outcome lists with
the same code (:func:`.metrics.scores`).

Rollouts run on :mod:`v2a_sim.backends` (local processes or Ray) and each result is
appended to a cache (:class:`Cache`) keyed by the instruction id, the plan, the
dataset's catalogue version, the mesh source and a digest of the scene and task, so
an evaluation that is killed resumes where it stopped and a re-run costs no
rollout.  The report holds no timings and is built in the split's order, so the
same predictions give the same report bytes for any worker count or backend.
"""
from __future__ import annotations

import hashlib
import json
import os
import time
from collections import Counter, defaultdict

from engine import tokens as tok_mod
from engine.errors import V2AError

from . import metrics
from .data import load_predictions, load_split

ROLLED = frozenset({"success", "not_done", "error", "planned"})  # symbolic outcomes whose plan is rolled out
CACHE_VERSION = 1


# ------------------------------------------------------------------ the cache
class Cache:
    """Append-only JSONL of rollout results, one ``{"key", "id", "result"}`` a line.

    Each line is written with one ``write`` on an ``O_APPEND`` descriptor and fsynced,
    so a killed run leaves at most its last line torn; reading skips a line that is
    not JSON, and opening for append first cuts such a torn tail off."""

    def __init__(self, path):
        self.path = os.fspath(path) if path else None
        self.entries: dict = {}
        self.torn = 0
        self._fd = None
        if self.path and os.path.exists(self.path):
            self._read()

    def _read(self) -> None:
        with open(self.path, "rb") as fh:
            data = fh.read()
        for line in data.split(b"\n"):
            if not line.strip():
                continue
            try:
                rec = json.loads(line)
                self.entries[rec["key"]] = rec["result"]
            except (ValueError, KeyError, TypeError):
                self.torn += 1

    def get(self, key):
        return self.entries.get(key)

    def _open(self) -> None:
        d = os.path.dirname(os.path.abspath(self.path))
        if not os.path.isdir(d):
            raise V2AError(f"cache folder {d} does not exist")
        if os.path.exists(self.path):  # cut a torn last line (no newline at the end) before appending
            with open(self.path, "rb+") as fh:
                data = fh.read()
                if data and not data.endswith(b"\n"):
                    fh.truncate(data.rfind(b"\n") + 1)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)

    def put(self, key, pid, result) -> None:
        self.entries[key] = result
        if not self.path:
            return
        if self._fd is None:
            self._open()
        os.write(self._fd, (json.dumps({"key": key, "id": pid, "result": result}, sort_keys=True) + "\n").encode())
        os.fsync(self._fd)

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def _digest(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def cache_key(q: dict, plan: list, scene_digest: str, catalogue, mesh_mode: str) -> str:
    """Instruction id, plan, catalogue version, mesh source, and the scene and task it is judged on."""
    return _digest([CACHE_VERSION, str(q["id"]), list(plan), catalogue, mesh_mode, scene_digest, q["task"],
                    list(q["targets"]), q.get("params") or {}])


# ------------------------------------------------------------------ one rollout (in a worker)
def rollout_job(job) -> dict:
    """Roll out one plan on the worker's twin of its scene (built once per scene, reset between plans); the
    small JSON-ready result the report needs.  The twin is keyed by the scene record's digest, not its index,
    so two datasets in one process never share one."""
    from v2a_sim import control
    scene_rec, digest, j = job
    ph = control.reused_physics(scene_rec, digest)
    try:
        r = control.rollout(ph, j["task"], j["targets"], j["params"], j["plan"])
    except Exception as exc:  # a crash is a result to report, not a reason to stop the evaluation
        return {"physical": {"success": False, "done": False, "error": "crash", "step": None, "token": None,
                             "message": repr(exc)}, "symbolic": None, "sim_s": 0.0, "wall_s": 0.0}
    phys = r["physical"]
    return {"physical": {k: phys.get(k) for k in ("success", "done", "error", "step", "token", "message")},
            "symbolic": {k: r["symbolic"].get(k) for k in ("success", "error")},
            "sim_s": r.get("sim_s"), "wall_s": r.get("wall_s")}


def _job(scene_rec, digest: str, q, plan) -> tuple:
    return (scene_rec, digest, {"id": str(q["id"]), "task": q["task"], "targets": q["targets"],
                                "params": q.get("params") or {}, "scene_index": q["scene_index"], "plan": plan})


# ------------------------------------------------------------------ outcomes
def physical_outcome(o: metrics.Outcome, q: dict, toks, res) -> metrics.Outcome:
    """The physical Outcome of an instruction, from its symbolic one and the rollout (or None)."""
    if not o.valid or res is None:
        return o  # invalid: right iff INVALID, as symbolically; not rolled out: nothing ran
    p = res["physical"]
    if p.get("success"):
        return o._replace(status="success", ratio=len(toks) / max(1, len(q["gt_plan"])), error=None)
    if p.get("error") is None:
        return o._replace(status="not_done", ratio=None, error=None)
    return o._replace(status="error", ratio=None, error=str(p["error"]))


def _rates(outs) -> dict:
    t = metrics.tally(outs)
    return {k: (None if v is None else round(v, 6)) for k, v in metrics.scores(t).items()}


def _ok(o) -> bool:
    return o.status == "success"


def _agree_rate(pairs) -> float | None:
    """Share of (symbolic, physical) outcome pairs that are both successes or both failures."""
    return round(sum(_ok(a) == _ok(b) for a, b in pairs) / len(pairs), 6) if pairs else None


def build_report(split, preds, sym, phys, rolled: dict, meta: dict) -> dict:
    """The JSON report: both metric sets, agreement, failure classes, per task and template."""
    pairs = list(zip(sym, phys))
    ro = [(a, b) for a, b in pairs if a.id in rolled]
    ro_valid = [(a, b) for a, b in ro if a.valid]
    conf = Counter((_ok(a), _ok(b)) for a, b in ro_valid)
    fails = Counter(b.error if b.status == "error" else b.status for a, b in ro_valid if not _ok(b))
    inv_done = sum(1 for a, b in ro if not a.valid and rolled[a.id]["physical"].get("success"))
    rep = {"split": split.name, "n": len(sym), "n_valid": sum(o.valid for o in sym),
           "n_invalid": sum(not o.valid for o in sym), "dataset": meta,
           "predictions": {"lines": preds.lines, "ids": len(preds.plans),
                           "matched": sum(o.status != "missing" for o in sym)},
           "symbolic": _rates(sym), "physical": _rates(phys),
           "rollouts": {"n": len(ro), "valid": len(ro_valid), "invalid": len(ro) - len(ro_valid),
                        "crash": sum(1 for r in rolled.values() if r["physical"].get("error") == "crash")},
           "agreement": {"all": _agree_rate(pairs), "rolled_out": _agree_rate(ro),
                         "valid_rolled_out": _agree_rate(ro_valid),
                         "confusion_valid": {"sym_ok_phys_ok": conf[(True, True)],
                                             "sym_ok_phys_fail": conf[(True, False)],
                                             "sym_fail_phys_ok": conf[(False, True)],
                                             "sym_fail_phys_fail": conf[(False, False)]}},
           "physical_failures": dict(sorted(fails.items(), key=lambda kv: (-kv[1], kv[0]))),
           "symbolic_outcomes_valid": dict(sorted(Counter(o.status for o in sym if o.valid).items())),
           "physical_outcomes_valid": dict(sorted(Counter(o.status for o in phys if o.valid).items())),
           "invalid_plans_done_physically": inv_done}
    rep["per_task"] = _groups(pairs, rolled, lambda o: (o.task_id, o.task), ("task_id", "task"))
    rep["per_template"] = _groups(pairs, rolled, lambda o: (o.template_id, o.task), ("template_id", "task"))
    rep["disagreements"] = [_disagreement(a, b, preds, rolled) for a, b in ro_valid if _ok(a) != _ok(b)]
    return rep


def _groups(pairs, rolled, key, names) -> list:
    groups = defaultdict(list)
    for a, b in pairs:
        groups[key(a)].append((a, b))
    rows = []
    for k, ps in sorted(groups.items()):
        s, p = metrics.tally([a for a, _ in ps]), metrics.tally([b for _, b in ps])
        ro = [(a, b) for a, b in ps if a.id in rolled and a.valid]
        rows.append({names[0]: k[0], names[1]: k[1], "n_valid": s.n_valid, "n_invalid": s.n_invalid,
                     "VSR_symbolic": metrics.rate(s.valid_success, s.n_valid),
                     "VSR_physical": metrics.rate(p.valid_success, p.n_valid),
                     "ISR": metrics.rate(s.invalid_success, s.n_invalid),
                     "rolled_out_valid": len(ro), "agreement_valid_rolled_out": _agree_rate(ro)})
    return rows


def _disagreement(a, b, preds, rolled) -> dict:
    res = rolled[a.id]
    return {"id": a.id, "task": a.task, "plan": tok_mod.split(preds.plans[a.id][1]),
            "symbolic": {"status": a.status, "error": a.error},
            "physical": {"status": b.status, "error": b.error, "message": (res["physical"].get("message") or "")[:200]}}


# ------------------------------------------------------------------ the run
def evaluate(data, split_name: str, predictions, workers: int | None = 1, backend: str = "local",
             address: str | None = None, cache_path=None, progress: bool = True) -> tuple:
    """(report, run info) of a predictions file on one split; see the module text."""
    from v2a_sim.sim import meshes

    from v2a_sim import backends
    with metrics.no_gc():
        split = load_split(data, split_name)
        preds = load_predictions(predictions)
        sym, _ = metrics.judge(split, preds)
    catalogue = split.meta.get("catalogue")
    mode = meshes.mode()
    if mode == "auto":  # what auto resolves to here: a pack's meshes and procedural ones roll out differently
        mode = "pack" if meshes.pack_dir() is not None else "procedural"
    by_id = {str(q["id"]): q for q in split.instructions}
    scene_digests: dict = {}
    cache = Cache(cache_path)
    todo, keys, rolled, plans = [], {}, {}, {}
    for o in sym:
        if o.status not in ROLLED:
            continue
        q = by_id[o.id]
        toks = tok_mod.split(preds.plans[o.id][1])
        if toks == [tok_mod.INVALID]:  # the right answer to an invalid instruction: nothing to roll out
            continue
        plans[o.id] = toks
        k = q["scene_index"]
        if k not in scene_digests:
            scene_digests[k] = _digest(split.scenes[k])
        key = keys[o.id] = cache_key(q, toks, scene_digests[k], catalogue, mode)
        hit = cache.get(key)
        if hit is not None:
            rolled[o.id] = hit
        else:
            todo.append(_job(split.scenes[k], scene_digests[k], q, toks))
    todo.sort(key=lambda j: (j[2]["scene_index"], j[2]["id"]))  # a scene's plans together
    t0 = time.perf_counter()
    from tqdm import tqdm
    bar = tqdm(total=len(todo), desc="rollouts", unit="plan", disable=not progress or None, file=None)
    try:
        for i, res in backends.imap(rollout_job, todo, key=lambda j: j[1], workers=workers,
                                    backend=backend, address=address):
            pid = todo[i][2]["id"]
            cache.put(keys[pid], pid, res)
            rolled[pid] = res
            bar.update(1)
    finally:
        bar.close()
        cache.close()
    wall = time.perf_counter() - t0
    phys = [physical_outcome(o, by_id[o.id], plans.get(o.id), rolled.get(o.id)) for o in sym]
    meta = {k: split.meta[k] for k in ("version", "seed", "preset", "catalogue") if k in split.meta}
    meta["meshes"] = mode
    rep = build_report(split, preds, sym, phys, rolled, meta)
    run = {"rollouts_run": len(todo), "rollouts_cached": len(rolled) - len(todo), "cache": cache.path,
           "cache_torn_lines": cache.torn, "rollout_wall_s": round(wall, 3), "backend": backend,
           "workers": workers, "rollouts_per_s": round(len(todo) / wall, 3) if todo and wall > 0 else None}
    return rep, run


# ------------------------------------------------------------------ outputs
def _pct(x) -> str:
    return "—" if x is None else f"{100.0 * x:.1f}"


def _e(x) -> str:
    return "—" if x is None else f"{x:.2f}"


def table_rows(rep: dict, label: str = "") -> list:
    """Two Table-6 rows (symbolic, physical): SR VSR ISR HSR in %, E a ratio, A_acc in %."""
    out = []
    for side in ("symbolic", "physical"):
        r = rep[side]
        cells = [_pct(r[k]) for k in ("SR", "VSR", "ISR", "HSR")] + [_e(r["E_score"]), _pct(r["A_acc"])]
        out.append(f"| {label + ' ' if label else ''}{side} | " + " | ".join(cells) + " |")
    return out


def markdown(rep: dict, title: str = "") -> str:
    a, ro = rep["agreement"], rep["rollouts"]
    c = a["confusion_valid"]
    lines = [f"# {title or 'V2A physical evaluation'}: split `{rep['split']}`", "",
             f"{rep['n']} instructions ({rep['n_valid']} valid, {rep['n_invalid']} invalid); "
             f"{rep['predictions']['matched']} have a prediction; {ro['n']} plans rolled out in the twin "
             f"({ro['valid']} for valid instructions, {ro['invalid']} for invalid ones; {ro['crash']} crashed). "
             "Rates in %, E is a ratio (1.00 best).", "",
             "| judged by | SR | VSR | ISR | HSR | E | A_acc |", "|---|---:|---:|---:|---:|---:|---:|",
             *table_rows(rep), "",
             f"Agreement of the two verdicts: {_pct(a['all'])} % of all instructions, {_pct(a['rolled_out'])} % of "
             f"those rolled out, {_pct(a['valid_rolled_out'])} % of valid ones rolled out.", "",
             "| valid, rolled out | physics success | physics failure |", "|---|---:|---:|",
             f"| engine success | {c['sym_ok_phys_ok']} | {c['sym_ok_phys_fail']} |",
             f"| engine failure | {c['sym_fail_phys_ok']} | {c['sym_fail_phys_fail']} |", "",
             "Physical failure classes (valid instructions rolled out): "
             + (", ".join(f"{k} {v}" for k, v in rep["physical_failures"].items()) or "none") + ".",
             f"Plans predicted for invalid instructions that the physics completes: "
             f"{rep['invalid_plans_done_physically']}.", ""]
    for name, key in (("task", "task_id"), ("template", "template_id")):
        head = "id" if name == "task" else name
        lines += [f"## Per {name}", "", f"| {head} | task | valid n | VSR symbolic | VSR physical | invalid n | ISR "
                  "| rolled out | agreement |", "|---:|---|---:|---:|---:|---:|---:|---:|---:|"]
        for t in rep[f"per_{name}"]:
            lines.append(f"| {t[key]} | {t['task']} | {t['n_valid']} | {_pct(t['VSR_symbolic'])} | "
                         f"{_pct(t['VSR_physical'])} | {t['n_invalid']} | {_pct(t['ISR'])} | "
                         f"{t['rolled_out_valid']} | {_pct(t['agreement_valid_rolled_out'])} |")
        lines.append("")
    d = rep["disagreements"]
    lines += ["## Disagreements", "", f"{len(d)} valid instructions where the engine and the physics differ"
              + (" (first 50)" if len(d) > 50 else "") + ".", "",
              "| id | task | plan | engine | physics |", "|---|---|---|---|---|"]
    for x in d[:50]:
        s, p = x["symbolic"], x["physical"]
        lines.append(f"| {x['id']} | {x['task']} | `{' '.join(x['plan'])}` | {s['status']} {s['error'] or ''} | "
                     f"{p['status']} {p['error'] or ''}: {p['message'][:90].replace('|', '/')} |")
    return "\n".join(lines) + "\n"


def plot(rep: dict, path, title: str = "") -> None:
    """Per-task VSR, symbolic and physical bars side by side (with ISR, the same both ways)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = rep["per_task"]
    xs = range(len(rows))
    fig, ax = plt.subplots(figsize=(13, 5.0), dpi=100)
    for dx, k, lab, col in ((-0.27, "VSR_symbolic", "valid, engine", "#3b75af"),
                            (0.0, "VSR_physical", "valid, physics", "#519e3e"),
                            (0.27, "ISR", "invalid (both)", "#ef8636")):
        ax.bar([x + dx for x in xs], [100.0 * (t[k] or 0.0) for t in rows], 0.27, label=lab, color=col)
    for x, t in zip(xs, rows):
        for dx, n in ((-0.27, t["n_valid"]), (0.0, t["n_valid"]), (0.27, t["n_invalid"])):
            if n == 0:
                ax.text(x + dx, 1.0, "n/a", ha="center", va="bottom", fontsize=7, rotation=90, color="dimgray")
    ax.set_xticks(list(xs), [f"{t['task_id']} {t['task']}" for t in rows], rotation=60, ha="right", fontsize=8)
    ax.set_ylabel("success rate [%]")
    ax.set_ylim(0, 105)
    s, p = rep["symbolic"], rep["physical"]
    ax.set_title(title or f"Per task, split {rep['split']}: HSR engine {_pct(s['HSR'])}, physics {_pct(p['HSR'])}; "
                 f"VSR engine {_pct(s['VSR'])}, physics {_pct(p['VSR'])}")
    from .report import save_figure
    save_figure(fig, path)


def videos(rep: dict, data, split_name: str, out_dir, most: int) -> list:
    """An mp4 of each of the first ``most`` disagreements (rolled out again, with a recorder)."""
    from pathlib import Path

    from v2a_sim import control
    split = load_split(data, split_name)
    by_id = {str(q["id"]): q for q in split.instructions}
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    for d in rep["disagreements"][:most]:
        q = by_id[d["id"]]
        ph = control.new_physics(split.scenes[q["scene_index"]])
        rec = control.Recorder(ph.twin)
        try:
            control.rollout(ph, q["task"], q["targets"], q.get("params") or {}, d["plan"], recorder=rec)
            path = Path(out_dir) / f"{d['id']}.mp4"
            control.write_video(rec.frames, path)
        finally:
            rec.close()
        paths.append(str(path))
    return paths


DEFAULT_CACHE = os.path.join("~", ".cache", "v2a", "physical.jsonl")


def run_command(args) -> int:
    """``v2a evaluate --physical``: the report on stdout (without the disagreement list), files as asked."""
    import sys

    from v2a_sim.evaluation import report as report_mod
    if args.workers is not None and args.workers < 1:
        raise V2AError(f"--workers must be at least 1, got {args.workers}")
    if args.max_videos < 0:
        raise V2AError(f"--max-videos must be >= 0, got {args.max_videos}")
    if args.address and args.backend != "ray":
        raise V2AError("--address needs --backend ray")
    cache = None
    if not args.no_cache:
        cache = os.path.expanduser(args.cache or DEFAULT_CACHE)
        if not args.cache:
            os.makedirs(os.path.dirname(cache), exist_ok=True)
    if args.strict:  # before any rollout: a bad predictions file should cost nothing
        bad = metrics.problems(metrics.evaluate_files(args.data, args.split, args.predictions))
        if bad:
            raise V2AError("--strict: " + ", ".join(f"{n} {kind}" for kind, n in bad) + " prediction(s)")
    workers = args.workers if args.workers is not None else (None if args.backend == "ray" else 1)
    rep, run = evaluate(args.data, args.split, args.predictions, workers, args.backend, args.address, cache,
                        progress=not args.quiet)
    rep["predictions"]["file"] = str(args.predictions)
    if args.videos and args.max_videos:
        run["videos"] = videos(rep, args.data, args.split, args.videos, args.max_videos)
    if args.json:
        report_mod.write_text(args.json, json.dumps(rep, indent=1, sort_keys=True) + "\n")
    if args.out:
        report_mod.write_text(args.out, markdown(rep))
    if args.plot:
        plot(rep, args.plot)
    summary = {k: v for k, v in rep.items() if k not in ("disagreements", "per_template")}
    summary["disagreements"] = len(rep["disagreements"])
    summary["run"] = run
    sys.stdout.write(json.dumps(summary) + "\n")
    return 0
