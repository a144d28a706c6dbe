"""``v2a reproduce``: keys, skipping and resuming, on a registry of fake stages; the real chain is slow-marked."""
from __future__ import annotations

import io
import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from v2a_sim.reproduce import runner, settings
from v2a_sim.reproduce.context import Context
from v2a_sim.reproduce.stages import Stage


def _fake(calls: list) -> dict:
    def make(name):
        def run(ctx):
            calls.append(name)
            (ctx.work / f"{name}.bin").write_text(name)
            return {"value": len(calls)}
        return run
    art = lambda name: (lambda ctx: [ctx.work / f"{name}.bin"])  # noqa: E731
    return {"a": Stage("a", make("a"), (), ("pkg_a",), art("a")),
            "b": Stage("b", make("b"), ("a",), ("pkg_b",), art("b")),
            "c": Stage("c", make("c"), ("b",), ("pkg_c",), art("c"))}


@pytest.fixture
def fake(tmp_path, monkeypatch):
    calls: list = []
    monkeypatch.setattr(runner, "STAGES", _fake(calls))
    src = tmp_path / "src"
    for p in ("pkg_a", "pkg_b", "pkg_c"):
        (src / p).mkdir(parents=True)
        (src / p / "m.py").write_text(f"# {p}\n")
    monkeypatch.setattr(runner.meta, "source_root", lambda: src)
    work = tmp_path / "work"
    work.mkdir()
    ctx = Context(settings.get("small"), tmp_path / "results" / "small", work)
    ctx.out.mkdir(parents=True)
    return ctx, calls, src


def test_second_run_does_no_work(fake):
    ctx, calls, _ = fake
    runner.run(ctx, log=io.StringIO())
    assert calls == ["a", "b", "c"]
    runner.run(ctx, log=io.StringIO())
    assert calls == ["a", "b", "c"]
    summary = json.loads((ctx.out / "summary.json").read_text())
    assert set(summary["stages"]) == {"a", "b", "c"} and summary["run"]["catalogue"] >= 1


def test_code_change_reruns_that_stage_and_what_follows(fake):
    ctx, calls, src = fake
    runner.run(ctx, log=io.StringIO())
    (src / "pkg_b" / "m.py").write_text("# changed\n")
    assert runner.plan(ctx).to_run == ["b", "c"]


def test_settings_change_every_key():
    base = Context(settings.get("small"), Path("r"), Path("w"))
    other = Context(settings.get("small", seed=1), Path("r"), Path("w"))
    root = runner.meta.source_root()
    k1, k2 = runner.keys(base, runner.order(), root), runner.keys(other, runner.order(), root)
    assert all(k1[n] != k2[n] for n in k1)
    assert k1 == runner.keys(base, runner.order(), root)


def test_lost_artefacts_rerun_upstream_only_when_needed(fake):
    ctx, calls, src = fake
    runner.run(ctx, log=io.StringIO())
    (ctx.work / "a.bin").unlink()
    assert runner.plan(ctx).to_run == []  # nothing downstream needs a's files now
    (src / "pkg_c" / "m.py").write_text("# changed\n")
    assert runner.plan(ctx).to_run == ["c"]  # c needs b's files, which are there
    (ctx.work / "b.bin").unlink()
    assert runner.plan(ctx).to_run == ["a", "b", "c"]  # b reruns for c, and a for b


def test_a_failing_command_stops_with_its_message(tmp_path):
    from engine.errors import V2AError
    ctx = Context(settings.get("small"), tmp_path, tmp_path)
    with pytest.raises(V2AError, match="exit 2.*v2a stats"):
        ctx.v2a("stats", "--data", tmp_path / "missing")


def test_upstream_first_in_order():
    names = runner.order(["inferred"])
    assert names.index("generate") < names.index("learned") < names.index("inferred")
    assert names.index("vision") < names.index("inferred") and "agreement" not in names


def test_bad_input_exits_2(tmp_path):
    from v2a_sim.cli import main
    assert main(["reproduce", "--preset", "nope", "--out", str(tmp_path / "r")]) == 2
    assert main(["reproduce", "--preset", "small", "--out", str(tmp_path / "r"), "--stages", "nope"]) == 2
    assert main(["reproduce", "--preset", "small", "--out", str(tmp_path / "no" / "r")]) == 2


@pytest.mark.slow
def test_small_preset_end_to_end(tmp_path):
    """The whole chain on the small preset, then a second run that does nothing."""
    out, work = tmp_path / "small", tmp_path / "work"
    cmd = [sys.executable, "-m", "v2a_sim.cli", "reproduce", "--preset", "small", "--out", str(out),
           "--work", str(work), "--workers", "2"]
    subprocess.run(cmd, check=True, capture_output=True, timeout=900)
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["stages"]) == set(runner.order())
    t6 = summary["stages"]["baselines"]["figures"]["rows"]
    assert t6["oracle (test)"]["HSR"] == 1.0 and t6["invalid (test)"]["VSR"] == 0.0
    assert (out / "summary.md").read_text().count("|") > 20
    t0 = time.monotonic()
    again = subprocess.run(cmd, check=True, capture_output=True, text=True, timeout=120)
    assert time.monotonic() - t0 < 30 and "0 stage(s) run" in again.stderr
