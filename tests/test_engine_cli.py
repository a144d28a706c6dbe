"""`v2a plan` and `v2a check` as a user runs them: JSON out, exit 2 and one line for bad input."""
import json
import subprocess
import sys

import pytest
from conftest import obj

MUBLE = {"image_filename": "muble_000001.png", "objects": [
    dict(obj("mug1", 0.32, -0.22), color="red", bbox=[0.0797, 0.0560, 0.0697], weight_gt=140,
         movability="portable", stackable=True, stack_base=False, pickupable=True),
    dict(obj("pot1", 0.55, 0.15), bbox=[0.2042, 0.1649, 0.1108], weight_gt=1100),
]}
for o in MUBLE["objects"]:
    o.pop("colour", None)


def v2a(*args):
    p = subprocess.run([sys.executable, "-m", "v2a_sim", *args], capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


@pytest.fixture
def scene_file(tmp_path):
    f = tmp_path / "scene.json"
    f.write_text(json.dumps(MUBLE))
    return str(f)


def test_plan_prints_the_shortest_plan(scene_file):
    rc, out, err = v2a("plan", "--scene", scene_file, "--task", "hide_in", "--targets", "0,1")
    assert rc == 0, err
    d = json.loads(out)
    assert d["valid"] and d["plan"][-1] == "close" and "grasp::soft" in d["plan"]


def test_plan_invalid(scene_file):
    rc, out, _ = v2a("plan", "--scene", scene_file, "--task", "turn_on", "--targets", "0")
    assert rc == 0 and json.loads(out)["plan"] == ["INVALID"]


def test_check_reports_step_and_error(scene_file):
    rc, out, _ = v2a("check", "--scene", scene_file, "--task", "pick_up", "--targets", "0",
                     "--plan", "move::0 move::down grasp::hard move::up")
    d = json.loads(out)
    assert rc == 0 and d["success"] is False and d["error"] == "wrong_grip" and d["step"] == 2


def test_check_accepts_json_list(scene_file):
    rc, out, _ = v2a("check", "--scene", scene_file, "--task", "pick_up_move_dir", "--targets", "0",
                     "--param", "direction=right",
                     "--plan", '["move::0", "move::down", "grasp::soft", "move::up", "move::right"]')
    assert rc == 0 and json.loads(out)["success"] is True


@pytest.mark.parametrize("args,needle", [
    (["--task", "pickup", "--targets", "0"], "unknown task 'pickup'; valid: pick_up"),
    (["--task", "pick_up", "--targets", "7"], "target 7 is out of range"),
    (["--task", "pick_up", "--targets", "a"], "--targets must be object indices"),
    (["--task", "stack", "--targets", "0"], "takes 2 target(s)"),
    (["--task", "push_dir", "--targets", "0"], "needs --param direction"),
    (["--task", "push_dir", "--targets", "0", "--param", "direction=up"], "direction must be one of"),
    (["--task", "pick_up", "--targets", "0", "--param", "x"], "--param must be K=V"),
])
def test_bad_input_exits_2_with_one_line(scene_file, args, needle):
    rc, out, err = v2a("plan", "--scene", scene_file, *args)
    assert rc == 2 and out == "" and needle in err and len(err.strip().splitlines()) == 1


def test_bad_token_is_a_verdict_not_a_crash(scene_file):
    rc, out, _ = v2a("check", "--scene", scene_file, "--task", "pick_up", "--targets", "0", "--plan", "move::0 jump")
    d = json.loads(out)
    assert rc == 0 and d["error"] == "parse" and d["step"] == 1 and d["token"] == "jump"


@pytest.mark.parametrize("content,needle", [(None, "cannot read scene"), ("{not json", "is not JSON"),
                                            ('{"objects": []}', "non-empty 'objects'"),
                                            ('{"objects": [{"file": "ufo"}]}', "no known SHOP-VRB category")])
def test_unreadable_scene(tmp_path, content, needle):
    f = tmp_path / "s.json"
    if content is not None:
        f.write_text(content)
    rc, _, err = v2a("plan", "--scene", str(f), "--task", "pick_up", "--targets", "0")
    assert rc == 2 and needle in err and len(err.strip().splitlines()) == 1


def test_missing_arguments_exit_2():
    rc, _, err = v2a("plan")
    assert rc == 2 and "required" in err and len(err.strip().splitlines()) == 1
