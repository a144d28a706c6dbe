"""The paper's metrics (spec section 7), judged by the symbolic engine.

Every instruction q of the split gets one :class:`Outcome`:

* valid q: the prediction p is run by ``engine.checker.check`` on the scene's
  World (built once per scene, shared by its instructions). Status ``success``
  (ran without error and the task is done), ``not_done`` (ran, task not done),
  ``error`` (a primitive's precondition failed), ``said_invalid`` (p is
  ``INVALID``), ``malformed`` (p is not in the plan language) or ``missing``.
  Only ``success`` and ``not_done`` count as "ran without error" for A_acc.
* invalid q: ``success`` iff p is exactly ``["INVALID"]`` (the record's
  ``valid`` label is the truth; the planner is not asked again), else
  ``planned`` (a well-formed plan), ``malformed`` or ``missing``.

SR = successes / all, VSR / ISR over valid / invalid instructions,
HSR = 2 VSR ISR / (VSR + ISR) (0 when both are 0), E_score = mean
len(p) / len(gt) over valid successes, A_acc = valid successes / valid
instructions whose plan ran without error. Rates are fractions in [0, 1];
a rate whose denominator is empty is ``None`` (JSON null).
"""
from __future__ import annotations

import gc
from collections import Counter, defaultdict
from contextlib import contextmanager
from typing import NamedTuple

from engine import checker, scene as scene_mod, tokens as tok_mod
from engine.errors import ParseError, V2AError
from engine.world import World

from .data import Predictions, Split, load_predictions, load_split

FIRST = 10  # how many ids each issue list shows
RAN = frozenset({"success", "not_done"})


class Outcome(NamedTuple):
    id: str
    task_id: int
    task: str
    template_id: int
    valid: bool
    status: str
    ratio: float | None  # len(p) / len(gt) for a valid success
    error: str | None  # the engine's error code for status "error"


def judge(split: Split, preds: Predictions, reuse_worlds: bool = True) -> tuple:
    """One Outcome per instruction, in file order, and the parse problems (id, line, message).

    ``reuse_worlds=False`` builds a fresh World per instruction (the benchmark's naive baseline).
    """
    worlds: dict = {}
    out, unparsable = [], []
    for q in split.instructions:
        hit = preds.plans.get(str(q["id"]))
        status, ratio, err = _judge_one(split, worlds if reuse_worlds else {}, q, hit, unparsable)
        out.append(Outcome(str(q["id"]), int(q.get("task_id", 0)), str(q["task"]),
                           int(q["template_id"]), bool(q["valid"]), status, ratio, err))
    return out, unparsable


def _judge_one(split: Split, worlds: dict, q: dict, hit, unparsable: list) -> tuple:
    """(status, ratio, engine error) of one instruction; parse problems go to ``unparsable``."""
    if hit is None:
        return "missing", None, None
    line, plan = hit
    if plan is None:
        return "malformed", None, None
    try:
        toks = tok_mod.split(plan)
        if toks == [tok_mod.INVALID]:
            return ("said_invalid" if q["valid"] else "success"), None, None
        w = _world(split, worlds, q)
        if q["valid"]:
            return _run_valid(w, q, toks)
        checker.parse_tokens(toks, w.n)
        if not toks:
            raise ParseError("the plan is empty; write INVALID for an impossible instruction")
        return "planned", None, None
    except ParseError as e:
        unparsable.append((str(q["id"]), line, str(e)))
        return "malformed", None, None


def _run_valid(w: World, q: dict, toks: list) -> tuple:
    try:
        v = checker.check(w, toks, q["task"], q["targets"], q["params"])
    except V2AError as e:  # the dataset record, not the prediction, is wrong
        raise V2AError(f"instruction {q['id']}: {e}") from None
    if v.error == "parse":
        raise ParseError(v.message)
    if v.error:
        return "error", None, v.error
    if not v.success:
        return "not_done", None, None
    return "success", len(toks) / max(1, len(q["gt_plan"])), None


def _world(split: Split, worlds: dict, q: dict) -> World:
    k = q["scene_index"]
    w = worlds.get(k)
    if w is None:
        rec = split.scenes.get(k)
        if rec is None:
            raise V2AError(f"instruction {q['id']} names scene {k}, which {split.name}/scenes.jsonl lacks")
        try:
            w = worlds[k] = World(scene_mod.from_record(rec))
        except V2AError as e:
            raise V2AError(f"{split.name} scene {k}: {e}") from None
    return w


# ------------------------------------------------------------------ summaries
def rate(num: int, den: int):
    return None if den == 0 else num / den


def hsr(vsr, isr):
    if vsr is None or isr is None:
        return None
    return 0.0 if vsr + isr == 0 else 2.0 * vsr * isr / (vsr + isr)


class Tally(NamedTuple):
    n: int
    n_valid: int
    n_invalid: int
    valid_success: int
    invalid_success: int
    valid_ran: int
    ratio_sum: float


