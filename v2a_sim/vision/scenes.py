"""Scene-only splits for vision work (no instructions): ``v2a vision scenes``.

The vision networks need many rendered scenes and no instructions, so this
writes ``DIR/<split>/scenes.jsonl`` with the dataset generator's own scene
sampler (v2a_sim.dataset.scenes.sample: same catalogue pools per split, same
placement rules, the benchmark split from unseen instances) without running
the instruction generator.  A full ``v2a generate`` dataset works as well.
"""
from __future__ import annotations

import json
from pathlib import Path

from v2a_sim.files import atomic_write

CLOSE_SHARE = 0.35  # as the generator's presets


def split_records(seed: int, split: str, n: int) -> list:
    from engine import scene as scene_mod
    from v2a_sim.dataset import scenes
    out = []
    for k in range(n):
        close = scenes.rng_for(seed, split, k, salt="close").random() < CLOSE_SHARE
        rec = dict(scenes.sample(seed, split, k, close).record)
        rec["relationships"] = scene_mod.from_record(rec).relationships()
        out.append(rec)
    return out


def write(out, counts: dict, seed: int = 0) -> dict:
    """Write each split's scenes.jsonl atomically; returns {split: scenes}."""
    done = {}
    for split, n in counts.items():
        d = Path(out) / split
        d.mkdir(parents=True, exist_ok=True)
        atomic_write(d / "scenes.jsonl", "".join(json.dumps(r) + "\n" for r in split_records(seed, split, n)))
        done[split] = n
    return done
