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


def reinforce(b: Bundle, train: list, val: list, cfg: dict, seed: int, deadline: float) -> dict:
    """REINFORCE on all of train; keeps the weights only if val HSR does not drop."""
    before = scores(val, b.predict(val))["hsr"]
    keep = copy.deepcopy(b.net.state_dict())
    opt = torch.optim.Adam(b.net.parameters(), lr=cfg["rl_lr"])
    gen = torch.Generator().manual_seed(seed)
    judge, steps, rewards, t_start = Judge(), 0, [], time.time()
    for ep in range(cfg["rl_epochs"]):
        for bt in data.batches(train, b.encode, cfg["rl_batch"], shuffle_seed=seed * 7919 + ep):
            if time.time() > deadline:
                break
            b.net.train()
            ids, logp = decode.run(b.net, bt, b.mask, cfg["max_len"], sample=True, generator=gen)
            plans = b.plans(ids, bt.items, {})
            r = torch.tensor([(cfg["reward_valid"] if it.q["valid"] else cfg["reward_invalid"])
                              * judge.success(it, p) for it, p in zip(bt.items, plans)])
            loss = -((r - r.mean()) * logp).mean()
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(b.net.parameters(), 5.0)
            opt.step()
            steps, rewards = steps + 1, rewards + r.tolist()
            if steps % 20 == 0:
                log(f"rl step {steps}: mean reward {sum(rewards[-20 * len(r):]) / (20 * len(r)):.3f} "
                    f"engine {judge.rate():.0f} rewards/s")
    after = scores(val, b.predict(val))["hsr"]
    kept = after >= before
    if not kept:
        b.net.load_state_dict(keep)
    log(f"rl: {steps} steps, val HSR {before:.3f} -> {after:.3f} ({'kept' if kept else 'reverted'}), "
        f"engine {judge.rate():.0f} rewards/s")
    return {"steps": steps, "samples": len(rewards), "mean_reward": sum(rewards) / max(1, len(rewards)),
            "engine_rewards_per_s": round(judge.rate(), 1), "reward_calls": judge.calls,
            "val_hsr_before": before, "val_hsr_after": after, "kept": kept,
            "seconds": round(time.time() - t_start, 1)}


def train(kind: str, data_dir, cfg: dict, seed: int) -> tuple:
    """Train one model; returns (bundle, info dict for the checkpoint)."""
    torch.manual_seed(seed)
    t0 = time.time()
    deadline = t0 + cfg["time_limit_s"]
    train_all = data.load(data_dir, "train")
    val = data.load(data_dir, "val")
    val = data.subset(val, min(len(val), cfg["val_max"]), 0.5, seed) if len(val) > cfg["val_max"] else val
    size = min(cfg["sup_max"], max(1, round(cfg["sup_fraction"] * len(train_all))))
    sup = data.subset(train_all, size, cfg["valid_ratio"], seed)
    b = Bundle.new(kind, cfg, [it.q["instruction"] for it in train_all], [it.q["program"] for it in train_all])
    log(f"{kind}: {len(sup)} supervised of {len(train_all)} train, {len(val)} val, config {cfg['name']}")
    sup_deadline = deadline - (cfg["rl_share"] * cfg["time_limit_s"] if kind != "neuro_symbolic" else 0)
    info = {"kind": kind, "seed": seed, "data": str(data_dir), "train_size": len(train_all),
            "supervised_size": len(sup), "val_size": len(val),
            "supervised": supervised(b, sup, val, cfg, seed, sup_deadline)}
    if kind != "neuro_symbolic" and cfg["rl_epochs"] > 0:
        info["reinforce"] = reinforce(b, train_all, val, cfg, seed, deadline)
    info["seconds"] = round(time.time() - t0, 1)
    return b, info
