"""Named training configurations (plain dicts, stored in every checkpoint).

``paper``: the paper's recipe at the paper preset's size: supervised on 3 %
of train (about 3,000 instructions of the 99,876), uniform over templates,
1:1 valid to invalid, Adam 1e-3, early stopping on val; then REINFORCE on
all of train at 1e-5; a 60-minute wall-clock budget on 2 cores.

``small``: the same recipe for the small and medium presets, whose trains are
too small for 3 % to mean anything: the supervised set is capped at the
*number* of instructions the paper's 3 % amounts to (3,000), which on the
medium preset is most of train. A 10-minute budget.

``paper_small``: ``small``'s sizes and 10-minute budget with the paper's
share: 3 % of train (at most 3,000). On the paper preset (train 99,876) that
is 2,996 instructions, the paper protocol at a size this machine trains in
minutes.

``tiny``: seconds, for tests.
"""
from __future__ import annotations

from engine.errors import V2AError

BASE = {
    "emb": 64, "hidden": 128, "proj": 128, "max_objects": 10, "max_len": 32,
    "scene_source": "gt", "factored": True,
    "sup_fraction": 0.03, "sup_max": 3000, "valid_ratio": 0.5,
    "lr": 1e-3, "batch": 32, "epochs": 60, "patience": 5, "val_max": 1000,
    "rl_lr": 1e-5, "rl_batch": 64, "rl_epochs": 1,
    # REINFORCE's reward: "hsr" weighs each class's success by HSR's gradient in that class's rate (the
    # fixed 5.0 / 0.2 of "fixed" drove val ISR from 0.71 to 0.14; docs/models.md), against the policy's
    # own greedy plan ("greedy", self-critical; "batch": the batch mean)
    "rl_reward": "hsr", "rl_baseline": "greedy", "rl_sup_weight": 0.0, "reward_valid": 5.0, "reward_invalid": 0.2,
    "time_limit_s": 3600, "rl_share": 0.25,
}

CONFIGS = {
    "paper": dict(BASE),
    "small": dict(BASE, hidden=64, proj=64, sup_fraction=1.0, sup_max=3000, time_limit_s=600, epochs=40, patience=4,
                  val_max=500),
    "paper_small": dict(BASE, hidden=64, proj=64, sup_fraction=0.03, sup_max=3000, time_limit_s=600, epochs=40,
                        patience=4, val_max=500),
    "tiny": dict(BASE, emb=16, hidden=24, proj=24, sup_fraction=1.0, sup_max=200, epochs=3,
                 patience=3, batch=16, rl_batch=16, val_max=64, time_limit_s=60),
}


def get(name: str, **overrides) -> dict:
    if name not in CONFIGS:
        raise V2AError(f"unknown config {name!r}; valid: {', '.join(CONFIGS)}")
    cfg = dict(CONFIGS[name], name=name)
    cfg.update({k: v for k, v in overrides.items() if v is not None})
    return cfg
