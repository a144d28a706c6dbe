"""Stages that render or simulate: vision (Table 5), inferred-attribute rows, symbolic-vs-physical agreement."""
from __future__ import annotations

import json

from .context import Context
from .stages import REFERENCE, evaluate, learned_models, stage

SPLITS_RENDERED = ("train", "val", "test", "benchmark")


def _vision_ckpt(ctx: Context):
    return ctx.ckpt / "vision.pt"


@stage("vision", needs=("generate",), code=("v2a_sim/vision", "v2a_sim/sim", "assets"),
       artefacts=lambda ctx: [_vision_ckpt(ctx)])
def vision(ctx: Context) -> dict:
    w, h = ctx.settings.render_size
    for split in SPLITS_RENDERED:
        ctx.v2a("render", "--data", ctx.data, "--split", split, "--width", w, "--height", h,
                "--workers", ctx.workers)
    ctx.v2a("vision", "train", "--data", ctx.data, "--out", _vision_ckpt(ctx),
            "--config", ctx.settings.vision_config, "--seed", ctx.settings.seed)
    table = ctx.stage_dir("vision") / "table5.json"
    ctx.v2a("vision", "eval", "--data", ctx.data, "--ckpt", _vision_ckpt(ctx),
            "--splits", ",".join(ctx.settings.eval_splits), "--json", table)
    return {"table5": json.loads(table.read_text().splitlines()[0])}


@stage("inferred", needs=("vision", "learned"), code=("v2a_sim/vision", "models", "v2a_sim/evaluation"))
def inferred(ctx: Context) -> dict:
    rows = {}
    model = ctx.ckpt / f"mam-s{ctx.settings.mam_seeds[0]}.pt"
    for split in ctx.settings.eval_splits:
        scenes = ctx.work / "inferred" / split / "scenes.jsonl"
        scenes.parent.mkdir(parents=True, exist_ok=True)
        ctx.v2a("vision", "infer", "--ckpt", _vision_ckpt(ctx), "--data", ctx.data, "--split", split,
                "--out", scenes)
        preds = ctx.preds / f"mam-inferred-{split}.jsonl"
        ctx.v2a("predict", "--model", model, "--data", ctx.data, "--split", split, "--scenes", scenes,
                "--out", preds)
        rows[f"mam-s{ctx.settings.mam_seeds[0]}, inferred attributes ({split})"] = evaluate(
            ctx, split, preds, f"mam-inferred-{split}", "inferred")
    return {"rows": rows}


@stage("agreement", needs=("generate",), code=("engine", "v2a_sim/control", "v2a_sim/sim", "assets"))
def agreement(ctx: Context) -> dict:
    out = {}
    for split in ctx.settings.eval_splits:
        args = ["compare", "--data", ctx.data, "--split", split, "--corrupt", 1, "--workers", ctx.workers,
                "--out", ctx.stage_dir("agreement") / split, "--quiet"]
        if ctx.settings.compare_limit:
            args += ["--limit", ctx.settings.compare_limit]
        rep = ctx.v2a(*args)
        out[split] = {k: rep.get(k) for k in ("gt", "corrupt", "agreement_gt", "agreement_corrupt",
                                              "physical_failures_gt", "median_wall_s_gt")}
    return out


@stage("physical", needs=("baselines", "learned"),
       code=("engine", "v2a_sim/control", "v2a_sim/sim", "v2a_sim/evaluation", "assets"))
def physical(ctx: Context) -> dict:
    """Every reference and learned prediction file executed in the twin: both metric sets per row."""
    rows = {}
    cache = ctx.work / "physical_cache.jsonl"
    labels = [k for k in REFERENCE if k != "random"] + [label for label, _, _ in learned_models(ctx)]
    out = ctx.stage_dir("physical")
    for split in ctx.settings.eval_splits:
        for label in labels:
            rep = ctx.v2a("evaluate", "--data", ctx.data, "--split", split, "--predictions",
                          ctx.preds / f"{label}-{split}.jsonl", "--physical", "--workers", ctx.workers,
                          "--cache", cache, "--json", out / f"{label}-{split}.json",
                          "--out", out / f"{label}-{split}.md", "--plot", out / f"{label}-{split}.png", "--quiet")
            rows[f"{label} ({split})"] = {"symbolic": rep["symbolic"], "physical": rep["physical"],
                                          "agreement_valid_rolled_out": rep["agreement"]["valid_rolled_out"],
                                          "rollouts": rep["rollouts"]["n"]}
    return {"rows": rows}
