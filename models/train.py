"""Training as the paper does: supervised NLL with early stopping, then REINFORCE.

Supervised: Adam at ``lr`` on the template-uniform subset (``models.data.subset``),
one pass an epoch in a seeded order; after each epoch the val NLL is computed and
the model decodes val for the engine to score (HSR); the epoch with the best HSR
(NLL breaking ties) is kept, and training stops after ``patience`` epochs
without a better val NLL.

REINFORCE (``text_lstm`` and ``mam``): plans sampled from the policy on all
of train, judged by the engine (``reward_valid`` for a valid instruction the
plan completes, ``reward_invalid`` for an ``INVALID`` on an invalid one, 0
otherwise), the batch mean as the baseline, Adam at ``rl_lr``. The log gives
the engine's reward throughput (rewards computed per second of checking).
The neuro-symbolic kind has no plan to sample (its planner is exact), so it
stops after the supervised phase.
"""
from __future__ import annotations

import copy
import sys
import time
from typing import NamedTuple

import torch

from engine import checker, scene as scene_mod
from engine.world import World

from . import data, decode
from .symbolic import Timeout, guarded
from .bundle import Bundle


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


class Judge:
    """Engine verdicts on predicted plans, one World per scene (ground truth)."""

    def __init__(self):
        self.worlds = {}
        self.calls, self.seconds, self.timeouts = 0, 0.0, 0

    def world(self, rec: dict) -> World:
        key = id(rec)
        if key not in self.worlds:
            self.worlds[key] = (rec, World(scene_mod.from_record(rec)))
        return self.worlds[key][1]

    def success(self, item, plan: list) -> bool:
        t0 = time.perf_counter()
        q = item.q
        if not q["valid"]:
            ok = plan == ["INVALID"]
        else:
            try:
                ok = plan != ["INVALID"] and guarded(checker.check, self.world(item.scene), plan, q["task"],
                                                     q["targets"], q["params"]).success
            except Timeout:  # the engine's support-cycle loop: judged a failure
                ok = False
                self.timeouts += 1
        self.calls += 1
        self.seconds += time.perf_counter() - t0
        return ok

    def rate(self) -> float:
        return self.calls / self.seconds if self.seconds else 0.0


def scores(items: list, plans: list, judge: Judge | None = None) -> dict:
    """SR, VSR, ISR, HSR (fractions) of plans on items, judged by the engine."""
    judge = judge or Judge()
    ok = [judge.success(it, p) for it, p in zip(items, plans)]
    v = [o for o, it in zip(ok, items) if it.q["valid"]]
    i = [o for o, it in zip(ok, items) if not it.q["valid"]]
    vsr, isr = (sum(v) / len(v) if v else 0.0), (sum(i) / len(i) if i else 0.0)
    hsr = 2 * vsr * isr / (vsr + isr) if vsr + isr else 0.0
    return {"sr": sum(ok) / max(1, len(ok)), "vsr": vsr, "isr": isr, "hsr": hsr}


def val_nll(b: Bundle, val: list) -> float:
    b.net.eval()
    with torch.no_grad():
        bts = data.batches(val, b.encode, 128)
        return sum(decode.nll(b.net, bt, b.mask).item() * len(bt.items) for bt in bts) / max(1, len(val))


def supervised(b: Bundle, train: list, val: list, cfg: dict, seed: int, deadline: float) -> dict:
    """Stops when val NLL has not improved for ``patience`` epochs; keeps the epoch with
    the best val HSR (val NLL breaking ties, as HSR sits at 0 until valid plans appear)."""
    opt = torch.optim.Adam(b.net.parameters(), lr=cfg["lr"])
    best, best_state, best_nll, since, hist = None, None, float("inf"), 0, []
    for ep in range(cfg["epochs"]):
        b.net.train()
        t0, total, n = time.time(), 0.0, 0
        for bt in data.batches(train, b.encode, cfg["batch"], shuffle_seed=seed * 1000 + ep):
            loss = decode.nll(b.net, bt, b.mask)
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(b.net.parameters(), 5.0)
            opt.step()
            total, n = total + loss.item() * len(bt.items), n + len(bt.items)
        vl = val_nll(b, val)
        s = scores(val, b.predict(val))
        hist.append({"epoch": ep + 1, "loss": total / max(1, n), "val_nll": vl, **s,
                     "seconds": round(time.time() - t0, 1)})
        log(f"sup epoch {ep + 1}: loss {total / max(1, n):.4f} val nll {vl:.4f} HSR {s['hsr']:.3f} "
            f"(VSR {s['vsr']:.3f} ISR {s['isr']:.3f}) {time.time() - t0:.1f}s")
        key = (round(s["hsr"], 6), -vl)
        if best is None or key > best:
            best, best_state = key, copy.deepcopy(b.net.state_dict())
        best_nll, since = (vl, 0) if vl < best_nll else (best_nll, since + 1)
        if since >= cfg["patience"] or time.time() > deadline:
            break
    if best_state is not None:
        b.net.load_state_dict(best_state)
    return {"history": hist, "best_val_hsr": best[0] if best else 0.0,
            "best_epoch": max(range(len(hist)), key=lambda k: (round(hist[k]["hsr"], 6), -hist[k]["val_nll"])) + 1
            if hist else 0}


