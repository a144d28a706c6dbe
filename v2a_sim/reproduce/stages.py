"""The stages of a reproduction run, one registry entry each.

A stage is a frozen ``Stage``: its upstream stages, the code it runs (folders
whose bytes enter its key), the large files it leaves in the work folder for
later stages, and ``run(ctx) -> figures``. Every stage drives the real ``v2a``
commands (``ctx.v2a``), so each figure is one a user can remake by hand; the
commands a stage ran are kept beside its figures.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from collections.abc import Callable

from .context import Context

REFERENCE = ("oracle", "invalid", "random", "blind-prior")
HEADLINE = ("SR", "VSR", "ISR", "HSR", "E_score", "A_acc")


@dataclass(frozen=True)
class Stage:
    name: str
    run: Callable[[Context], dict]
    needs: tuple = ()
    code: tuple = ()
    artefacts: Callable[[Context], list] = field(default=lambda ctx: [])


STAGES: dict = {}


def stage(name: str, needs: tuple = (), code: tuple = (), artefacts=None):
    """Register ``fn`` as stage ``name``; a new stage is one decorated function."""
    def add(fn):
        STAGES[name] = Stage(name, fn, needs, code, artefacts or (lambda ctx: []))
        return fn
    return add


def headline(report: dict) -> dict:
    return {k: report.get(k) for k in ("n", "n_valid", *HEADLINE)}


def evaluate(ctx: Context, split: str, preds, label: str, subdir: str) -> dict:
    """``v2a evaluate`` of one predictions file, with its Markdown report and per-task plot."""
    out = ctx.stage_dir(subdir)
    rep = ctx.v2a("evaluate", "--data", ctx.data, "--split", split, "--predictions", preds,
                  "--out", out / f"{label}.md", "--plot", out / f"{label}.png")
    return headline(rep)


@stage("generate", code=("engine", "v2a_sim/dataset", "assets"),
       artefacts=lambda ctx: [ctx.data / "dataset.json"])
def generate(ctx: Context) -> dict:
    s = ctx.settings
    ctx.v2a("generate", "--out", ctx.data, "--preset", s.preset, "--seed", s.seed, "--workers", ctx.workers)
    info = json.loads((ctx.data / "dataset.json").read_text())
    return {k: info.get(k) for k in ("version", "seed", "preset", "catalogue", "counts", "avoid_share_valid",
                                     "close_scene_share", "templates", "tasks")}


@stage("stats", needs=("generate",), code=("v2a_sim/dataset",))
def stats(ctx: Context) -> dict:
    rep = ctx.v2a("stats", "--data", ctx.data, "--plot", ctx.stage_dir("stats") / "stats.png")
    return {k: v for k, v in rep.items() if k != "plot"}


@stage("baselines", needs=("generate",), code=("engine", "v2a_sim/evaluation"),
       artefacts=lambda ctx: [ctx.preds / f"{k}-{s}.jsonl" for k in REFERENCE for s in ctx.settings.eval_splits])
def baselines(ctx: Context) -> dict:
    rows = {}
    for split in ctx.settings.eval_splits:
        for kind in REFERENCE:
            preds = ctx.preds / f"{kind}-{split}.jsonl"
            ctx.v2a("baseline", "--data", ctx.data, "--split", split, "--kind", kind, "--out", preds,
                    "--seed", ctx.settings.seed)
            rows[f"{kind} ({split})"] = evaluate(ctx, split, preds, f"{kind}-{split}", "baselines")
    return {"rows": rows}


def learned_models(ctx: Context) -> list:
    """(label, model, seed) of every learned baseline the preset trains."""
    out = [("text_lstm", "text_lstm", ctx.settings.seed)]
    out += [(f"mam-s{s}", "mam", s) for s in ctx.settings.mam_seeds]
    return out + [("neuro_symbolic", "neuro_symbolic", ctx.settings.seed)]


@stage("learned", needs=("generate",), code=("engine", "models", "v2a_sim/evaluation"),
       artefacts=lambda ctx: [ctx.ckpt / f"{label}.pt" for label, _, _ in learned_models(ctx)])
def learned(ctx: Context) -> dict:
    rows, training = {}, {}
    for label, model, seed in learned_models(ctx):
        ckpt = ctx.ckpt / f"{label}.pt"
        training[label] = ctx.v2a("train", "--model", model, "--data", ctx.data, "--out", ckpt,
                                  "--config", ctx.settings.model_config, "--seed", seed)
        for split in ctx.settings.eval_splits:
            preds = ctx.preds / f"{label}-{split}.jsonl"
            ctx.v2a("predict", "--model", ckpt, "--data", ctx.data, "--split", split, "--out", preds)
            rows[f"{label} ({split})"] = evaluate(ctx, split, preds, f"{label}-{split}", "learned")
    return {"rows": rows, "mam_mean": mean_rows(rows, "mam-s", ctx.settings.eval_splits),
            "training": {k: _training_summary(v) for k, v in training.items()}}


def mean_rows(rows: dict, prefix: str, splits) -> dict:
    """Mean and spread (max - min) of each headline figure over the seeds of one model."""
    out = {}
    for split in splits:
        runs = [r for k, r in rows.items() if k.startswith(prefix) and k.endswith(f"({split})")]
        if not runs:
            continue
        out[split] = {m: _mean_spread([r[m] for r in runs]) for m in HEADLINE}
        out[split]["seeds"] = len(runs)
    return out


def _mean_spread(values) -> dict:
    vals = [v for v in values if v is not None]
    if not vals:
        return {"mean": None, "spread": None}
    return {"mean": round(sum(vals) / len(vals), 4), "spread": round(max(vals) - min(vals), 4)}


def _training_summary(rep: dict) -> dict:
    keep = ("kind", "seed", "train_size", "supervised_size", "val_size", "epochs_run", "best_val_hsr", "seconds")
    out = {k: rep[k] for k in keep if k in rep}
    rl = rep.get("reinforce") or {}
    out["reinforce"] = {k: rl[k] for k in ("steps", "val_hsr_before", "val_hsr_after", "kept") if k in rl}
    return out
