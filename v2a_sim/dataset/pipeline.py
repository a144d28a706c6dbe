"""The generation pipeline: presets, chunks, workers, shards, resume, assembly.

A split is cut into fixed chunks of scenes (the chunk size belongs to the
preset, never to the worker count). A chunk is made by one process from
per-scene RNGs and a chunk-local :class:`Balancer`, so the bytes are the same
whatever ``--workers``. Each finished chunk is written as shard files under
``DIR/.partial/`` (temp file + ``os.replace``, a ``.done`` marker last); a
restarted run skips finished chunks. When every chunk is done the shards are
concatenated in order into ``DIR/<split>/*.jsonl`` (atomically) and
``DIR/dataset.json`` is written last.
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import NamedTuple

from engine.errors import V2AError
from v2a_sim.files import atomic_path, atomic_write

from . import instructions as ins
from . import scenes

VERSION = "1.0"
SPLITS = ("train", "val", "test", "benchmark")
PER_SCENE = 9.5  # 9 or 10 instructions a scene, as in the paper's Table 3


class Preset(NamedTuple):
    instructions: dict  # split -> number of instructions
    chunk: int  # scenes per chunk
    close_share: float  # share of scenes drawn with a close neighbour pair


PRESETS = {
    "paper": Preset({"train": 99876, "val": 14987, "test": 14994, "benchmark": 14992}, 100, 0.35),
    "small": Preset({"train": 475, "val": 238, "test": 238, "benchmark": 238}, 25, 0.35),
    "medium": Preset({"train": 4750, "val": 950, "test": 950, "benchmark": 950}, 100, 0.35),
    "tiny": Preset({"train": 95, "val": 48, "test": 48, "benchmark": 48}, 5, 0.35),
}


class Job(NamedTuple):
    split: str
    chunk: int
    first: int  # first scene index
    stop: int  # one past the last scene index


def layout(total: int) -> tuple:
    """(scenes, extra): scene k holds 9 instructions, 10 when it is one of the extra."""
    n = max(1, round(total / PER_SCENE))
    return n, total - 9 * n


def per_scene(k: int, n: int, extra: int) -> int:
    return 9 + ((k + 1) * extra // n - k * extra // n)


def offset(k: int, n: int, extra: int) -> int:
    """Index of scene k's first instruction in its split."""
    return 9 * k + k * extra // n


def jobs(preset: Preset) -> list:
    out = []
    for split in SPLITS:
        n, _ = layout(preset.instructions[split])
        out += [Job(split, c, f, min(f + preset.chunk, n)) for c, f in enumerate(range(0, n, preset.chunk))]
    return out


def make_chunk(seed: int, preset: Preset, job: Job) -> dict:
    """Scene and instruction lines of one chunk, with its statistics."""
    n, extra = layout(preset.instructions[job.split])
    bal = ins.Balancer()
    scene_lines, instr_lines = [], []
    stats = {"scenes": 0, "instructions": 0, "valid": 0, "close_scenes": 0, "target_close": 0,
             "avoid_plans": 0, "unproven": 0, "timeouts": 0, "resampled": 0}
    for k in range(job.first, job.stop):
        want = per_scene(k, n, extra)
        sampled, made, work = _scene(seed, preset, job.split, k, want, bal, stats)
        focus = {x for pair in sampled.close_pairs for x in pair}
        base = offset(k, n, extra)
        for j, rec in enumerate(made):
            instr_lines.append(json.dumps({"id": f"{job.split}-{base + j:07d}", "split": job.split,
                                           "scene_index": k, **rec}))
        scene_lines.append(json.dumps(sampled.record))
        stats["scenes"] += 1
        stats["instructions"] += len(made)
        stats["valid"] += sum(r["valid"] for r in made)
        stats["close_scenes"] += bool(sampled.close_pairs)
        stats["target_close"] += any(x in focus for r in made for x in r["targets"])
        stats["avoid_plans"] += sum(any(t.startswith("avoid::") for t in r["gt_plan"]) for r in made)
        stats["unproven"] += work.unproven + work.timeouts
        stats["timeouts"] += work.timeouts
    return {"scenes": scene_lines, "instructions": instr_lines, "stats": stats}