class ClassWeights:
    """The reward of a success, per class (valid, invalid).

    ``rl_reward`` ``fixed``: ``reward_valid`` / ``reward_invalid``. ``hsr``: the gradient of HSR in
    the two rates, dHSR/dVSR = 2 ISR^2 / (VSR + ISR)^2 and dHSR/dISR = 2 VSR^2 / (VSR + ISR)^2, at
    running estimates of VSR and ISR (started at val's, moved by each batch's sampled successes), so
    the expected reward climbs with HSR instead of trading one rate for the other."""

    DECAY = 0.98

    def __init__(self, cfg: dict, vsr: float, isr: float):
        self.mode, self.cfg = cfg.get("rl_reward", "fixed"), cfg
        self.v, self.i = vsr, isr

    def pair(self) -> tuple:
        if self.mode == "fixed":
            return self.cfg["reward_valid"], self.cfg["reward_invalid"]
        v, i = max(self.v, 0.02), max(self.i, 0.02)
        return 2 * i * i / (v + i) ** 2, 2 * v * v / (v + i) ** 2

    def update(self, items: list, ok: torch.Tensor) -> None:
        for cls, attr in ((True, "v"), (False, "i")):
            got = [float(o) for o, it in zip(ok.tolist(), items) if bool(it.q["valid"]) == cls]
            if got:
                setattr(self, attr, self.DECAY * getattr(self, attr) + (1 - self.DECAY) * sum(got) / len(got))


def successes(judge: Judge, items: list, plans: list) -> torch.Tensor:
    return torch.tensor([float(judge.success(it, p)) for it, p in zip(items, plans)])


def rewards(ok: torch.Tensor, items: list, w: ClassWeights) -> torch.Tensor:
    wv, wi = w.pair()
    return ok * torch.tensor([wv if it.q["valid"] else wi for it in items])


def baseline(b: Bundle, bt, r: torch.Tensor, judge: Judge, w: ClassWeights, cfg: dict) -> torch.Tensor:
    """What a sampled plan's reward is measured against: the batch mean (``batch``), or the reward
    of the policy's own greedy plan for the same instruction (``greedy``, self-critical)."""
    if cfg.get("rl_baseline", "batch") == "batch":
        return r.mean()
    with torch.no_grad():
        ids, _ = decode.run(b.net, bt, b.mask, cfg["max_len"], slots=b.slots())
    return rewards(successes(judge, bt.items, b.plans(ids, bt.items, {})), bt.items, w)


def anchor(b: Bundle, sup_batches: list, step: int, cfg: dict):
    """Supervised NLL on one batch of the supervised set, weighted ``rl_sup_weight`` (0: none)."""
    w = cfg.get("rl_sup_weight", 0.0)
    if not w or not sup_batches:
        return 0.0
    return w * decode.nll(b.net, sup_batches[step % len(sup_batches)], b.mask)


