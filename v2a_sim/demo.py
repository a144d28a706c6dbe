"""`make demo`: the main job on built-in defaults, end to end, in out/demo/.

Each step is a real `v2a` command, printed before it runs, so a user can
rerun any of them by hand. Steps whose command this checkout does not have
are reported as skipped, never faked.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import sys
from pathlib import Path

from .cli import build, main as v2a


def _have(command: str) -> bool:
    sub = next(a for a in build()._actions if a.dest == "command")
    return command in sub.choices


SHOW = 600  # characters of each command's JSON shown; the whole of it goes to a file


def step(title: str, *args: str, log: Path | None = None) -> int:
    print(f"\n== {title}\n$ v2a {' '.join(args)}", flush=True)
    if not _have(args[0]):
        print(f"(skipped: this checkout has no `v2a {args[0]}` yet)")
        return 0
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = v2a(list(args))
    text = buf.getvalue()
    if log is not None:
        log.write_text(text)
    print(text if len(text) <= SHOW or log is None else f"{text[:SHOW]} ... (all of it in {log})")
    if rc:
        raise SystemExit(f"demo step failed with exit code {rc}: v2a {' '.join(args)}")
    return rc


def pick_example(data: Path) -> tuple:
    """The first valid hide_in / put_in test instruction, its scene written to a file."""
    scenes = [json.loads(x) for x in (data / "test" / "scenes.jsonl").read_text().splitlines()]
    by_index = {s["index"]: s for s in scenes}
    records = [json.loads(x) for x in (data / "test" / "instructions.jsonl").read_text().splitlines()]
    for want in ("hide_in", "put_in", "stack", "pick_up"):
        for r in records:
            if r["valid"] and r["task"] == want:
                return r, by_index[r["scene_index"]]
    raise SystemExit("demo: the test split has no valid instruction to show")


def data_dir(out: Path) -> Path:
    """The demo's dataset folder, named by catalogue version: a dataset an earlier demo made with
    another catalogue is left as it is (``v2a generate`` refuses to resume it) and a new one made."""
    from engine import catalogue
    return out / f"data_v{catalogue.load().version}"


def run(out: Path) -> None:
    data = data_dir(out)
    step("1. Generate a small dataset (resumes if already there)",
         "generate", "--out", str(data), "--preset", "small", "--seed", "0")
    step("2. Dataset statistics (PNG histogram beside the data)", "stats", "--data", str(data),
         log=out / "stats.json")
    rec, scene = pick_example(data)
    scene_file = out / "scene.json"
    scene_file.write_text(json.dumps(scene))
    targets = ",".join(str(t) for t in rec["targets"])
    params = [a for k, v in rec["params"].items() for a in ("--param", f"{k}={v}")]
    print(f"\nInstruction: {rec['instruction']!r} -> task {rec['task']} on objects {targets}")
    step("3. The engine's shortest plan", "plan", "--scene", str(scene_file), "--task", rec["task"],
         "--targets", targets, *params)
    broken = [t for t in rec["gt_plan"] if not t.startswith("avoid::")] + ["release"]
    step("4. The engine judges a broken plan", "check", "--scene", str(scene_file), "--task", rec["task"],
         "--targets", targets, *params, "--plan", " ".join(broken))
    for kind in ("oracle", "blind-prior"):
        pred = out / f"{kind}.jsonl"
        step(f"5. Baseline {kind} on the test split", "baseline", "--data", str(data), "--split", "test",
             "--kind", kind, "--out", str(pred))
        step(f"6. Evaluate {kind}", "evaluate", "--data", str(data), "--split", "test",
             "--predictions", str(pred), "--out", str(out / f"{kind}.md"),
             "--plot", str(out / f"{kind}.png"), log=out / f"{kind}_metrics.json")
    step("7. Render the example scene (RGB, depth, segmentation)", "render", "--scene", str(scene_file),
         "--out", str(out / "render"))
    step("8. Execute the ground-truth plan physically", "rollout", "--scene", str(scene_file),
         "--task", rec["task"], "--targets", targets, *params, "--plan", " ".join(rec["gt_plan"]),
         "--video", str(out / "rollout.mp4"), log=out / "rollout.json")
    print(f"\nDemo finished: everything is in {out}/")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m v2a_sim.demo", description=__doc__)
    p.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    run(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
