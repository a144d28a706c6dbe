"""Why REINFORCE helps or hurts MAM: the same supervised weights, one REINFORCE pass per variant.

    python tools/reinforce_study.py --data DIR [--seeds 0] [--config paper_small] [--variants a,b] [--work DIR]

Each seed's supervised model is trained once (cached under --work) and every variant
starts from a copy of it, so the variants differ only in their REINFORCE settings.
Prints one JSON line: per seed and variant, val HSR / VSR / ISR before and after (on the
config's val subset, which the keep-or-revert decision reads), the mean advantage given
to right INVALID answers (negative: the update pushes the policy away from them), and
the full test split's HSR of the weights kept.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

VARIANTS = {  # REINFORCE settings over the config's; "paper25" is the paper-style reward ratio
    "paper25": {"reward_valid": 5.0, "reward_invalid": 0.2, "rl_baseline": "batch"},
    "equal": {"reward_valid": 1.0, "reward_invalid": 1.0, "rl_baseline": "batch"},
    "equal_greedy": {"reward_valid": 1.0, "reward_invalid": 1.0, "rl_baseline": "greedy"},
    "equal_greedy_anchor": {"reward_valid": 1.0, "reward_invalid": 1.0, "rl_baseline": "greedy",
                            "rl_sup_weight": 0.5},
    "hsr_greedy": {"rl_reward": "hsr", "rl_baseline": "greedy"},
    "hsr_greedy_anchor": {"rl_reward": "hsr", "rl_baseline": "greedy", "rl_sup_weight": 0.5},
}


def supervised_model(kind, data_dir, cfg, seed, work: Path):
    from models import bundle, train
    path = work / f"{kind}-sup-s{seed}.pt"
    setup = train.prepare(kind, data_dir, cfg, seed)
    if path.exists():
        setup.bundle.net.load_state_dict(bundle.load(path).net.state_dict())
        return setup
    t0 = time.time()
    info = train.supervised(setup.bundle, setup.sup, setup.val, cfg, seed, time.time() + cfg["time_limit_s"])
    info["seconds"] = round(time.time() - t0, 1)
    bundle.save(setup.bundle, path, extra=json.loads(json.dumps({"supervised": info})))
    return setup


def run_variant(setup, cfg, variant: str, seed: int, test) -> dict:
    import copy

    from models import train
    state = copy.deepcopy(setup.bundle.net.state_dict())
    vcfg = dict(cfg, **VARIANTS[variant])
    rl = train.reinforce(setup.bundle, setup.train_all, setup.val, vcfg, seed, time.time() + 3600, setup.sup)
    out = {k: rl[k] for k in ("steps", "mean_reward", "right_invalid_mean_advantage", "reward_weights_end", "kept",
                             "seconds")}
    out["val_before"], out["val_after"] = _r(rl["val_before"]), _r(rl["val_after"])
    out["test_kept"] = _r(train.scores(test, setup.bundle.predict(test))) if test else None
    setup.bundle.net.load_state_dict(state)
    return out


def _r(s: dict) -> dict:
    return {k: round(v, 4) for k, v in s.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", required=True)
    ap.add_argument("--kind", default="mam")
    ap.add_argument("--config", default="paper_small")
    ap.add_argument("--seeds", default="0")
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--work", default="out/reinforce")
    ap.add_argument("--no-test", action="store_true", help="skip the test split's scores")
    a = ap.parse_args(argv)
    import torch

    from models import configs, data
    torch.set_num_threads(1)
    cfg = configs.get(a.config)
    work = Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    test = None if a.no_test else data.load(a.data, "test")
    res = {}
    for seed in [int(s) for s in a.seeds.split(",")]:
        setup = supervised_model(a.kind, a.data, cfg, seed, work)
        res[seed] = {"supervised_test": _r(train_scores(setup, test)) if test else None}
        for v in a.variants.split(","):
            res[seed][v] = run_variant(setup, cfg, v, seed, test)
            print(json.dumps({"seed": seed, "variant": v, **res[seed][v]}), file=sys.stderr, flush=True)
    print(json.dumps({"benchmark": "reinforce", "kind": a.kind, "config": a.config, "results": res}))
    return 0


def train_scores(setup, items):
    from models import train
    return train.scores(items, setup.bundle.predict(items))


if __name__ == "__main__":
    sys.exit(main())
