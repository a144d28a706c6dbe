"""Off-screen rendering of the twin: images, depth, segmentation, determinism, CLI."""
from __future__ import annotations

import hashlib
import json
import random

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytestmark = pytest.mark.render

from v2a_sim.cli import main
from v2a_sim.sim import sampler
from v2a_sim.sim import scene as sc

BG = {sc.SEG_ARM, sc.SEG_TABLE, sc.SEG_BACKGROUND}


def _obj(file, name, shape, material, colour, x, y, bbox, scale=0.6, **kw):
    d = {"file": file, "name": name, "shape": shape, "size": "medium-sized", "material": material,
         "colour": colour, "3d_coords": [x, y, 0.0], "orientation": [1.0, 0.0, 0.0, 0.0],
         "bbox": bbox, "scale_factor": scale}
    d.update(kw)
    return d


KITCHEN = {"objects": [
    _obj("bowl1", "bowl", "hemisphere", "glass", "transparent", 0.55, -0.22, [0.0973, 0.0973, 0.0536]),
    _obj("mug1", "mug", "cylindrical", "ceramic", "red", 0.60, 0.05, [0.0797, 0.056, 0.0697]),
    _obj("toaster1", "toaster", "cuboid", "metal", "metallic", 0.40, 0.25, [0.1975, 0.1088, 0.1122]),
    _obj("plate1", "plate", "flat", "ceramic", "white", 0.35, -0.10, [0.1466, 0.1468, 0.0145]),
]}


@pytest.fixture(scope="module")
def frames():
    from v2a_sim.sim import render
    return render.render_twin(sc.build(KITCHEN))


def test_images_are_not_blank(frames):
    assert frames.rgb.shape == (320, 480, 3) and frames.rgb.dtype == np.uint8
    assert frames.rgb.std() > 10
    assert len(np.unique(frames.rgb.reshape(-1, 3), axis=0)) > 100


def test_segmentation_holds_exactly_the_objects(frames):
    labels = set(np.unique(frames.seg).tolist())
    assert labels == set(range(len(KITCHEN["objects"]))) | BG
    for i in range(len(KITCHEN["objects"])):
        assert (frames.seg == i).sum() > 50, f"object {i} hardly visible"


def test_depth_is_finite_metres(frames):
    d = frames.depth
    assert d.shape == (320, 480) and d.dtype == np.float32 and np.isfinite(d).all()
    table = d[frames.seg == sc.SEG_TABLE]
    assert table.min() > 0.5 and table.max() < 2.5  # camera is ~1.3 m from the table centre
    obj = d[frames.seg == 1]
    assert obj.mean() < np.median(d[frames.seg == sc.SEG_TABLE]) + 0.3


def test_segmentation_agrees_with_geometry(frames):
    """The mug (+y of the bowl) appears to the right of the bowl in the image (+y is right)."""
    col = {i: np.nonzero(frames.seg == i)[1].mean() for i in (0, 1)}
    assert col[1] > col[0]


def test_same_scene_same_bytes(tmp_path):
    from v2a_sim.sim import render_scene
    a = render_scene(KITCHEN, tmp_path / "a")
    b = render_scene(KITCHEN, tmp_path / "b")
    for k in ("rgb", "depth", "seg"):
        assert hashlib.sha256(a[k].read_bytes()).digest() == hashlib.sha256(b[k].read_bytes()).digest(), k


def test_configurable_size_and_camera():
    from v2a_sim.sim import render
    f = render.render_twin(sc.build(KITCHEN, "procedural"), width=160, height=120, camera="top_cam")
    assert f.rgb.shape == (120, 160, 3) and f.seg.shape == (120, 160)


MUBLE = {"image_index": 0, "image_filename": "MuBlE_000000.png", "objects": [
    {"file": "bowl1", "name": "bowl", "shape": "hemisphere", "size": "medium-sized", "material": "glass",
     "color": "transparent", "3d_coords": [0.5, -0.1, 0.0], "orientation": [0.9238795, 0.0, 0.0, 0.3826834],
     "bbox": [0.09726, 0.09726, 0.05358], "scale_factor": 0.6, "weight_gt": 280, "weight": "medium-weight",
     "movability": "portable", "stackable": True, "stack_base": True, "pickupable": True,
     "pixel_coords": [240, 200, 1.2], "rotation": 45.0},
    {"file": "soda_can", "name": "soda can", "shape": "cylindrical", "size": "medium-sized",
     "material": "metal", "color": "blue", "3d_coords": [0.4, 0.2, 0.0], "orientation": [1, 0, 0, 0],
     "bbox": [0.04752, 0.0474, 0.08298], "scale_factor": 0.6, "weight_gt": 200, "weight": "light",
     "movability": "portable", "stackable": False, "stack_base": False, "pickupable": True}],
    "relationships": {}}


