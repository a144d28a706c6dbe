"""Metrics of spec section 7 on a hand-made dataset, numbers computed by hand.

The scene: a red ceramic mug (0), a white ceramic plate (1), a metal fork (2).
Instructions: q0 pick up the mug (valid, gt 4 tokens), q1 measure the fork's
roughness (valid, gt 3), q2 turn on the fork (invalid), q3 open the plate
(invalid), q4 pick up the plate (valid, gt 4).
"""
from __future__ import annotations

import json
import math

import pytest

from engine import checker, planner, scene as scene_mod
from engine.errors import V2AError
from engine.world import World
from v2a_sim.evaluation import data, metrics, synthetic

OBJECTS = [
    {"file": "mug1", "name": "mug", "shape": "cylindrical", "size": "medium-sized", "material": "ceramic",
     "colour": "red", "3d_coords": [0.45, -0.15, 0.0], "orientation": [1, 0, 0, 0], "scale_factor": 0.6},
    {"file": "plate1", "name": "plate", "shape": "flat", "size": "medium-sized", "material": "ceramic",
     "colour": "white", "3d_coords": [0.45, 0.15, 0.0], "orientation": [1, 0, 0, 0], "scale_factor": 0.6},
    {"file": "fork1", "name": "fork", "shape": "long and thin shaped", "size": "small", "material": "metal",
     "colour": "metallic", "3d_coords": [0.62, 0.0, 0.0], "orientation": [1, 0, 0, 0], "scale_factor": 0.45},
]
ASKS = [("q0", "pick_up", 1, [0], "pick up the red mug"),
        ("q1", "measure_roughness", 5, [2], "how rough is the fork"),
        ("q2", "turn_on", 9, [2], "turn on the fork"),
        ("q3", "open", 2, [1], "open the plate"),
        ("q4", "pick_up", 1, [1], "pick up the plate")]


def write_tiny(root) -> dict:
    """The tiny dataset; returns id -> gt plan (from the planner)."""
    world = World(scene_mod.from_record({"objects": OBJECTS}))
    insts = []
    for qid, task, tid, targets, text in ASKS:
        gt = planner.tokens_for(planner.solve(world, task, targets, {}))
        insts.append({"id": qid, "split": "test", "scene_index": 0, "instruction": text, "task_id": tid,
                      "task": task, "template_id": tid * 10, "valid": gt != ["INVALID"], "targets": targets,
                      "params": {}, "program": [], "gt_plan": gt})
    synthetic.write_split(root, "test", [{"index": 0, "split": "test", "objects": OBJECTS}], insts)
    return {q["id"]: q["gt_plan"] for q in insts}


@pytest.fixture
def tiny(tmp_path):
    gt = write_tiny(tmp_path)
    assert [len(gt[q]) for q in ("q0", "q1", "q4")] == [4, 3, 4] and gt["q2"] == gt["q3"] == ["INVALID"]
    return tmp_path, gt


def run(root, preds: dict, extra_lines=()):
    lines = [(k, {"id": pid, "plan": p}) for k, (pid, p) in enumerate(preds.items(), 1)] + list(extra_lines)
    return metrics.evaluate(data.load_split(root, "test"), data.parse_predictions(lines))


def test_a_acc_denominator_and_e_score(tiny):
    root, gt = tiny
    longer = ["move::1"] + gt["q0"]  # a detour: still succeeds, 5 tokens for a 4-token gt
    w = World(scene_mod.from_record({"objects": OBJECTS}))
    assert checker.check(w, longer, "pick_up", [0]).success
    r = run(root, {"q0": longer, "q1": ["move::2"],  # q1 ran, not done
                   "q4": ["move::down"],  # q4: primitive error at step 0
                   "q2": ["INVALID"], "q3": ["move::1", "move::down", "open"]})
    assert r["counts"]["status_valid"] == {"success": 1, "not_done": 1, "error": 1}
    assert r["counts"]["engine_errors"] == {"no_object": 1}
    assert math.isclose(r["VSR"], 1 / 3) and math.isclose(r["ISR"], 1 / 2) and math.isclose(r["SR"], 2 / 5)
    assert math.isclose(r["HSR"], 2 * (1 / 3) * (1 / 2) / (1 / 3 + 1 / 2))  # 0.4
    assert math.isclose(r["E_score"], 5 / 4)
    assert math.isclose(r["A_acc"], 1 / 2)  # q0 and q1 ran without error; q4 did not


def test_e_score_only_over_valid_successes(tiny):
    root, gt = tiny
    r = run(root, {"q0": ["move::1"] + gt["q0"], "q1": gt["q1"], "q4": ["move::0"],
                   "q2": ["INVALID"], "q3": ["INVALID"]})
    assert math.isclose(r["E_score"], (5 / 4 + 3 / 3) / 2)  # invalid successes (ratio 1/1) not averaged in
    assert math.isclose(r["A_acc"], 2 / 3)  # q4 ran (one move) but is not done


def test_invalid_for_a_valid_instruction_did_not_run(tiny):
    root, gt = tiny
    r = run(root, {"q0": ["INVALID"], "q1": gt["q1"], "q4": gt["q4"], "q2": ["INVALID"], "q3": ["INVALID"]})
    assert r["counts"]["status_valid"] == {"said_invalid": 1, "success": 2}
    assert math.isclose(r["VSR"], 2 / 3) and r["ISR"] == 1.0
    assert r["A_acc"] == 1.0  # denominator 2: the INVALID answer is not a plan that ran
    assert r["E_score"] == 1.0


