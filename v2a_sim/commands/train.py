"""``v2a train``: train a learned baseline (Text LSTM, MAM, neuro-symbolic) on a dataset."""
from __future__ import annotations

import json
import sys

from ._common import emit, out_file


def register(sub) -> None:
    p = sub.add_parser("train", help="train text_lstm, mam or neuro_symbolic on a dataset")
    p.add_argument("--model", required=True, choices=("text_lstm", "mam", "neuro_symbolic"))
    p.add_argument("--data", required=True, metavar="DIR", help="dataset directory (v2a generate --out)")
    p.add_argument("--out", required=True, metavar="CKPT", help="checkpoint file to write")
    p.add_argument("--config", default="small", metavar="NAME",
                   help="paper, paper_small, small or tiny (default small; models/configs.py)")
    p.add_argument("--epochs", type=int, metavar="N", help="supervised epochs at most (default: the config's)")
    p.add_argument("--patience", type=int, metavar="N", help="epochs without a better val NLL before stopping")
    p.add_argument("--rl-epochs", type=int, metavar="N", help="REINFORCE passes over train (0 = none)")
    p.add_argument("--time-limit", type=float, metavar="S", help="wall-clock budget in seconds")
    p.add_argument("--seed", type=int, default=0, metavar="S")
    p.add_argument("--threads", type=int, default=1, metavar="T", help="torch threads, 1 or 2 (default 1)")
    p.set_defaults(func=run)


def run(args) -> int:
    from engine.errors import V2AError
    out_file(args.out, "--out")  # before training: a missing folder is an error, never created
    if args.epochs is not None and args.epochs < 1:
        raise V2AError(f"--epochs must be at least 1, got {args.epochs}")
    if args.threads not in (1, 2):
        raise V2AError(f"--threads must be 1 or 2, got {args.threads}")
    import torch
    from models import bundle, configs, train
    torch.set_num_threads(args.threads)
    cfg = configs.get(args.config, epochs=args.epochs, rl_epochs=args.rl_epochs, time_limit_s=args.time_limit,
                      patience=args.patience)
    b, info = train.train(args.model, args.data, cfg, args.seed)
    bundle.save(b, args.out, extra=json.loads(json.dumps(info)))
    print(f"wrote {args.out}", file=sys.stderr)
    emit({"checkpoint": str(args.out), **{k: v for k, v in info.items() if k != "supervised"},
          "best_val_hsr": info["supervised"]["best_val_hsr"],
          "epochs_run": len(info["supervised"]["history"])})
    return 0
