"""SHOP-VRB and MuBlE scene files as their generators write them (tests/muble_writer.py follows
MuBlE's scene_generation/render_images.py and SHOP-VRB's image_generation/render_images.py field
by field), and the validation every scene passes (docs/dataset.md, "Scene formats and validation")."""
import json
import math

import pytest
from muble_writer import combined, scene as muble_scene, shop_vrb_scene

from engine import scene as scene_mod
from engine.errors import SceneError
from v2a_sim.cli import main


def _file(tmp_path, rec, name="scene.json"):
    p = tmp_path / name
    p.write_text(json.dumps(rec, indent=2))  # MuBlE dumps with indent=2
    return str(p)


def _run(capsys, *argv):
    rc = main(list(argv))
    out, err = capsys.readouterr()
    return rc, out, err


# ---------------------------------------------------------------- MuBlE

def test_muble_bbox_object_and_weight_at_scale():
    rec = muble_scene(0, sizes={0: "smaller"})  # a small mug: r = 0.45
    mug = rec["objects"][0]
    assert isinstance(mug["bbox"], dict) and mug["weight"] is None and mug["scale_factor"] == 0.45
    s = scene_mod.from_record(rec)
    o = s.objects[0]
    assert o.bbox == (mug["bbox"]["x"], mug["bbox"]["y"], mug["bbox"]["z"])
    # weight_gt is MuBlE's weight_gt_mean * r (jittered): the twin's mass is that, not rescaled again
    assert o.weight_gt == mug["weight_gt"] and math.isclose(o.aff.mass_g, mug["weight_gt"], abs_tol=1e-3)
    assert 140 * 0.45 * 0.9 <= o.aff.mass_g <= 140 * 0.45 * 1.1
    assert o.weight == "medium-weight"  # "weight": null reads as the catalogue's class, never "None"


def test_muble_heaviest_follows_the_files_weights():
    rec = muble_scene(3, keys=("mug1", "bowl2", "glass3"), sizes={0: "bigger", 1: "smaller", 2: "bigger"})
    s = scene_mod.from_record(rec)
    heaviest = max(range(len(s)), key=lambda i: s.objects[i].aff.mass_g)
    assert heaviest == max(range(len(s)), key=lambda i: rec["objects"][i]["weight_gt"])


def test_muble_relationships_and_pickupable_are_honoured():
    rec = muble_scene(1)
    # swap two rows so the file's relations differ from the geometry: the file wins
    rec["relationships"]["left"][0], rec["relationships"]["left"][1] = [], []
    s = scene_mod.from_record(rec)
    for r in ("left", "right", "front", "behind"):
        for i in range(len(s)):
            assert s.relate(i, r) == tuple(rec["relationships"][r][i])
    pot = s.objects[1]
    assert rec["objects"][1]["pickupable"] is False and not pot.aff.liftable
    tray = scene_mod.from_record(muble_scene(2, keys=("baking_tray1", "mug1"))).objects[0]
    assert not tray.pickupable and tray.aff.liftable and tray.aff.grip == "attach"  # suction still lifts it


def test_muble_combined_file_needs_index(tmp_path, capsys):
    f = _file(tmp_path, combined([muble_scene(i, index=i) for i in range(3)]))
    rc, out, err = _run(capsys, "plan", "--scene", f, "--task", "pick_up", "--targets", "0")
    assert rc == 2 and "--index" in err and len(err.strip().splitlines()) == 1
    for k in range(3):
        rc, out, err = _run(capsys, "plan", "--scene", f, "--index", str(k), "--task", "pick_up", "--targets", "0")
        assert rc == 0, err
        assert json.loads(out)["task"] == "pick_up"
    rc, _, err = _run(capsys, "plan", "--scene", f, "--index", "3", "--task", "pick_up", "--targets", "0")
    assert rc == 2 and "index 3" in err


@pytest.mark.parametrize("seed", range(4))
def test_muble_files_plan_and_check(tmp_path, capsys, seed):
    rec = muble_scene(seed)
    f = _file(tmp_path, rec)
    rc, out, err = _run(capsys, "plan", "--scene", f, "--task", "pick_up", "--targets", "0")
    assert rc == 0, err
    plan = json.loads(out)["plan"]
    rc, out, err = _run(capsys, "check", "--scene", f, "--task", "pick_up", "--targets", "0", "--plan", " ".join(plan))
    assert rc == 0 and json.loads(out)["success"], out


# ---------------------------------------------------------------- SHOP-VRB

