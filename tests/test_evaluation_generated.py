"""End to end on a dataset written by ``v2a generate --preset small``."""
from __future__ import annotations

import importlib.util
import json

import pytest

from v2a_sim import cli

pytestmark = [pytest.mark.slow, pytest.mark.skipif(importlib.util.find_spec("v2a_sim.commands.generate") is None,
                                                   reason="v2a generate is not in this checkout yet")]


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    root = tmp_path_factory.mktemp("gen") / "data"
    assert cli.main(["generate", "--out", str(root), "--preset", "small", "--seed", "3"]) == 0
    return root


def evaluate(capsys, root, split, pred, *extra):
    rc = cli.main(["evaluate", "--data", str(root), "--split", split, "--predictions", str(pred), *extra])
    out, err = capsys.readouterr()
    assert rc == 0, err
    return json.loads(out)


@pytest.mark.parametrize("split", ["test", "benchmark"])
def test_baselines_on_a_generated_split(capsys, generated, tmp_path, split):
    scores = {}
    for kind in ("oracle", "invalid", "random", "blind-prior"):
        pred = tmp_path / f"{kind}.jsonl"
        assert cli.main(["baseline", "--data", str(generated), "--split", split, "--kind", kind,
                         "--out", str(pred)]) == 0
        capsys.readouterr()
        files = ["--out", str(tmp_path / "r.md"), "--plot", str(tmp_path / "f.png")] if kind == "oracle" else []
        scores[kind] = evaluate(capsys, generated, split, pred, "--strict", *files)
    assert (tmp_path / "f.png").stat().st_size > 0 and "| this run | 100.0 |" in (tmp_path / "r.md").read_text()
    o = scores["oracle"]
    assert [o[k] for k in ("SR", "VSR", "ISR", "HSR", "E_score", "A_acc")] == [1.0] * 6
    assert {t["task_id"] for t in o["per_task"]} == set(range(1, 23))
    assert len(o["per_template"]) == 77
    inv = scores["invalid"]
    assert inv["VSR"] == 0.0 and inv["ISR"] == 1.0 and inv["HSR"] == 0.0
    assert 0.4 < inv["SR"] < 0.6  # the generator's valid share is about one half
    assert scores["random"]["VSR"] < 0.05
    bp = scores["blind-prior"]
    assert 0.0 < bp["VSR"] < 0.5 and bp["ISR"] > 0.3  # blind: some luck on valid ones, priors on invalid


def test_validity_labels_agree_with_the_engine(generated):
    """evaluate trusts the `valid` label for INVALID answers; the engine's own judgement must agree."""
    from engine import checker, scene as scene_mod
    from engine.world import World
    from v2a_sim.evaluation import data
    split = data.load_split(generated, "test")
    worlds = {k: World(scene_mod.from_record(rec)) for k, rec in split.scenes.items()}
    for q in split.instructions:
        v = checker.check(worlds[q["scene_index"]], ["INVALID"], q["task"], q["targets"], q["params"])
        assert v.success == (not q["valid"]), q["id"]
