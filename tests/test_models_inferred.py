"""Plans on inferred scenes are mapped back to the ground-truth scene through ``gt_index``."""
from __future__ import annotations

import json

import pytest

from engine import checker, planner, scene as scene_mod
from engine.errors import V2AError
from engine.world import World
from models import fixture, inferred
from v2a_sim import cli
from v2a_sim.evaluation import data as ev_data, metrics


def _inferred(rec: dict, order: list, phantom: dict | None = None) -> dict:
    """An inferred-style record: the gt objects in ``order`` (gt_index set), then a phantom."""
    objs = [dict(rec["objects"][g], gt_index=g) for g in order]
    if phantom is not None:
        objs.append(dict(phantom, gt_index=None))
    return {"index": rec["index"], "inferred": True, "objects": objs}


def test_map_plan_tokens():
    rec = {"inferred": True, "objects": [{"gt_index": 2}, {"gt_index": 0}, {"gt_index": None}]}
    plan = ["avoid::1", "move::0", "move::down", "grasp::hard", "move::left", "move::2", "release"]
    assert inferred.map_plan(plan, rec, 3) == ["avoid::0", "move::2", "move::down", "grasp::hard",
                                               "move::left", "move::5", "release"]
    assert inferred.map_plan(["INVALID"], rec, 3) == ["INVALID"]
    assert inferred.map_plan(["move::7"], rec, 3) == ["move::10"]  # past the record: past the gt too
    assert inferred.phantom(["move::5"], 3) and not inferred.phantom(["move::2", "move::left"], 3)
    gt_order = {"objects": [{}, {}]}  # not marked inferred: already in ground-truth order
    assert inferred.map_plan(["move::1"], gt_order, 2) == ["move::1"]


def test_bad_gt_index_is_refused():
    with pytest.raises(V2AError, match="no gt_index"):
        inferred.index_map({"inferred": True, "objects": [{}]}, 1)
    with pytest.raises(V2AError, match="outside"):
        inferred.index_map({"inferred": True, "objects": [{"gt_index": 4}]}, 2)


def _valid_object_tasks(root):
    split = ev_data.load_split(root, "test")
    for q in split.instructions:
        if q["valid"] and any(t.startswith("move::") and t[6:].isdigit() for t in q["gt_plan"]):
            yield q, split.scenes[q["scene_index"]]


def test_planner_on_a_reordered_scene_succeeds_only_when_mapped(tmp_path):
    """The oracle model: plan on the inferred record (objects reversed), judge on the gt scene."""
    root = fixture.write(tmp_path / "ds", seed=3, scenes_per_split=6)
    mapped_ok, raw_ok, n = 0, 0, 0
    for q, rec in _valid_object_tasks(root):
        order = list(reversed(range(len(rec["objects"]))))
        inf = _inferred(rec, order)
        targets = [order.index(t) for t in q["targets"]]
        plan = planner.tokens_for(planner.solve(World(scene_mod.from_record(inf)), q["task"], targets, q["params"]))
        gt_world = World(scene_mod.from_record(rec))
        mapped = inferred.map_plan(plan, inf, len(rec["objects"]))
        mapped_ok += checker.check(gt_world, mapped, q["task"], q["targets"], q["params"]).success
        raw_ok += checker.check(gt_world, plan, q["task"], q["targets"], q["params"]).success
        n += 1
    assert n >= 10 and mapped_ok == n and raw_ok < n


def test_a_plan_at_a_phantom_detection_fails(tmp_path):
    root = fixture.write(tmp_path / "ds", seed=3, scenes_per_split=6)
    q, rec = next(_valid_object_tasks(root))
    n = len(rec["objects"])
    inf = _inferred(rec, list(range(n)), phantom=rec["objects"][q["targets"][0]])
    plan = [t.replace(f"move::{q['targets'][0]}", f"move::{n}") for t in q["gt_plan"]]  # reach for the phantom
    mapped = inferred.map_plan(plan, inf, n)
    assert inferred.phantom(mapped, n)
    v = checker.check(World(scene_mod.from_record(rec)), mapped, q["task"], q["targets"], q["params"])
    assert not v.success and v.error == "parse" and "out of range" in v.message


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    root = fixture.write(tmp_path_factory.mktemp("inferred_ds"), seed=4, scenes_per_split=20)
    ckpt = root / "ns.pt"
    rc = cli.main(["train", "--model", "neuro_symbolic", "--data", str(root), "--out", str(ckpt),
                   "--config", "tiny", "--epochs", "40", "--patience", "40", "--seed", "1"])
    assert rc == 0
    return root, ckpt