def _scene(seed, preset, split, k, want, bal, stats):
    close = scenes.rng_for(seed, split, k, salt="close").random() < preset.close_share
    for attempt in range(20):
        rng = scenes.rng_for(seed, split, k, attempt, salt="lang")
        tpl, v = bal.lagging(rng)
        table = ins.rule_table(split)[tpl.task][v]
        seeds = rng.choice(table) if table and rng.random() < 0.5 else ()
        if seeds and "plural" in tpl.refs:  # a namesake, so "the red one of the mugs" can exist
            seeds = seeds + (scenes.namesake(split, seeds[tpl.refs.index("plural")][0], rng),)
        sampled = scenes.sample(seed, split, k, close, seeds, first_attempt=attempt * 50)
        record = dict(sampled.record)
        record["relationships"] = scene_rel(record)
        sampled = sampled._replace(record=record)
        work = ins.SceneWork(record, frozenset(x for p in sampled.close_pairs for x in p), rng)
        trial = bal.copy()
        made = ins.fill_scene(work, want, trial)
        if made is not None:
            bal.__dict__.update(trial.__dict__)
            return sampled, made, work
        stats["resampled"] += 1
    raise RuntimeError(f"scene {split} {k}: no scene could hold {want} instructions")


def scene_rel(record: dict) -> dict:
    from engine import scene as scene_mod
    return scene_mod.from_record(record).relationships()


# ---------------------------------------------------------------- files
def write_atomic(path: Path, text: str) -> None:
    atomic_write(path, text, fsync=True)


def shard_paths(partial: Path, job: Job) -> tuple:
    stem = f"{job.split}-{job.chunk:05d}"
    return partial / f"{stem}.scenes.jsonl", partial / f"{stem}.instructions.jsonl", partial / f"{stem}.done"


def run_job(args) -> tuple:
    seed, preset_name, partial, job = args
    out = make_chunk(seed, PRESETS[preset_name], job)
    s_path, i_path, done = shard_paths(Path(partial), job)
    write_atomic(s_path, "".join(line + "\n" for line in out["scenes"]))
    write_atomic(i_path, "".join(line + "\n" for line in out["instructions"]))
    write_atomic(done, json.dumps(out["stats"]))
    return job, out["stats"]


def config(seed: int, preset: str) -> dict:
    """What makes a dataset this one: a dataset made with another catalogue version (other
    affordances, so other labels and scenes) is never resumed or taken for it."""
    from engine import catalogue
    return {"version": VERSION, "seed": seed, "preset": preset, "catalogue": catalogue.load().version}


def prepare(out: Path, seed: int, preset: str) -> Path | None:
    """The shard folder to fill, or None when DIR already holds this very dataset."""
    want = config(seed, preset)
    meta = out / "dataset.json"
    if meta.exists():
        have = json.loads(meta.read_text())
        if {k: have.get(k) for k in want} == want:
            return None
        raise V2AError(f"{out} already holds a dataset (seed {have.get('seed')}, preset "
                       f"{have.get('preset')}, catalogue version {have.get('catalogue', 1)}); choose another --out")
    partial = out / ".partial"
    partial.mkdir(parents=True, exist_ok=True)
    cfg = partial / "config.json"
    if cfg.exists() and json.loads(cfg.read_text()) != want:
        raise V2AError(f"{out} holds an unfinished run with other settings ({cfg.read_text().strip()}); "
                       "finish it with those settings or choose another --out")
    write_atomic(cfg, json.dumps(want))
    return partial


def assemble(out: Path, partial: Path, seed: int, preset_name: str) -> dict:
    """Concatenate the shards in order, then write dataset.json; returns its content."""
    preset = PRESETS[preset_name]
    totals: dict = {}
    counts = {}
    for split in SPLITS:
        (out / split).mkdir(parents=True, exist_ok=True)
        mine = [j for j in jobs(preset) if j.split == split]
        for kind, pos in (("scenes", 0), ("instructions", 1)):
            dest = out / split / f"{kind}.jsonl"
            with atomic_path(dest, ".jsonl") as tmp, open(tmp, "w") as f:
                for j in mine:
                    with open(shard_paths(partial, j)[pos]) as src:
                        shutil.copyfileobj(src, f)
        st = [json.loads(shard_paths(partial, j)[2].read_text()) for j in mine]
        merged = {k: sum(s[k] for s in st) for k in st[0]}
        counts[split] = {"scenes": merged["scenes"], "instructions": merged["instructions"], "valid": merged["valid"]}
        for k, v in merged.items():
            totals[k] = totals.get(k, 0) + v
    meta = dict(config(seed, preset_name), counts=counts,
                close_neighbour_share=round(totals["target_close"] / totals["scenes"], 4),
                close_scene_share=round(totals["close_scenes"] / totals["scenes"], 4),
                close_share_drawn=preset.close_share,
                avoid_share_valid=round(totals["avoid_plans"] / max(1, totals["valid"]), 4),
                unproven_skipped=totals["unproven"], planner_timeouts=totals["timeouts"],
                scenes_resampled=totals["resampled"],
                templates=77, tasks=22, instructions_per_scene=PER_SCENE)
    write_atomic(out / "dataset.json", json.dumps(meta, indent=1) + "\n")
    shutil.rmtree(partial, ignore_errors=True)
    return meta
