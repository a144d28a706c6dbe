"""One decoding loop for teacher forcing, greedy decoding and sampling.

``grammar`` masks tokens that can never be right at a step: <pad> and <bos> always
(and <unk> for programs), <eos> first; for plans also INVALID after the first token, and
<eos> forced right after a leading INVALID (INVALID is only ever the whole plan).
"""
from __future__ import annotations

import torch
import torch.nn.functional as F

from .nets import NEG
from .vocab import BOS, EOS, PAD, UNK


def grammar(invalid_id: int | None):
    """Plans (``invalid_id`` given) have no <unk>; program vocabularies do, masked here."""
    never = [PAD, BOS] if invalid_id is not None else [PAD, BOS, UNK]

    def mask(t: int, first: torch.Tensor | None, logits: torch.Tensor) -> torch.Tensor:
        logits = logits.clone()
        logits[:, never] = NEG
        if t == 0:
            logits[:, EOS] = NEG
        elif invalid_id is not None:
            logits[:, invalid_id] = NEG
            forced = first == invalid_id
            if bool(forced.any()):
                logits[forced] = NEG
                logits[forced, EOS] = 0.0
        return logits
    return mask


def nll(model, batch, mask) -> torch.Tensor:
    """Mean per-token negative log-likelihood of the batch targets (teacher forcing)."""
    st = model.start(batch)
    tgt = batch.target
    prev = torch.full((tgt.shape[0],), BOS, dtype=torch.long)
    losses = []
    for t in range(tgt.shape[1]):
        logits, st = model.step(st, prev)
        logits = mask(t, tgt[:, 0] if t else None, logits)
        losses.append(F.cross_entropy(logits, tgt[:, t], ignore_index=PAD, reduction="none"))
        prev = tgt[:, t].clamp(min=0)
    tok = torch.stack(losses, 1)
    return tok.sum() / (tgt != PAD).sum().clamp(min=1)


def factored_argmax(lp: torch.Tensor, slots: tuple | None) -> torch.Tensor:
    """Greedy over (kind, object): the object slots of a kind compete as one choice
    (their summed probability) with every fixed token, then the best object of the
    winning kind is taken. ``slots`` = (first slot id, objects per kind, kinds)."""
    if slots is None:
        return lp.argmax(-1)
    first, m, k = slots
    p = lp.exp()
    kinds = p[:, first:first + m * k].reshape(-1, k, m)
    scores = torch.cat([p[:, :first], kinds.sum(-1)], -1)
    best = scores.argmax(-1)
    obj = kinds.argmax(-1).gather(1, (best - first).clamp(min=0, max=k - 1)[:, None]).squeeze(1)
    return torch.where(best < first, best, first + (best - first) * m + obj)


def run(model, batch, mask, max_len: int, sample: bool = False, generator=None, slots=None) -> tuple:
    """Decode a batch: (ids B x T, summed log-prob per sequence B). Greedy unless ``sample``;
    greedy is over (kind, object) when ``slots`` is given (see ``factored_argmax``)."""
    st = model.start(batch)
    b = batch.text.shape[0]
    prev = torch.full((b,), BOS, dtype=torch.long)
    done = torch.zeros(b, dtype=torch.bool)
    first, out, logp = None, [], torch.zeros(b)
    for t in range(max_len):
        logits, st = model.step(st, prev)
        logits = mask(t, first, logits)
        if t == max_len - 1:  # the last step may only end the sequence
            logits = torch.full_like(logits, NEG)
            logits[:, EOS] = 0.0
        lp = F.log_softmax(logits, -1)
        nxt = torch.multinomial(lp.exp(), 1, generator=generator).squeeze(1) if sample else factored_argmax(lp, slots)
        nxt = torch.where(done, torch.full_like(nxt, EOS), nxt)
        logp = logp + torch.where(done, torch.zeros(b), lp.gather(1, nxt[:, None]).squeeze(1))
        out.append(nxt)
        first = nxt if t == 0 else first
        done = done | (nxt == EOS)
        prev = nxt
        if bool(done.all()):
            break
    return torch.stack(out, 1), logp
