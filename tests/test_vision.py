"""Vision front end without rendering: networks, instance coding, camera, checkpoints, records."""
import numpy as np
import pytest
import torch

from engine import scene as scene_mod
from engine.errors import V2AError
from v2a_sim.vision import camera, config, evaluate, infer, labels, nets, pipeline, segment, train


def test_attrnet_is_resnet34_and_shapes():
    torch.manual_seed(0)
    net = nets.AttrNet(labels.vocab().sizes(), width=8)
    assert nets.n_conv_layers(net) == 34
    out = net.eval()(torch.randn(3, 6, 32, 32), torch.randn(3, 8))
    for a, n in labels.vocab().sizes().items():
        assert out[a].shape == (3, n)
    assert out["pos"].shape == (3, 2)


def test_segnet_output_is_image_resolution():
    out = nets.SegNet(8).eval()(torch.randn(2, 5, 80, 120))
    assert out.shape == (2, 3, 80, 120)


def _labels_image():
    seg = np.full((1, 40, 60), 254, np.uint8)
    seg[0, 5:15, 5:20] = 0
    seg[0, 20:34, 10:18] = 1
    seg[0, 10:30, 30:56] = 2
    seg[0, 16:18, 20:24] = 253  # arm pixels are not objects
    return seg


def _ideal_output(seg):
    fg, off = segment.targets(seg)
    logit = torch.logit(torch.from_numpy(fg).clamp(1e-4, 1 - 1e-4))
    return torch.cat([logit[:, None], torch.from_numpy(off)], 1)


def test_decoding_the_targets_recovers_the_instances():
    seg = _labels_image()
    lab = segment.decode(_ideal_output(seg)[0], seg.shape[1:])
    pred = segment.masks(lab)
    assert len(pred) == 3
    m = segment.match(pred, {i: seg[0] == i for i in range(3)}, thresh=0.9)
    assert sorted(m) == [0, 1, 2]


def test_touching_objects_are_split_by_their_votes():
    seg = np.full((1, 40, 60), 254, np.uint8)
    seg[0, 10:30, 10:30] = 0
    seg[0, 10:30, 30:50] = 1  # touches object 0: one foreground region
    pred = segment.masks(segment.decode(_ideal_output(seg)[0], seg.shape[1:]))
    assert len(pred) == 2
    assert sorted(segment.match(pred, {0: seg[0] == 0, 1: seg[0] == 1}, thresh=0.9)) == [0, 1]


def test_segment_loss_is_lower_for_the_ideal_output():
    seg = _labels_image()
    tgt = [torch.from_numpy(t) for t in segment.targets(seg)]
    good = segment.loss(_ideal_output(seg), *tgt)
    bad = segment.loss(torch.zeros(1, 3, 40, 60), *tgt)
    assert good < bad


def test_camera_project_inverts_backproject():
    cam = camera.scene_camera()
    pts = np.array([[0.45, 0.0, 0.0], [0.3, -0.3, 0.1], [0.7, 0.35, 0.05]])
    uv = camera.project(cam, pts, 240, 160)
    pc = (pts - np.asarray(cam.pos)) @ np.asarray(cam.rot)
    back = camera.backproject(cam, uv[:, 0], uv[:, 1], -pc[:, 2], 240, 160)
    np.testing.assert_allclose(back, pts, atol=1e-9)
    assert 100 < uv[0, 0] < 140 and 0 < uv[0, 1] < 160  # table centre near the image centre column


def test_checkpoint_round_trip(tmp_path):
    cfg = config.get("tiny")
    torch.manual_seed(0)
    seg, attr = nets.SegNet(cfg.seg_width), nets.AttrNet(labels.vocab().sizes(), cfg.attr_width)
    path = tmp_path / "ck.pt"
    config.save(path, train.payload(cfg, seg, attr, {"note": "x"}))
    cfg2, seg2, attr2 = train.load_nets(config.load(path))
    assert cfg2 == cfg
    x, f = torch.randn(2, 6, 32, 32), torch.randn(2, 8)
    attr.eval()
    torch.testing.assert_close(attr(x, f)["name"], attr2(x, f)["name"])
    torch.testing.assert_close(seg.eval()(torch.zeros(1, 5, 32, 48)), seg2(torch.zeros(1, 5, 32, 48)))
    assert not list(tmp_path.glob(".tmp_*"))