def test_hsr_zero_when_vsr_and_isr_zero(tiny):
    root, _ = tiny
    r = run(root, {q: ["move::down"] for q in ("q0", "q1", "q2", "q3", "q4")})
    assert r["VSR"] == 0.0 and r["ISR"] == 0.0 and r["HSR"] == 0.0 and r["SR"] == 0.0
    assert r["E_score"] is None and r["A_acc"] is None  # no valid success, no plan ran cleanly


def test_oracle_scores_one_on_every_metric(tiny):
    root, gt = tiny
    r = run(root, gt)
    assert [r[k] for k in ("SR", "VSR", "ISR", "HSR", "E_score", "A_acc")] == [1.0] * 6
    assert all(v["count"] == 0 for v in r["issues"].values())


def test_string_plans_accepted(tiny):
    root, gt = tiny
    r = run(root, {q: " ".join(p) for q, p in gt.items()})
    assert r["SR"] == 1.0


def test_per_task_valid_and_invalid_apart(tiny):
    root, gt = tiny
    r = run(root, {"q0": gt["q0"], "q1": ["move::2"], "q4": ["INVALID"], "q2": ["INVALID"], "q3": ["INVALID"]})
    rows = {t["task"]: t for t in r["per_task"]}
    assert rows["pick_up"]["n_valid"] == 2 and rows["pick_up"]["VSR"] == 0.5 and rows["pick_up"]["ISR"] is None
    assert rows["turn_on"]["n_invalid"] == 1 and rows["turn_on"]["ISR"] == 1.0 and rows["turn_on"]["VSR"] is None
    assert rows["measure_roughness"]["VSR"] == 0.0
    tpl = {t["template_id"]: t for t in r["per_template"]}
    assert tpl[10]["n"] == 2 and tpl[10]["SR"] == 0.5


def test_bad_predictions_are_counted_not_fatal(tiny):
    root, gt = tiny
    lines = [(1, {"id": "q0", "plan": gt["q0"]}), (2, {"id": "q0", "plan": ["INVALID"]}),  # duplicate
             (3, {"id": "nope", "plan": ["INVALID"]}),  # unknown id
             (4, data._Unreadable("not JSON: x")), (5, {"plan": ["INVALID"]}),  # malformed lines
             (6, {"id": "q4", "plan": 5}),  # malformed plan field
             (7, {"id": "q3", "plan": ["fly::away"]}),  # not a plan token
             (8, {"id": "q2", "plan": ["move::9"]})]  # object out of range
    r = metrics.evaluate(data.load_split(root, "test"), data.parse_predictions(lines))
    iss = r["issues"]
    assert iss["missing"] == {"count": 1, "first": ["q1"]}
    assert iss["unknown"] == {"count": 1, "first": ["nope"]}
    assert iss["duplicate"] == {"count": 1, "first": ["q0"]}
    assert iss["malformed"]["count"] == 5
    assert [m["line"] for m in iss["malformed"]["first"]] == [4, 5, 6, 7, 8]
    assert r["counts"]["success"] == 1  # only q0 (its first prediction wins)
    assert r["counts"]["status_invalid"] == {"malformed": 2}
    assert metrics.problems(r) == [("missing", 1), ("unknown", 1), ("duplicate", 1), ("malformed", 5)]


def test_empty_plan_is_malformed(tiny):
    root, gt = tiny
    r = run(root, {"q0": [], "q2": ""})
    assert r["issues"]["malformed"]["count"] == 2 and r["counts"]["success"] == 0


def test_missing_split_and_bad_records_are_v2a_errors(tiny, tmp_path):
    root, _ = tiny
    with pytest.raises(V2AError, match="no split 'val'"):
        data.load_split(root, "val")
    with pytest.raises(V2AError, match="no dataset directory"):
        data.load_split(tmp_path / "nothing", "test")
    with pytest.raises(V2AError, match="cannot read predictions"):
        data.load_predictions(tmp_path / "none.jsonl")
    p = root / "test" / "instructions.jsonl"
    recs = [json.loads(x) for x in p.read_text().splitlines()]
    recs[0]["scene_index"] = 7
    p.write_text("".join(json.dumps(x) + "\n" for x in recs))
    with pytest.raises(V2AError, match="names scene 7"):
        metrics.evaluate(data.load_split(root, "test"), data.parse_predictions([(1, {"id": "q0", "plan": "move::0"})]))
    p.write_text("{not json\n")
    with pytest.raises(V2AError, match="line 1 is not JSON"):
        data.load_split(root, "test")


def test_synthetic_oracle_and_invalid(tmp_path):
    from v2a_sim.evaluation import baselines
    synthetic.write(tmp_path, "test", n_scenes=6, per_scene=8, seed=3)
    split = data.load_split(tmp_path, "test")
    assert {q["valid"] for q in split.instructions} == {True, False}
    for kind, want in (("oracle", (1.0, 1.0, 1.0)), ("invalid", (0.0, 1.0, 0.0))):
        preds = data.parse_predictions(enumerate({"id": i, "plan": p}
                                                 for i, p in baselines.predict(kind, split)))
        r = metrics.evaluate(split, preds)
        assert (r["VSR"], r["ISR"], r["HSR"]) == want


def test_predictions_file_with_bom_crlf_and_blank_lines(tiny, tmp_path):
    root, gt = tiny
    p = tmp_path / "p.jsonl"
    body = "\r\n".join(json.dumps({"id": q, "plan": " ".join(plan)}) for q, plan in gt.items())
    p.write_bytes(b"\xef\xbb\xbf" + body.encode() + b"\r\n\r\n")
    r = metrics.evaluate(data.load_split(root, "test"), data.load_predictions(p))
    assert r["SR"] == 1.0 and r["predictions"]["lines"] == 5
