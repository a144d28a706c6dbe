"""Dataset splits as tensors: reading, the supervised subset, batches.

Reading goes through ``v2a_sim.evaluation.data.load_split`` (one reader for
the whole project). The supervised subset follows the paper (section 6): a
share of train, uniform over templates, with a set valid-to-invalid ratio,
drawn deterministically from a seed.
"""
from __future__ import annotations

import random
from collections import defaultdict
from typing import NamedTuple

import torch

from engine.errors import V2AError

from .vocab import PAD


class Item(NamedTuple):
    q: dict  # the instruction record
    scene: dict  # the scene record the model reads (ground truth or inferred)


def load(data_dir, split: str, scenes_from: dict | None = None) -> list:
    """Items of one split; ``scenes_from`` (scene index -> record) replaces the file's scenes."""
    from v2a_sim.evaluation import data as ev_data
    s = ev_data.load_split(data_dir, split)
    scenes = scenes_from if scenes_from is not None else s.scenes
    out = []
    for q in s.instructions:
        rec = scenes.get(q["scene_index"])
        if rec is None:
            raise V2AError(f"{split}: instruction {q['id']} names scene {q['scene_index']}, which is missing")
        out.append(Item(q, rec))
    return out


def subset(items: list, size: int, valid_ratio: float, seed: int) -> list:
    """``size`` items, the same number per template, ``valid_ratio`` of each valid.

    A template or validity that runs short hands its quota to the others; the
    result is in a deterministic shuffled order.
    """
    rng = random.Random(seed)
    cells = defaultdict(list)
    for it in items:
        cells[(it.q["template_id"], bool(it.q["valid"]))].append(it)
    for k in sorted(cells):
        rng.shuffle(cells[k])
    tids = sorted({t for t, _ in cells})
    chosen = []
    quota = _quotas(size, tids, rng)
    for t in tids:
        nv = round(quota[t] * valid_ratio)
        got = _take(cells, (t, True), nv) + _take(cells, (t, False), quota[t] - nv)
        got += _take(cells, (t, True), quota[t] - len(got))  # the other validity fills in
        got += _take(cells, (t, False), quota[t] - len(got))
        chosen += got
    short = size - len(chosen)
    rest = [it for k in sorted(cells) for it in cells[k]]
    rng.shuffle(rest)
    chosen += rest[:max(0, short)]
    rng.shuffle(chosen)
    return chosen


def _quotas(size: int, tids: list, rng: random.Random) -> dict:
    base, extra = divmod(size, max(1, len(tids)))
    lucky = set(rng.sample(tids, extra)) if tids else set()
    return {t: base + (t in lucky) for t in tids}


def _take(cells: dict, key, n: int) -> list:
    if n <= 0:
        return []
    got = cells[key][:n]
    cells[key] = cells[key][n:]
    return got


def pad(seqs: list, value: int = PAD) -> tuple:
    """(B x L long tensor, lengths tensor) of integer sequences."""
    lens = torch.tensor([len(s) for s in seqs], dtype=torch.long)
    out = torch.full((len(seqs), max(1, int(lens.max()))), value, dtype=torch.long)
    for b, s in enumerate(seqs):
        out[b, :len(s)] = torch.tensor(s, dtype=torch.long)
    return out, lens


def pad_scenes(vecs: list, dim: int | None = None) -> tuple:
    """(B x N x D float tensor, object counts) of per-object attribute vectors. A scene with
    no objects (an inferred scene where nothing was detected) has count 0 and one zero slot,
    which the networks mask; ``dim`` is needed only when every scene of the batch is empty."""
    n = torch.tensor([len(v) for v in vecs], dtype=torch.long)
    dim = next((len(v[0]) for v in vecs if v), dim or 0)
    out = torch.zeros((len(vecs), max(1, int(n.max())), dim))
    for b, v in enumerate(vecs):
        if v:
            out[b, :len(v)] = torch.tensor(v, dtype=torch.float32)
    return out, n


class Batch(NamedTuple):
    items: list
    text: torch.Tensor
    text_len: torch.Tensor
    scene: torch.Tensor
    n_obj: torch.Tensor
    target: torch.Tensor | None  # B x T, <eos>-terminated, PAD beyond


def batches(items: list, encode, size: int, shuffle_seed: int | None = None, scene_dim: int | None = None) -> list:
    """Batches of ``size``; ``encode(item) -> (text ids, scene vectors, target ids | None)``."""
    order = list(range(len(items)))
    if shuffle_seed is not None:
        random.Random(shuffle_seed).shuffle(order)
    out = []
    for k in range(0, len(order), size):
        chunk = [items[i] for i in order[k:k + size]]
        enc = [encode(it) for it in chunk]
        text, tl = pad([e[0] for e in enc])
        scene, n = pad_scenes([e[1] for e in enc], scene_dim)
        tgt = pad([e[2] for e in enc])[0] if enc[0][2] is not None else None
        out.append(Batch(chunk, text, tl, scene, n, tgt))
    return out