def test_bad_checkpoints_are_one_line_errors(tmp_path):
    with pytest.raises(V2AError):
        config.load(tmp_path / "missing.pt")
    (tmp_path / "junk.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(V2AError):
        config.load(tmp_path / "junk.pt")
    torch.save({"format": "other"}, tmp_path / "other.pt")
    with pytest.raises(V2AError):
        config.load(tmp_path / "other.pt")
    with pytest.raises(V2AError):
        config.get("huge")


def _det(name, size, colour, material, x, y, u0):
    mask = np.zeros((20, 30), bool)
    mask[5:10, u0:u0 + 4] = True
    cls = labels.vocab().classes
    attrs = {"name": name, "size": size, "colour": colour, "material": material,
             "weight": cls["weight"][0], "movability": "portable", "shape": cls["shape"][0]}
    return pipeline.Detection(mask, attrs, (x, y), (x, y))


def test_inferred_records_load_in_the_engine():
    dets = [_det("mug", "small", "red", "ceramic", 0.5, 0.1, 20),
            _det("pot", "large", "metallic", "metal", 0.4, -0.2, 2)]
    rec = infer.scene_record(dets, {"index": 3, "split": "test", "image_filename": "x.png"})
    sc = scene_mod.from_record(rec)
    assert [o.category for o in sc.objects] == ["pot", "mug"]  # left to right without ground truth
    assert sc.objects[1].scale_factor == pytest.approx(0.45)  # small mug: the catalogue's small scale
    assert sc.objects[0].bbox[0] == pytest.approx(0.3403 * 0.6)
    assert rec["relationships"] == sc.relationships()
    from v2a_sim.sim import scene as sim_scene
    twin = sim_scene.build(rec)  # the twin accepts it too (procedural meshes for category files)
    assert twin.mesh_source == ("procedural", "procedural")


def test_inferred_records_follow_ground_truth_order():
    dets = [_det("mug", "small", "red", "ceramic", 0.5, 0.1, 20),
            _det("pot", "large", "metallic", "metal", 0.4, -0.2, 2)]
    gt = np.full((20, 30), 254, np.uint8)
    gt[5:10, 20:24] = 0  # ground-truth object 0 is where the mug was detected
    rec = infer.scene_record(dets, {"objects": [{}, {}]}, gt)
    assert [(o["category"], o["gt_index"]) for o in rec["objects"]] == [("mug", 0), ("pot", None)]


def test_table_has_every_row():
    row = {a: 0.5 for a in labels.ATTRS} | {"overall": 0.5, "position_m": 0.03}
    e2e = row | {"objects": 10, "recall": 0.9, "precision": 0.8}
    res = {"test": {"end_to_end": e2e, "gt_masks": row | {"position_geometry_only_m": 0.02}, "scenes": 2,
                    "invisible_objects": 0}}
    text = evaluate.table(res)
    for r in labels.ATTRS + ("overall", "position error (m)"):
        assert r in text
    assert "88.7" in text and "0.062" in text


@pytest.mark.parametrize("argv", [
    ["vision", "train", "--data", "/nonexistent", "--out", "/tmp/x.pt", "--config", "nope"],
    ["vision", "train", "--data", "/nonexistent", "--out", "/tmp/x.pt"],
    ["vision", "eval", "--data", "/nonexistent", "--ckpt", "/nonexistent.pt"],
    ["vision", "infer", "--data", "/nonexistent", "--ckpt", "/nonexistent.pt", "--out", "/tmp/x.jsonl"],
    ["vision", "scenes", "--out", "/tmp/x", "--train", "-1"],
])
def test_cli_bad_input_exits_2(argv, capsys):
    from v2a_sim import cli
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("v2a: error:")
