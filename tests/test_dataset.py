"""The dataset generator on a small dataset made in a temporary folder."""
from __future__ import annotations

import json
import math
from collections import Counter
from pathlib import Path

import pytest

from engine import catalogue, checker, geometry, planner
from engine import scene as scene_mod
from engine.world import World
from v2a_sim.dataset import language, pipeline, programs, runner, scenes
from v2a_sim.dataset.instructions import VALID_ONLY_TASKS

SPLITS = pipeline.SPLITS


def lines(path: Path) -> list:
    return [json.loads(x) for x in path.read_text().splitlines()]


@pytest.fixture(scope="module")
def small(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("small")
    runner.generate(out, preset="small", seed=7, workers=1, progress=False)
    return out


@pytest.fixture(scope="module")
def data(small) -> dict:
    d = {}
    for s in SPLITS:
        scs = lines(small / s / "scenes.jsonl")
        d[s] = (scs, lines(small / s / "instructions.jsonl"))
    return d


def worlds(scs) -> dict:
    return {r["index"]: World(scene_mod.from_record(r)) for r in scs}


def test_counts_layout_and_ids(small, data):
    meta = json.loads((small / "dataset.json").read_text())
    assert meta["seed"] == 7 and meta["preset"] == "small"
    for s in SPLITS:
        scs, ins = data[s]
        want = pipeline.PRESETS["small"].instructions[s]
        assert len(ins) == want == meta["counts"][s]["instructions"]
        assert len(scs) == meta["counts"][s]["scenes"]
        assert sum(r["valid"] for r in ins) == meta["counts"][s]["valid"]
        assert [r["index"] for r in scs] == list(range(len(scs)))
        assert [r["id"] for r in ins] == [f"{s}-{k:07d}" for k in range(len(ins))]
        per = Counter(r["scene_index"] for r in ins)
        assert set(per) == set(range(len(scs))) and set(per.values()) <= {9, 10}
        assert 0.45 <= sum(r["valid"] for r in ins) / len(ins) <= 0.55
        assert all(r["split"] == s for r in scs + ins)


def test_scenes_are_on_the_table_without_overlap(data):
    cat = catalogue.load()
    for s in SPLITS:
        for r in data[s][0]:
            objs = r["objects"]
            assert 3 <= len(objs) <= 6
            polys = [scenes.footprint(o) for o in objs]
            assert all(scenes.on_table(p) for p in polys)
            assert all(geometry.gap(polys[i], polys[j]) > 0.0
                       for i in range(len(polys)) for j in range(i + 1, len(polys)))
            for o in objs:
                inst = cat.instances[o["file"]]
                w, x, y, z = o["orientation"]
                assert x == y == 0.0 and math.isclose(w * w + z * z, 1.0, abs_tol=1e-5)
                assert o["scale_factor"] in (0.6, 0.45)
                assert o["bbox"] == [round(e * o["scale_factor"], 5) for e in inst["extents"]]
                ok = [(v["material"], v["size"], cat.scale(v["scale"])) for v in inst["variants"]
                      if v["colour"] == o["colour"] or (v["colour"] == "palette" and o["colour"] in cat.palette)]
                assert (o["material"], o["size"], o["scale_factor"]) in ok
            assert r["relationships"] == scene_mod.from_record(r).relationships()


def test_benchmark_instances_are_disjoint_and_cover_every_category(data):
    cat = catalogue.load()
    seen = {s: {o["file"] for r in data[s][0] for o in r["objects"]} for s in SPLITS}
    others = seen["train"] | seen["val"] | seen["test"]
    assert not seen["benchmark"] & others
    assert all(cat.instances[k]["split"] == "benchmark" for k in seen["benchmark"])
    assert all(cat.instances[k]["split"] == "train" for k in others)
    assert {cat.instances[k]["category"] for k in seen["benchmark"]} == set(cat.categories)


def test_executor_recovers_every_target(data):
    for s in SPLITS:
        scs, ins = data[s]
        by_index = {r["index"]: scene_mod.from_record(r) for r in scs}
        for r in ins:
            ex = programs.execute(r["program"], by_index[r["scene_index"]])
            assert ex.task == r["task"] and list(ex.targets) == r["targets"] and ex.params == r["params"], r["id"]


def test_valid_plans_pass_the_checker_and_invalid_ones_are_proven(data):
    for s in SPLITS:
        scs, ins = data[s]
        ws = worlds(scs)
        for r in ins:
            w = ws[r["scene_index"]]
            v = checker.check(w, r["gt_plan"], r["task"], r["targets"], r["params"])
            assert v.success, (r["id"], v.message)
            p = planner.solve(w, r["task"], r["targets"], r["params"])
            assert r["valid"] == (p.plan is not None)
            if r["valid"]:
                assert r["gt_plan"] == p.plan
            else:
                assert r["gt_plan"] == ["INVALID"] and not p.reason.startswith("no plan of at most"), r["id"]


def test_every_template_and_task_appears_with_both_validities(data):
    tpls = language.templates()
    assert len(tpls) == 77 and sorted(t.id for t in tpls) == list(range(1, 78))
    per_task = Counter(t.task for t in tpls)
    assert len(per_task) == 22 and min(per_task.values()) >= 2
    assert all(len(t.texts) >= 3 for t in tpls)
    seen = Counter((r["template_id"], r["valid"]) for s in SPLITS for r in data[s][1])
    assert {r["task"] for s in SPLITS for r in data[s][1]} == set(per_task)
    for t in tpls:
        assert seen[(t.id, True)] > 0, t
        assert (seen[(t.id, False)] > 0) == (t.task not in VALID_ONLY_TASKS), t
    totals = Counter(r["template_id"] for s in SPLITS for r in data[s][1])
    assert max(totals.values()) <= 2.5 * min(totals.values())  # about uniform


def test_record_fields_match_the_agreed_format(data):
    keys = ["id", "split", "scene_index", "instruction", "task_id", "task", "template_id", "valid",
            "targets", "params", "program", "gt_plan"]
    scs, ins = data["train"]
    assert list(ins[0]) == keys
    assert list(scs[0]) == ["index", "split", "image_filename", "objects", "relationships"]
    assert scs[3]["image_filename"] == "train_000003.png"
    assert all(r["instruction"][0].isupper() and r["instruction"][-1] in ".?" for r in ins)
    assert all(r["program"][-1]["function"] == r["task"] for r in ins)