@pytest.mark.parametrize("seed", range(6))
def test_shop_vrb_files_load_on_the_table_with_their_relations(seed):
    rec = shop_vrb_scene(seed)
    assert all("bbox" not in o and "file" not in o for o in rec["objects"])
    s = scene_mod.from_record(rec)
    geo = scene_mod.Scene(s.objects)  # relations recomputed from the laid-out coordinates
    for r in ("left", "right", "front", "behind"):
        for i in range(len(s)):
            assert s.relate(i, r) == tuple(rec["relationships"][r][i])
            assert set(rec["relationships"][r][i]) <= set(geo.relate(i, r))
    for o, d in zip(s.objects, rec["objects"]):
        assert o.name == d["name"] and o.material == d["material"] and o.colour == d["color"]
        assert o.weight == d["weight"] and scene_mod.TABLE_X[0] < o.x < scene_mod.TABLE_X[1]


# ---------------------------------------------------------------- render and rollout (pack and procedural)

def _modes():
    from v2a_sim.sim import meshes
    return ["procedural"] + (["pack"] if meshes.pack_dir() else [])


@pytest.mark.parametrize("writer", [muble_scene, shop_vrb_scene])
def test_generator_files_render_and_roll_out(tmp_path, capsys, writer):
    f = _file(tmp_path, writer(0))
    for mode in _modes():
        rc, out, err = _run(capsys, "render", "--scene", f, "--out", str(tmp_path / mode), "--meshes", mode)
        assert rc == 0, err
        rc, out, err = _run(capsys, "plan", "--scene", f, "--task", "pick_up", "--targets", "0")
        plan = " ".join(json.loads(out)["plan"])
        rc, out, err = _run(capsys, "rollout", "--scene", f, "--meshes", mode, "--task", "pick_up", "--targets", "0",
                            "--plan", plan)
        assert rc == 0, err
        d = json.loads(out)
        assert d["symbolic"]["success"] and d["physical"]["success"], (mode, d["physical"])


# ---------------------------------------------------------------- validation

@pytest.mark.parametrize("field,value,words", [
    ("3d_coords", [float("nan"), 0.0, 0.0], "finite"), ("3d_coords", [1e300, 0.0, 0.0], "off the table"),
    ("3d_coords", [0.5, 0.0], "3 numbers"), ("bbox", 0, "three extents"), ("bbox", [0.0, 0.1, 0.1], "outside"),
    ("bbox", {"x": 0.1}, "lacks y, z"), ("bbox", ["0.1", "0.1", "0.1"], "number"),
    ("orientation", [1.0, 0.0], "4 numbers"), ("orientation", "q", "4 numbers"),
    ("scale_factor", "0.6", "number"), ("weight_gt", "heavy", "number"), ("weight_gt", -5, "outside"),
    ("stackable", "yes", "true or false"), ("material", 5, "string"),
])
def test_bad_fields_name_file_object_and_field(tmp_path, capsys, field, value, words):
    rec = muble_scene(0)
    rec["objects"][1][field] = value
    f = _file(tmp_path, rec)
    for cmd in (["plan"], ["rollout", "--plan", "move::0"]):
        rc, out, err = _run(capsys, cmd[0], "--scene", f, "--task", "pick_up", "--targets", "0", *cmd[1:])
        assert rc == 2 and out == ""
        line, = err.strip().splitlines()
        assert f in line and "object 1" in line and repr(field) in line and words in line, line


def test_scene_size_is_bounded(tmp_path, capsys):
    rec = muble_scene(0)
    rec["objects"] = (rec["objects"] * 125)[:500]
    rec.pop("relationships")
    f = _file(tmp_path, rec)
    for argv in (["plan"], ["render", "--out", str(tmp_path / "o")], ["rollout", "--plan", "move::0"]):
        extra = [] if argv[0] == "render" else ["--task", "pick_up", "--targets", "0"]
        rc, out, err = _run(capsys, argv[0], "--scene", f, *extra, *argv[1:])
        assert rc == 2 and "at most 10" in err


def test_rollout_parse_verdict_and_no_side_effects(tmp_path, capsys):
    f = _file(tmp_path, muble_scene(0))
    rc, out, err = _run(capsys, "rollout", "--scene", f, "--task", "pick_up", "--targets", "0", "--plan", "[")
    assert rc == 0 and json.loads(out)["symbolic"]["error"] == "parse"
    video = tmp_path / "missing" / "v.mp4"
    rc, out, err = _run(capsys, "rollout", "--scene", f, "--task", "pick_up", "--targets", "0", "--plan", "move::0",
                        "--video", str(video))
    assert rc == 2 and not video.parent.exists()
    with pytest.raises(SceneError, match="nested too deeply"):
        scene_mod.loads("[" * 100_000, "x")
