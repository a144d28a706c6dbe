"""``v2a evaluate``: the paper's metrics for a predictions file on one split."""
from __future__ import annotations

from engine.errors import V2AError

from ._common import add_backend_args, emit, out_file


def register(sub) -> None:
    p = sub.add_parser("evaluate", help="score predictions on a split (SR, VSR, ISR, HSR, E_score, A_acc)")
    p.add_argument("--data", required=True, metavar="DIR", help="dataset directory (v2a generate --out)")
    p.add_argument("--split", required=True, metavar="S", help="train, val, test or benchmark")
    p.add_argument("--predictions", required=True, metavar="FILE", help='JSONL of {"id": ..., "plan": [...]}')
    p.add_argument("--out", metavar="REPORT.md", help="also write the report as a Markdown table")
    p.add_argument("--plot", metavar="FIG.png", help="also write the per-task bar chart (paper Figure 5)")
    p.add_argument("--strict", action="store_true",
                   help="exit 2 if any prediction is missing, unknown, duplicated or malformed")
    g = p.add_argument_group("physical evaluation (--physical): every plan also executed in the MuJoCo twin")
    g.add_argument("--physical", action="store_true",
                   help="roll every predicted plan out in the twin and report both verdicts side by side")
    g.add_argument("--workers", type=int, metavar="W",
                   help="worker processes, or Ray actors (default 1 locally, the cluster's CPUs on Ray)")
    add_backend_args(g)
    g.add_argument("--cache", metavar="FILE", help="rollout cache, JSONL (default ~/.cache/v2a/physical.jsonl)")
    g.add_argument("--no-cache", action="store_true", help="neither read nor write a rollout cache")
    g.add_argument("--json", metavar="REPORT.json", help="also write the report as JSON")
    g.add_argument("--videos", metavar="DIR", help="an mp4 of each of the first --max-videos disagreements")
    g.add_argument("--max-videos", type=int, default=5, metavar="M")
    g.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args) -> int:
    from v2a_sim.evaluation import metrics, report

    for option in ("out", "plot"):
        if getattr(args, option):
            out_file(getattr(args, option), f"--{option}")
    if args.physical:
        from v2a_sim.evaluation.physical import run_command
        return run_command(args)
    given = [f for f, v in (("--workers", args.workers), ("--backend", args.backend != "local"),
                            ("--address", args.address), ("--cache", args.cache), ("--no-cache", args.no_cache),
                            ("--json", args.json), ("--videos", args.videos)) if v]
    if given:
        raise V2AError(f"{', '.join(given)} only with --physical")

    r = metrics.evaluate_files(args.data, args.split, args.predictions)
    r["predictions"]["file"] = str(args.predictions)
    bad = metrics.problems(r)
    if args.strict and bad:
        raise V2AError("--strict: " + ", ".join(f"{n} {kind}" for kind, n in bad) + " prediction(s)")
    if args.out:
        report.write_text(args.out, report.markdown(r))
    if args.plot:
        report.plot(r, args.plot)
    emit(r)
    return 0
