"""Vision on a tiny rendered set: labels, geometry, training, eval table, inferred records."""
import json

import numpy as np
import pytest
import torch

from engine import scene as scene_mod

pytestmark = pytest.mark.render

COUNTS = {"train": 8, "val": 2, "test": 3, "benchmark": 3}


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    from v2a_sim import cli
    from v2a_sim.vision import scenes
    d = tmp_path_factory.mktemp("vis")
    scenes.write(d, COUNTS, seed=3)
    for split in COUNTS:
        assert cli.main(["render", "--data", str(d), "--split", split, "--width", "120", "--height", "80"]) == 0
    return d


@pytest.fixture(scope="module")
def train_split(rendered):
    from v2a_sim.vision import data
    return data.load(rendered, "train", size=32, progress=False)


def test_split_arrays_and_labels(train_split, rendered):
    from v2a_sim.vision import labels
    s = train_split
    assert s.rgb.shape == (8, 80, 120, 3) and s.depth.shape == (8, 80, 120) and s.seg.shape == (8, 80, 120)
    assert s.crops.shape[1:] == (6, 32, 32) and len(s.crops) == len(s.y) == len(s.pos)
    n_obj = sum(len(r["objects"]) for r in s.records)
    assert len(s.y) + s.invisible == n_obj
    row, idx = s.obj[0]
    o = s.records[row]["objects"][idx]
    assert labels.vocab().classes["colour"][s.y[0][labels.ATTRS.index("colour")]] == o["colour"]
    np.testing.assert_allclose(s.pos[0], o["3d_coords"][:2], atol=1e-6)


def test_geometric_position_from_mask_and_depth(train_split):
    err = np.hypot(*(train_split.geo - train_split.pos).T)
    assert np.median(err) < 0.03  # camera model, depth and mask agree with the scene records


def test_training_reduces_both_losses(train_split):
    from v2a_sim.vision import config, train
    torch.set_num_threads(1)
    cfg = config.get("tiny", seg_epochs=4, attr_epochs=4, crop=32)
    _, seg_log = train.train_seg(cfg, train_split, progress=False)
    _, attr_log = train.train_attr(cfg, train_split, None, progress=False)
    assert seg_log[-1]["seg_loss"] < seg_log[0]["seg_loss"]
    assert attr_log[-1]["attr_loss"] < attr_log[0]["attr_loss"]


@pytest.fixture(scope="module")
def checkpoint(rendered, tmp_path_factory):
    from v2a_sim import cli
    ck = tmp_path_factory.mktemp("ck") / "vision.pt"
    assert cli.main(["vision", "train", "--data", str(rendered), "--out", str(ck), "--config", "tiny"]) == 0
    return ck


def test_eval_prints_table5(rendered, checkpoint, capsys):
    from v2a_sim import cli
    capsys.readouterr()
    assert cli.main(["vision", "eval", "--data", str(rendered), "--ckpt", str(checkpoint)]) == 0
    out = capsys.readouterr().out
    assert out.startswith("Table 5")
    for row in ("name", "size", "weight", "colour", "material", "movability", "shape", "overall",
                "position error (m)", "test ours", "benchmark ours"):
        assert row in out


def test_infer_records_load_in_engine_and_twin(rendered, checkpoint, tmp_path):
    from v2a_sim import cli
    from v2a_sim.sim import scene as sim_scene
    out = tmp_path / "inferred.jsonl"
    assert cli.main(["vision", "infer", "--data", str(rendered), "--split", "test", "--ckpt", str(checkpoint),
                     "--out", str(out)]) == 0
    recs = [json.loads(line) for line in out.read_text().splitlines()]
    assert len(recs) == COUNTS["test"]
    for rec in recs:
        assert rec["inferred"] is True
        if rec["objects"]:
            sc = scene_mod.from_record(rec)
            assert len(sc) == len(rec["objects"])
            sim_scene.build(rec)  # the twin accepts it (procedural meshes for category files)


def test_same_seed_same_weights(train_split):
    from v2a_sim.vision import config, train
    torch.set_num_threads(1)
    cfg = config.get("tiny", seg_epochs=1, attr_epochs=1, crop=32)
    a = train.train_attr(cfg, train_split, None, progress=False)[0].state_dict()
    b = train.train_attr(cfg, train_split, None, progress=False)[0].state_dict()
    assert all(torch.equal(a[k], b[k]) for k in a)


def test_infer_from_one_rendered_scene_file(rendered, checkpoint, tmp_path):
    from v2a_sim import cli
    rec = json.loads((rendered / "test" / "scenes.jsonl").read_text().splitlines()[0])
    (tmp_path / "scene.json").write_text(json.dumps(rec))
    frames = tmp_path / "frames"
    assert cli.main(["render", "--scene", str(tmp_path / "scene.json"), "--out", str(frames),
                     "--width", "120", "--height", "80"]) == 0
    out = tmp_path / "one.jsonl"
    assert cli.main(["vision", "infer", "--frames", str(frames), "--ckpt", str(checkpoint), "--out", str(out)]) == 0
    got = json.loads(out.read_text())
    assert got["inferred"] is True and all(o["gt_index"] is None for o in got["objects"])


def test_inferred_scenes_feed_evaluate_through_a_model(checkpoint, tmp_path, capsys):
    """The perception chain: render a dataset split, infer its scenes, a model plans on them, and
    `v2a evaluate` judges the plans (mapped through gt_index) on the ground-truth scenes."""
    from models import fixture
    from v2a_sim import cli
    ds = fixture.write(tmp_path / "ds", seed=2, scenes_per_split=3)
    assert cli.main(["render", "--data", str(ds), "--split", "test", "--width", "120", "--height", "80"]) == 0
    inf = tmp_path / "inf" / "test" / "scenes.jsonl"
    assert cli.main(["vision", "infer", "--data", str(ds), "--split", "test", "--ckpt", str(checkpoint),
                     "--out", str(inf)]) == 0
    model = tmp_path / "mam.pt"
    assert cli.main(["train", "--model", "mam", "--data", str(ds), "--out", str(model), "--config", "tiny",
                     "--epochs", "1"]) == 0
    preds = tmp_path / "p.jsonl"
    capsys.readouterr()
    assert cli.main(["predict", "--model", str(model), "--data", str(ds), "--split", "test", "--out", str(preds),
                     "--scenes", str(inf)]) == 0
    info = json.loads(capsys.readouterr().out)
    gt = {r["index"]: r for r in map(json.loads, (ds / "test" / "scenes.jsonl").read_text().splitlines())}
    qs = [json.loads(line) for line in (ds / "test" / "instructions.jsonl").read_text().splitlines()]
    rows = [json.loads(line) for line in preds.read_text().splitlines()]
    past = 0
    for q, r in zip(qs, rows):
        n = len(gt[q["scene_index"]]["objects"])
        idx = [int(t.split("::")[1]) for t in r["plan"] if t.split("::")[0] in ("move", "avoid")
               and t.split("::")[1].isdigit()]
        past += any(i >= n for i in idx)
    assert past == info["phantom_plans"]  # only phantoms point past the ground-truth scene
    assert cli.main(["evaluate", "--data", str(ds), "--split", "test", "--predictions", str(preds)]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["n"] == len(qs) and rep["predictions"]["matched"] == len(qs)