def test_muble_scene_file_builds_and_renders(tmp_path, capsys):
    path = tmp_path / "muble_scene.json"
    path.write_text(json.dumps(MUBLE))
    assert main(["render", "--scene", str(path), "--out", str(tmp_path / "out")]) == 0
    out = json.loads(capsys.readouterr().out)
    import cv2
    seg = cv2.imread(out["files"]["seg"], cv2.IMREAD_UNCHANGED)
    assert set(np.unique(seg).tolist()) == {0, 1} | BG
    assert np.load(out["files"]["depth"]).shape == (320, 480)


def _split(tmp_path, n):
    rng = random.Random(11)
    d = tmp_path / "data" / "test"
    d.mkdir(parents=True)
    lines = []
    for i in range(n):
        rec = sampler.random_scene(rng, n=3)
        rec["index"] = 10 + i
        lines.append(json.dumps(rec))
    (d / "scenes.jsonl").write_text("\n".join(lines) + "\n")
    return tmp_path / "data"


def test_render_split_is_resumable(tmp_path, capsys):
    data = _split(tmp_path, 2)
    args = ["render", "--data", str(data), "--split", "test", "--width", "160", "--height", "120"]
    assert main(args + ["--limit", "1"]) == 0
    first = json.loads(capsys.readouterr().out)
    assert (first["rendered"], first["skipped"]) == (1, 0)
    img = data / "test" / "images"
    assert sorted(p.name for p in img.iterdir()) == ["10_depth.npy", "10_rgb.png", "10_seg.png"]
    stamp = (img / "10_rgb.png").stat().st_mtime_ns
    assert main(args) == 0
    second = json.loads(capsys.readouterr().out)
    assert (second["rendered"], second["skipped"]) == (1, 1)
    assert (img / "10_rgb.png").stat().st_mtime_ns == stamp
    assert (img / "11_seg.png").is_file() and not list(img.glob(".tmp_*"))


@pytest.mark.parametrize("argv", [
    ["render", "--scene", "/nonexistent/scene.json", "--out", "/tmp/x"],
    ["render", "--scene", "x.json"],
    ["render", "--data", "/nonexistent", "--split", "test"],
    ["render", "--data", "/tmp"],
    ["render", "--scene", "x.json", "--out", "/tmp/x", "--width", "0"],
    ["render"],
])
def test_bad_input_exits_2(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("v2a: error:") and "\n" not in err


def test_render_split_workers_give_the_same_bytes(tmp_path, capsys):
    data = _split(tmp_path, 3)
    base = ["render", "--data", str(data), "--split", "test", "--width", "160", "--height", "120"]
    assert main(base + ["--workers", "2"]) == 0
    img = data / "test" / "images"
    two = {p.name: p.read_bytes() for p in img.iterdir()}
    for p in img.iterdir():
        p.unlink()
    assert main(base) == 0
    assert {p.name: p.read_bytes() for p in img.iterdir()} == two and len(two) == 9


def test_two_live_renderers_each_draw_their_own_twin():
    """A Renderer draws into its own framebuffer even when another one was made after it."""
    from v2a_sim.sim import render
    a_twin, b_twin = sc.build(KITCHEN), sc.build({"objects": KITCHEN["objects"][:1]})
    alone = render.render_twin(a_twin, 96, 64).rgb
    with render.Renderer(a_twin, 96, 64) as ra, render.Renderer(b_twin, 96, 64) as rb:
        b = rb.render(sc.home_data(b_twin), depth=False, seg=False).rgb
        a = ra.render(sc.home_data(a_twin), depth=False, seg=False).rgb
    np.testing.assert_array_equal(a, alone)
    assert not np.array_equal(a, b)