def tally(outcomes) -> Tally:
    nv = ni = vs = is_ = ran = 0
    rs = 0.0
    for o in outcomes:
        ok = o.status == "success"
        if o.valid:
            nv += 1
            vs += ok
            ran += o.status in RAN
            if ok:
                rs += o.ratio
        else:
            ni += 1
            is_ += ok
    return Tally(nv + ni, nv, ni, vs, is_, ran, rs)


def scores(t: Tally) -> dict:
    """SR, VSR, ISR, HSR, E_score, A_acc of one tally."""
    vsr, isr = rate(t.valid_success, t.n_valid), rate(t.invalid_success, t.n_invalid)
    return {"SR": rate(t.valid_success + t.invalid_success, t.n), "VSR": vsr, "ISR": isr,
            "HSR": hsr(vsr, isr), "E_score": None if t.valid_success == 0 else t.ratio_sum / t.valid_success,
            "A_acc": rate(t.valid_success, t.valid_ran)}


def breakdown(outcomes, key) -> dict:
    groups = defaultdict(list)
    for o in outcomes:
        groups[key(o)].append(o)
    return groups


def per_task(outcomes) -> list:
    rows = []
    for (tid, name), os_ in sorted(breakdown(outcomes, lambda o: (o.task_id, o.task)).items()):
        t = tally(os_)
        s = scores(t)
        rows.append({"task_id": tid, "task": name, "n_valid": t.n_valid, "valid_success": t.valid_success,
                     "VSR": s["VSR"], "n_invalid": t.n_invalid, "invalid_success": t.invalid_success,
                     "ISR": s["ISR"], "SR": s["SR"]})
    return rows


def per_template(outcomes) -> list:
    rows = []
    for (tpl, name), os_ in sorted(breakdown(outcomes, lambda o: (o.template_id, o.task)).items()):
        t = tally(os_)
        s = scores(t)
        rows.append({"template_id": tpl, "task": name, "n": t.n, "success": t.valid_success + t.invalid_success,
                     "SR": s["SR"], "n_valid": t.n_valid, "VSR": s["VSR"], "n_invalid": t.n_invalid,
                     "ISR": s["ISR"]})
    return rows


def issues(split: Split, preds: Predictions, outcomes, unparsable) -> dict:
    ids = {o.id for o in outcomes}
    missing = [o.id for o in outcomes if o.status == "missing"]
    unknown = [pid for pid in preds.plans if pid not in ids]
    bad = [{"line": ln, "id": pid, "reason": why} for ln, pid, why in preds.malformed]
    bad += [{"line": ln, "id": pid, "reason": why} for pid, ln, why in unparsable]
    bad.sort(key=lambda b: b["line"])
    return {"missing": _listed(missing), "unknown": _listed(unknown),
            "duplicate": _listed(preds.duplicates), "malformed": _listed(bad)}


def _listed(items: list) -> dict:
    return {"count": len(items), "first": items[:FIRST]}


def evaluate(split: Split, preds: Predictions, reuse_worlds: bool = True) -> dict:
    """The full report as a JSON-ready dict."""
    outcomes, unparsable = judge(split, preds, reuse_worlds)
    t = tally(outcomes)
    status = Counter(o.status for o in outcomes)
    errors = Counter(o.error for o in outcomes if o.error)
    report = {"split": split.name, "n": t.n, "n_valid": t.n_valid, "n_invalid": t.n_invalid}
    report.update(scores(t))
    report["counts"] = {"success": t.valid_success + t.invalid_success, "valid_success": t.valid_success,
                        "invalid_success": t.invalid_success, "valid_ran": t.valid_ran,
                        "status_valid": _count(outcomes, True), "status_invalid": _count(outcomes, False),
                        "engine_errors": dict(sorted(errors.items()))}
    report["predictions"] = {"lines": preds.lines, "ids": len(preds.plans), "matched": t.n - status["missing"]}
    report["issues"] = issues(split, preds, outcomes, unparsable)
    report["per_task"] = per_task(outcomes)
    report["per_template"] = per_template(outcomes)
    report["dataset"] = {k: split.meta[k] for k in ("version", "seed", "preset") if k in split.meta}
    return report


def _count(outcomes, valid: bool) -> dict:
    return dict(sorted(Counter(o.status for o in outcomes if o.valid == valid).items()))


def problems(report: dict) -> list:
    """(kind, count) of every prediction problem in a report; --strict fails on any."""
    return [(k, v["count"]) for k, v in report["issues"].items() if v["count"]]


@contextmanager
def no_gc():
    """Pause the cyclic garbage collector: reading ~30,000 JSON records and judging them
    makes only acyclic objects, and collector passes over that heap cost as much as the
    judging itself (measured by benchmarks/evaluate.py)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def evaluate_files(data_dir, split: str, predictions, reuse_worlds: bool = True) -> dict:
    """Read the split and the predictions file and evaluate: what ``v2a evaluate`` does."""
    with no_gc():
        return evaluate(load_split(data_dir, split), load_predictions(predictions), reuse_worlds)
