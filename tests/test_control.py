"""Physical controllers: registry, IK, quick conformance subset, corruption, determinism, CLI."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from control_cases import case, corruptions

mujoco = pytest.importorskip("mujoco")

from engine.primitives import PRIMITIVES
from v2a_sim.control.twin import ik as ik_mod
from v2a_sim.control.twin.physics import new
from v2a_sim.control.primitives import CONTROLLERS
from v2a_sim.control.verdict.rollout import physical, rollout

QUICK = ("pick_up", "measure_weight", "push_dir", "fill")


@pytest.fixture(scope="module")
def physics_by_task():
    cache = {}

    def get(task):
        if task not in cache:
            cache[task] = (new(case(task)[0]), case(task))
        return cache[task]
    return get


def test_one_controller_per_engine_primitive():
    assert set(CONTROLLERS) == set(PRIMITIVES)


def test_ik_reaches_table_poses_and_reports_unreachable(physics_by_task):
    ph, _ = physics_by_task("pick_up")
    solver = ik_mod.IK(ph)
    for x, y, z in ((0.35, -0.2, 0.05), (0.55, 0.2, 0.15), (0.45, 0.0, 0.30)):
        r = solver.solve([x, y, z], ik_mod.down_mat(0.3), ik_mod.REST)
        assert r.ok, (x, y, z, r.pos_err, r.rot_err)
        p, _ = solver.fk(r.q)
        assert np.linalg.norm(p - [x, y, z]) < 5e-3
    assert not solver.solve([1.6, 0.0, 0.2], ik_mod.down_mat(0.0), ik_mod.REST).ok


@pytest.mark.parametrize("task", QUICK)
def test_ground_truth_plan_succeeds_physically(task, physics_by_task):
    ph, (rec, tg, p, plan) = physics_by_task(task)
    out = rollout(ph, task, tg, p, list(plan))
    assert out["symbolic"]["success"]
    assert out["physical"]["success"], out["physical"]
    assert all(np.isfinite(ph.data.qpos))


@pytest.mark.parametrize("task", QUICK)
def test_corrupted_plans_fail_physically(task, physics_by_task):
    ph, (rec, tg, p, plan) = physics_by_task(task)
    bad = corruptions(rec, task, tg, p, plan)
    assert bad
    for c in bad[:3]:
        v, steps, _ = physical(ph, list(c), task, tg, p)
        assert not v.success, (c, v)


def test_same_plan_same_final_state(physics_by_task):
    ph, (rec, tg, p, plan) = physics_by_task("pick_up")
    physical(ph, list(plan), "pick_up", tg, p)
    a = ph.snapshot()
    physical(ph, list(plan), "pick_up", tg, p)  # the same Physics, reset
    b = ph.snapshot()
    other = new(rec)
    physical(other, list(plan), "pick_up", tg, p)  # a freshly built twin
    assert np.max(np.abs(a - b)) < 1e-9
    assert np.max(np.abs(a - other.snapshot())) < 1e-9


def test_invalid_and_parse_errors_are_not_rolled_out(physics_by_task):
    ph, (rec, tg, p, plan) = physics_by_task("pick_up")
    assert physical(ph, ["INVALID"], "pick_up", tg, p)[0].error == "not_applicable"
    assert physical(ph, "move::0 fly", "pick_up", tg, p)[0].error == "parse"


def test_touching_a_neighbour_fails_the_move(physics_by_task):
    """Lowering onto a spot where another object stands is a touch, whatever the plan says."""
    from v2a_sim.control.errors import PhysFail
    from v2a_sim.control.motion.rig import Rig
    ph, (rec, tg, p, plan) = physics_by_task("push_dir")
    rig = Rig(ph)
    j = next(k for k in range(ph.n) if k != tg[0])
    c = ph.obj_pos(j)
    rig.go([c[0], c[1], 0.30])
    with pytest.raises(PhysFail) as e:
        rig.line([c[0], c[1], 0.005], allowed=frozenset())
    assert e.value.code == "touched"


def _v2a(*args):
    return subprocess.run([sys.executable, "-m", "v2a_sim", *args], capture_output=True, text=True, timeout=300)


def test_cli_rollout_prints_both_verdicts(tmp_path):
    rec, tg, p, plan = case("pick_up")
    f = tmp_path / "scene.json"
    f.write_text(json.dumps(rec))
    r = _v2a("rollout", "--scene", str(f), "--task", "pick_up", "--targets", str(tg[0]), "--plan", " ".join(plan))
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["symbolic"]["success"] and out["physical"]["success"] and out["agree"]
    assert out["sim_s"] > 0 and out["wall_s"] > 0 and len(out["steps"]) == len(plan)


def test_cli_rollout_bad_input_exits_2(tmp_path):
    rec, tg, p, plan = case("pick_up")
    f = tmp_path / "scene.json"
    f.write_text(json.dumps(rec))
    for args in (["--targets", "99", "--plan", "move::0"], ["--targets", "0", "--plan", "move::0", "--size", "big",
                                                             "--video", str(tmp_path / "v.mp4")]):
        r = _v2a("rollout", "--scene", str(f), "--task", "pick_up", *args)
        assert r.returncode == 2 and r.stderr.startswith("v2a: error:") and "Traceback" not in r.stderr
    r = _v2a("rollout", "--scene", str(tmp_path / "none.json"), "--task", "pick_up", "--targets", "0", "--plan", "x")
    assert r.returncode == 2


def test_cli_compare_on_a_tiny_split(tmp_path):
    d = tmp_path / "data" / "test"
    d.mkdir(parents=True)
    scenes, insts = [], []
    for k, task in enumerate(("pick_up", "push_dir")):
        rec, tg, p, plan = case(task)
        scenes.append(rec)
        insts.append({"id": f"t{k}", "scene_index": k, "task": task, "targets": list(tg), "params": p,
                      "valid": True, "gt_plan": list(plan), "instruction": task})
    insts.append({"id": "t9", "scene_index": 0, "task": "open", "targets": [0], "params": {}, "valid": False,
                  "gt_plan": ["INVALID"], "instruction": "open it"})
    (d / "scenes.jsonl").write_text("".join(json.dumps(s) + "\n" for s in scenes))
    (d / "instructions.jsonl").write_text("".join(json.dumps(q) + "\n" for q in insts))
    r = _v2a("compare", "--data", str(tmp_path / "data"), "--split", "test", "--corrupt", "1", "--quiet",
             "--out", str(tmp_path / "rep"))
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["gt"] == 2 and out["corrupt"] == 2 and out["skipped_invalid"] == 1
    assert out["agreement_gt"] == 1.0
    rep = json.loads((tmp_path / "rep.json").read_text())
    assert set(rep["confusion_gt"]) == {"sym_ok_phys_ok", "sym_ok_phys_fail", "sym_fail_phys_ok", "sym_fail_phys_fail"}
    assert (tmp_path / "rep.md").read_text().startswith("# Symbolic vs physical")
    by = rep["corrupt_by_symbolic_error"]  # every corrupted rollout counted once, by the engine's verdict
    assert sum(v["n"] for v in by.values()) == rep["corrupt"] and all(0 <= v["agreement"] <= 1 for v in by.values())
    bad = _v2a("compare", "--data", str(tmp_path / "data"), "--split", "nope", "--quiet")
    assert bad.returncode == 2


def test_compare_skip_and_limit_pick_valid_instructions_in_order():
    from v2a_sim.control.verdict.compare import jobs
    insts = [{"id": f"t{k}", "scene_index": 0, "task": "pick_up", "targets": [0], "valid": k % 3 != 1,
              "gt_plan": ["move::0", "move::down", "grasp::hard", "move::up"] if k % 3 != 1 else ["INVALID"]}
             for k in range(9)]
    valid = [q["id"] for q in insts if q["valid"]]
    got = [j["id"] for j in jobs([{}], insts, 2, 0, skip=3)]
    assert got == valid[3:5]
    assert [j["id"] for j in jobs([{}], insts, None, 0, skip=len(valid))] == []


def test_cli_rollout_on_a_muble_scene_file(tmp_path):
    from test_engine_cli import MUBLE
    f = tmp_path / "muble.json"
    f.write_text(json.dumps(MUBLE))
    plan = "move::0 move::down grasp::soft move::up"
    r = _v2a("rollout", "--scene", str(f), "--task", "pick_up", "--targets", "0", "--plan", plan)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["symbolic"]["success"] and out["physical"]["success"], out["physical"]