def _statuses(root, preds) -> list:
    outcomes, _ = metrics.judge(ev_data.load_split(root, "test"), ev_data.load_predictions(preds))
    return [o.status for o in outcomes]


def test_predict_scenes_maps_through_gt_index(trained, tmp_path, capsys):
    """Neuro-symbolic reads a reversed copy of each test scene: judged on the gt scenes, every
    instruction has the same outcome as with the gt scenes; without the mapping it would not."""
    from models import bundle, data
    root, ckpt = trained
    recs = ev_data.read_jsonl(root / "test" / "scenes.jsonl", "scenes")
    inf = tmp_path / "inferred.jsonl"
    inf.write_text("".join(json.dumps(_inferred(r, list(reversed(range(len(r["objects"])))))) + "\n"
                           for r in recs))
    gt_preds, inf_preds = tmp_path / "gt.jsonl", tmp_path / "inf.jsonl"
    assert cli.main(["predict", "--model", str(ckpt), "--data", str(root), "--split", "test",
                     "--out", str(gt_preds)]) == 0
    assert cli.main(["predict", "--model", str(ckpt), "--data", str(root), "--split", "test",
                     "--out", str(inf_preds), "--scenes", str(inf)]) == 0
    out = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert out["phantom_plans"] == 0
    gt_status = _statuses(root, gt_preds)
    assert _statuses(root, inf_preds) == gt_status
    b = bundle.load(ckpt)  # the same model's plans, unmapped, index the reversed records
    items = data.load(root, "test", scenes_from=inferred.read_scenes(inf))
    raw = tmp_path / "raw.jsonl"
    ev_data.write_predictions(raw, ((it.q["id"], p) for it, p in zip(items, b.predict(items))))
    valid = [it.q["valid"] for it in items]
    wins = sum(s == "success" and v for s, v in zip(gt_status, valid))
    raw_wins = sum(s == "success" and v for s, v in zip(_statuses(root, raw), valid))
    assert wins >= 3, "the tiny model must complete some valid instructions for the test to mean anything"
    assert raw_wins < wins


def test_scenes_with_nothing_detected(trained, tmp_path):
    """An inferred scene can be empty: the models still answer; nothing can be pointed at."""
    from models import bundle, data
    root, ns_ckpt = trained
    mam_ckpt = tmp_path / "mam.pt"
    assert cli.main(["train", "--model", "mam", "--data", str(root), "--out", str(mam_ckpt), "--config", "tiny",
                     "--epochs", "1"]) == 0
    recs = ev_data.read_jsonl(root / "test" / "scenes.jsonl", "scenes")
    empty = {r["index"]: {"index": r["index"], "inferred": True, "objects": []} for r in recs}
    items = data.load(root, "test", scenes_from=empty)
    gt = {r["index"]: r for r in recs}
    for ckpt in (ns_ckpt, mam_ckpt):
        b = bundle.load(ckpt)
        plans, phantoms = inferred.to_ground_truth(b.kind, items, b.predict(items), gt)
        assert len(plans) == len(items)
        if b.kind == "neuro_symbolic":
            assert all(p == ["INVALID"] for p in plans)  # no reference resolves in an empty scene
        for it, p in zip(items, plans):  # any object token names a phantom, past the gt scene
            n = len(gt[it.q["scene_index"]]["objects"])
            assert all(int(t[6:] if t.startswith("move::") else t[7:]) >= n for t in p
                       if t.split("::")[0] in ("move", "avoid") and t.split("::")[1].isdigit())
