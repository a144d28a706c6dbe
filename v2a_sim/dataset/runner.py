"""Drive a generation run: pick the unfinished chunks, run them on K workers, assemble."""
from __future__ import annotations

import multiprocessing as mp
import signal
import sys
from pathlib import Path

from engine.errors import V2AError

from . import pipeline as pl


def generate(out, preset: str = "small", seed: int = 0, workers: int = 1, progress: bool = True,
             stop_after: int | None = None) -> dict | None:
    """Write the dataset to ``out``; returns dataset.json's content (None if stopped early).

    ``stop_after`` ends the run after that many chunks (to test resuming).
    """
    if preset not in pl.PRESETS:
        raise V2AError(f"unknown preset {preset!r}; valid: {', '.join(pl.PRESETS)}")
    if workers < 1:
        raise V2AError(f"--workers must be at least 1, got {workers}")
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise V2AError(f"--out {out} exists and is not a folder")
    partial = pl.prepare(out, seed, preset)
    if partial is None:
        import json
        return json.loads((out / "dataset.json").read_text())
    todo = [j for j in pl.jobs(pl.PRESETS[preset]) if not pl.shard_paths(partial, j)[2].exists()]
    if stop_after is not None:
        todo = todo[:stop_after]
    _run(todo, seed, preset, partial, workers, progress)
    if stop_after is not None and any(not pl.shard_paths(partial, j)[2].exists()
                                      for j in pl.jobs(pl.PRESETS[preset])):
        return None
    return pl.assemble(out, partial, seed, preset)


def cached(preset: str = "small", seed: int = 0) -> str:
    """A dataset generated once into the temporary directory (resumed if unfinished), one per
    preset, seed and catalogue version: what the benchmarks use without ``--data``."""
    import tempfile
    from engine import catalogue
    out = Path(tempfile.gettempdir()) / f"v2a_bench_{preset}_seed{seed}_catalogue{catalogue.load().version}"
    generate(out, preset=preset, seed=seed, workers=1, progress=True)
    return str(out)

def _worker_init() -> None:
    """Ctrl-C goes to the parent only; it ends the pool (finished chunks stay on disk)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run(todo, seed, preset, partial, workers, progress) -> None:
    from tqdm import tqdm
    total = sum(j.stop - j.first for j in todo)
    bar = tqdm(total=total, unit="scene", file=sys.stderr, disable=not progress, dynamic_ncols=True)
    args = [(seed, preset, str(partial), j) for j in todo]
    try:
        if workers == 1 or len(todo) <= 1:
            for a in args:
                job, _ = pl.run_job(a)
                bar.update(job.stop - job.first)
        else:
            ctx = mp.get_context("fork")
            with ctx.Pool(workers, initializer=_worker_init) as pool:
                for job, _ in pool.imap_unordered(pl.run_job, args):
                    bar.update(job.stop - job.first)
    finally:
        bar.close()