def reinforce(b: Bundle, train: list, val: list, cfg: dict, seed: int, deadline: float, sup: list = ()) -> dict:
    """REINFORCE on all of train; keeps the weights only if val HSR does not drop.

    Advantage = reward - baseline (``rl_baseline``); with ``rl_sup_weight`` > 0 each step also
    takes a supervised NLL step on the supervised set (an anchor to the pre-trained policy)."""
    before = scores(val, b.predict(val))
    keep = copy.deepcopy(b.net.state_dict())
    opt = torch.optim.Adam(b.net.parameters(), lr=cfg["rl_lr"])
    gen = torch.Generator().manual_seed(seed)
    sup_batches = data.batches(list(sup), b.encode, cfg["batch"], shuffle_seed=seed) if sup else []
    judge, steps, got, adv_inv, t_start = Judge(), 0, [], [], time.time()
    weights = ClassWeights(cfg, before["vsr"], before["isr"])
    for ep in range(cfg["rl_epochs"]):
        for bt in data.batches(train, b.encode, cfg["rl_batch"], shuffle_seed=seed * 7919 + ep):
            if time.time() > deadline:
                break
            b.net.train()
            ids, logp = decode.run(b.net, bt, b.mask, cfg["max_len"], sample=True, generator=gen)
            ok = successes(judge, bt.items, b.plans(ids, bt.items, {}))
            r = rewards(ok, bt.items, weights)
            adv = r - baseline(b, bt, r, judge, weights, cfg)
            weights.update(bt.items, ok)
            loss = -(adv * logp).mean() + anchor(b, sup_batches, steps, cfg)
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(b.net.parameters(), 5.0)
            opt.step()
            steps, got = steps + 1, got + r.tolist()
            adv_inv += [a for a, it, x in zip(adv.tolist(), bt.items, r.tolist()) if not it.q["valid"] and x > 0]
            if steps % 20 == 0:
                log(f"rl step {steps}: mean reward {sum(got[-20 * len(r):]) / (20 * len(r)):.3f} "
                    f"engine {judge.rate():.0f} rewards/s")
    after = scores(val, b.predict(val))
    kept = after["hsr"] >= before["hsr"]
    if not kept:
        b.net.load_state_dict(keep)
    log(f"rl: {steps} steps, val HSR {before['hsr']:.3f} -> {after['hsr']:.3f} ({'kept' if kept else 'reverted'}), "
        f"engine {judge.rate():.0f} rewards/s")
    return {"steps": steps, "samples": len(got), "mean_reward": sum(got) / max(1, len(got)),
            "engine_rewards_per_s": round(judge.rate(), 1), "reward_calls": judge.calls,
            "val_hsr_before": before["hsr"], "val_hsr_after": after["hsr"], "val_before": before, "val_after": after,
            "right_invalid_mean_advantage": sum(adv_inv) / len(adv_inv) if adv_inv else None,
            "reward_weights_end": [round(x, 4) for x in weights.pair()],
            "kept": kept, "seconds": round(time.time() - t_start, 1)}


class Setup(NamedTuple):
    bundle: Bundle
    train_all: list
    sup: list
    val: list


def prepare(kind: str, data_dir, cfg: dict, seed: int) -> Setup:
    """A new model and its data: all of train, the supervised subset, the (capped) val set."""
    torch.manual_seed(seed)
    train_all = data.load(data_dir, "train")
    val = data.load(data_dir, "val")
    val = data.subset(val, min(len(val), cfg["val_max"]), 0.5, seed) if len(val) > cfg["val_max"] else val
    size = min(cfg["sup_max"], max(1, round(cfg["sup_fraction"] * len(train_all))))
    sup = data.subset(train_all, size, cfg["valid_ratio"], seed)
    b = Bundle.new(kind, cfg, [it.q["instruction"] for it in train_all], [it.q["program"] for it in train_all])
    return Setup(b, train_all, sup, val)


def train(kind: str, data_dir, cfg: dict, seed: int) -> tuple:
    """Train one model; returns (bundle, info dict for the checkpoint)."""
    t0 = time.time()
    deadline = t0 + cfg["time_limit_s"]
    b, train_all, sup, val = prepare(kind, data_dir, cfg, seed)
    log(f"{kind}: {len(sup)} supervised of {len(train_all)} train, {len(val)} val, config {cfg['name']}")
    sup_deadline = deadline - (cfg["rl_share"] * cfg["time_limit_s"] if kind != "neuro_symbolic" else 0)
    info = {"kind": kind, "seed": seed, "data": str(data_dir), "train_size": len(train_all),
            "supervised_size": len(sup), "val_size": len(val),
            "supervised": supervised(b, sup, val, cfg, seed, sup_deadline)}
    if kind != "neuro_symbolic" and cfg["rl_epochs"] > 0:
        info["reinforce"] = reinforce(b, train_all, val, cfg, seed, deadline, sup)
    info["seconds"] = round(time.time() - t0, 1)
    return b, info
