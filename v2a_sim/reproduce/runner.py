"""Run the stages in order, skipping those whose inputs have not changed.

A stage's key is a hash of its settings, its upstream stages' keys, the
catalogue version and the bytes of the code it names, computed for every stage
before anything runs. A stage is fresh when ``results/NAME/<stage>/stage.json``
holds its key; it runs when it is not fresh, or when a stage after it must run
and needs large files of it that the work folder no longer has.
"""
from __future__ import annotations

import hashlib
import json
import sys
import time
from pathlib import Path
from typing import NamedTuple

from v2a_sim.files import atomic_write

from . import meta
from . import stages_sim  # noqa: F401  (registers the rendering and simulation stages)
from .context import Context
from .stages import STAGES, Stage


class Plan(NamedTuple):
    order: list   # stage names, upstream first
    keys: dict    # stage name -> key
    to_run: list  # the stages that will run, in order


def order(names=None) -> list:
    """Stage names with every upstream stage first (the registry's order otherwise)."""
    want = list(names or STAGES)
    seen: list = []

    def visit(n: str) -> None:
        for up in STAGES[n].needs:
            visit(up)
        if n not in seen:
            seen.append(n)
    for n in want:
        visit(n)
    return seen


def keys(ctx: Context, names: list, root: Path) -> dict:
    out: dict = {}
    for n in names:
        st: Stage = STAGES[n]
        blob = {"stage": n, "settings": ctx.settings.as_dict(), "up": [out[u] for u in st.needs],
                "catalogue": meta.catalogue_version(), "code": meta.code_digest(root, st.code)}
        out[n] = hashlib.sha256(json.dumps(blob, sort_keys=True).encode()).hexdigest()[:16]
    return out


def record(ctx: Context, name: str) -> dict | None:
    p = ctx.out / name / "stage.json"
    try:
        return json.loads(p.read_text())
    except (OSError, json.JSONDecodeError):
        return None


def plan(ctx: Context, names=None, root: Path | None = None) -> Plan:
    names = order(names)
    ks = keys(ctx, names, root or meta.source_root())
    run = {n for n in names if (record(ctx, n) or {}).get("key") != ks[n]}
    changed = True
    while changed:  # an upstream stage whose large files are gone reruns for the stages that need them
        changed = False
        for n in names:
            for up in STAGES[n].needs:
                if n in run and up not in run and not all(p.exists() for p in STAGES[up].artefacts(ctx)):
                    run.add(up)
                    changed = True
    return Plan(names, ks, [n for n in names if n in run])


def run(ctx: Context, names=None, log=sys.stderr) -> dict:
    p = plan(ctx, names)
    done = 0
    for n in p.order:
        if n not in p.to_run:
            print(f"[skip] {n}: inputs unchanged (key {p.keys[n]})", file=log, flush=True)
            continue
        left = p.to_run[done + 1:]
        print(f"[{done + 1}/{len(p.to_run)}] {n}: running; {_eta(ctx, n)}; stages left after it: "
              f"{', '.join(left) or 'none'}", file=log, flush=True)
        _run_stage(ctx, n, p.keys[n])
        done += 1
    summary = write_summary(ctx, p)
    print(f"summary: {ctx.out / 'summary.json'} ({done} stage(s) run, {len(p.order) - done} fresh)",
          file=log, flush=True)
    return summary


def _eta(ctx: Context, name: str) -> str:
    prev = record(ctx, name)
    return f"ETA {prev['wall_s']:.0f} s (its last run)" if prev and prev.get("wall_s") else "ETA unknown (first run)"


def _run_stage(ctx: Context, name: str, key: str) -> None:
    ctx.commands.clear()
    t0 = time.monotonic()
    figures = STAGES[name].run(ctx)
    rec = {"stage": name, "key": key, "wall_s": round(time.monotonic() - t0, 1), "figures": figures,
           "commands": list(ctx.commands)}
    atomic_write(ctx.stage_dir(name) / "stage.json", json.dumps(rec, indent=1) + "\n")


def write_summary(ctx: Context, p: Plan) -> dict:
    stages = {n: record(ctx, n) for n in p.order}
    summary = {"run": {**meta.run_meta(), "settings": ctx.settings.as_dict(), "work": str(ctx.work),
                       "wall_s": round(sum((s or {}).get("wall_s", 0) for s in stages.values()), 1)},
               "stages": {n: {k: s[k] for k in ("key", "wall_s", "figures", "commands")} for n, s in stages.items()
                          if s}}
    atomic_write(ctx.out / "summary.json", json.dumps(summary, indent=1) + "\n")
    from .summary import markdown
    atomic_write(ctx.out / "summary.md", markdown(summary))
    return summary
