"""``v2a train`` and ``v2a predict`` end to end; ``v2a evaluate`` scores what predict writes."""
from __future__ import annotations

import json

import pytest

from models import fixture
from v2a_sim import cli


@pytest.fixture(scope="module")
def ds(tmp_path_factory):
    return fixture.write(tmp_path_factory.mktemp("models_cli_ds"), seed=4, scenes_per_split=6)


def _run(capsys, *argv):
    rc = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.mark.parametrize("kind", ["mam", "neuro_symbolic"])
def test_train_predict_evaluate(kind, ds, tmp_path, capsys):
    ckpt, preds = tmp_path / "m.pt", tmp_path / "p.jsonl"
    rc, out, err = _run(capsys, "train", "--model", kind, "--data", ds, "--out", ckpt,
                        "--config", "tiny", "--epochs", "1", "--seed", "1")
    assert rc == 0, err
    info = json.loads(out)
    assert info["kind"] == kind and ckpt.is_file() and info["epochs_run"] == 1
    rc, out, err = _run(capsys, "predict", "--model", ckpt, "--data", ds, "--split", "test", "--out", preds)
    assert rc == 0, err
    rows = [json.loads(line) for line in preds.read_text().splitlines()]
    ids = [json.loads(line)["id"] for line in (ds / "test" / "instructions.jsonl").read_text().splitlines()]
    assert [r["id"] for r in rows] == ids and all(isinstance(r["plan"], list) for r in rows)
    alt = tmp_path / "p2.jsonl"  # the pluggable scene input: same-schema records read from another file
    rc, _, err = _run(capsys, "predict", "--model", ckpt, "--data", ds, "--split", "test", "--out", alt,
                      "--scenes", ds / "test" / "scenes.jsonl")
    assert rc == 0, err
    assert alt.read_text() == preds.read_text()
    rc, out, err = _run(capsys, "evaluate", "--data", ds, "--split", "test", "--predictions", preds, "--strict")
    assert rc == 0, err
    rep = json.loads(out)
    assert rep["n"] == len(ids) and rep["predictions"]["matched"] == len(ids) and 0.0 <= rep["HSR"] <= 1.0


def test_bad_input_exits_2(ds, tmp_path, capsys):
    rc, _, err = _run(capsys, "predict", "--model", tmp_path / "none.pt", "--data", ds,
                      "--split", "test", "--out", tmp_path / "p.jsonl")
    assert rc == 2 and err.count("\n") == 1 and "no checkpoint" in err
    junk = tmp_path / "junk.pt"
    junk.write_bytes(b"not a checkpoint")
    rc, _, err = _run(capsys, "predict", "--model", junk, "--data", ds, "--split", "test", "--out", tmp_path / "p")
    assert rc == 2 and err.count("\n") == 1
    rc, _, err = _run(capsys, "train", "--model", "mam", "--data", ds, "--out", tmp_path / "m.pt", "--epochs", "0")
    assert rc == 2 and "--epochs" in err
    rc, _, err = _run(capsys, "train", "--model", "gpt", "--data", ds, "--out", tmp_path / "m.pt")
    assert rc == 2 and err.count("\n") == 1
    rc, _, err = _run(capsys, "train", "--model", "mam", "--data", tmp_path / "nodata", "--out", tmp_path / "m.pt")
    assert rc == 2 and err.count("\n") == 1


def test_merge_keeps_scenes_and_ids_apart(ds, tmp_path):
    from models import data, merge
    other = fixture.write(tmp_path / "b", seed=5, scenes_per_split=6)
    meta = merge.merge(tmp_path / "m", [ds, other])
    items = data.load(tmp_path / "m", "test")
    a, b = data.load(ds, "test"), data.load(other, "test")
    assert meta["counts"]["test"]["instructions"] == len(items) == len(a) + len(b)
    assert len({it.q["id"] for it in items}) == len(items)
    assert [it.scene["objects"] for it in items] == [it.scene["objects"] for it in a + b]
