"""``v2a evaluate`` and ``v2a baseline``: exit codes, files, determinism, baselines."""
from __future__ import annotations

import json

import pytest

from v2a_sim import cli
from v2a_sim.evaluation import baselines, data, synthetic

from test_evaluation import write_tiny


def v2a(capsys, *argv):
    rc = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.fixture
def syn(tmp_path):
    return synthetic.write(tmp_path / "data", "test", n_scenes=8, per_scene=8, seed=5)


def test_evaluate_writes_json_markdown_and_plot(capsys, tmp_path):
    root = tmp_path / "d"
    gt = write_tiny(root)
    pred = tmp_path / "p.jsonl"
    data.write_predictions(pred, gt.items())
    rc, out, err = v2a(capsys, "evaluate", "--data", root, "--split", "test", "--predictions", pred,
                       "--out", tmp_path / "r.md", "--plot", tmp_path / "f.png", "--strict")
    assert rc == 0, err
    r = json.loads(out)
    assert r["SR"] == 1.0 and r["n"] == 5
    md = (tmp_path / "r.md").read_text()
    assert "| this run | 100.0 | 100.0 | 100.0 | 100.0 | 1.00 | 100.0 |" in md and "| 9 | turn_on |" in md
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_strict_turns_problems_into_exit_2(capsys, tmp_path):
    root = tmp_path / "d"
    gt = write_tiny(root)
    pred = tmp_path / "p.jsonl"
    rows = [json.dumps({"id": q, "plan": p}) for q, p in gt.items() if q != "q1"]
    pred.write_text("\n".join(rows + ["{oops", json.dumps({"id": "zz", "plan": "INVALID"})]) + "\n")
    rc, out, err = v2a(capsys, "evaluate", "--data", root, "--split", "test", "--predictions", pred)
    assert rc == 0
    r = json.loads(out)
    assert r["issues"]["missing"]["first"] == ["q1"] and r["issues"]["unknown"]["first"] == ["zz"]
    assert r["issues"]["malformed"]["count"] == 1 and r["SR"] == 4 / 5
    rc, out, err = v2a(capsys, "evaluate", "--data", root, "--split", "test", "--predictions", pred, "--strict")
    assert rc == 2 and out == ""
    assert err.count("\n") == 1 and "1 missing" in err and "1 unknown" in err and "1 malformed" in err


@pytest.mark.parametrize("case", ["no_split", "no_dir", "no_preds", "bad_kind", "preds_dir"])
def test_bad_input_exits_2_with_one_line(capsys, tmp_path, case):
    root = tmp_path / "d"
    write_tiny(root)
    pred = tmp_path / "p.jsonl"
    pred.write_text("")
    argv = {"no_split": ["evaluate", "--data", root, "--split", "val", "--predictions", pred],
            "no_dir": ["evaluate", "--data", tmp_path / "x", "--split", "test", "--predictions", pred],
            "no_preds": ["evaluate", "--data", root, "--split", "test", "--predictions", tmp_path / "none"],
            "preds_dir": ["evaluate", "--data", root, "--split", "test", "--predictions", tmp_path],
            "bad_kind": ["baseline", "--data", root, "--split", "test", "--kind", "smart", "--out", pred]}[case]
    rc, out, err = v2a(capsys, *argv)
    assert rc == 2 and err.startswith("v2a") and err.count("\n") == 1 and "Traceback" not in err


def test_every_prediction_missing_is_scored_zero_not_an_error(capsys, tmp_path):
    root = tmp_path / "d"
    write_tiny(root)
    pred = tmp_path / "p.jsonl"
    pred.write_text("")
    rc, out, _ = v2a(capsys, "evaluate", "--data", root, "--split", "test", "--predictions", pred)
    r = json.loads(out)
    assert rc == 0 and r["SR"] == 0.0 and r["issues"]["missing"]["count"] == 5 and r["A_acc"] is None


@pytest.mark.parametrize("kind", baselines.KINDS)
def test_baseline_cli_round_trip(capsys, syn, tmp_path, kind):
    out_file = tmp_path / f"{kind}.jsonl"
    rc, out, err = v2a(capsys, "baseline", "--data", syn, "--split", "test", "--kind", kind, "--out", out_file)
    assert rc == 0, err
    assert json.loads(out)["predictions"] == 64
    rc, out, err = v2a(capsys, "evaluate", "--data", syn, "--split", "test", "--predictions", out_file, "--strict")
    assert rc == 0, err  # every baseline writes one well-formed prediction per instruction
    r = json.loads(out)
    if kind == "oracle":
        assert [r[k] for k in ("SR", "VSR", "ISR", "HSR", "E_score", "A_acc")] == [1.0] * 6
    if kind == "invalid":
        assert r["VSR"] == 0.0 and r["ISR"] == 1.0 and r["HSR"] == 0.0 and r["A_acc"] is None


def test_random_is_seeded_and_deterministic(capsys, syn, tmp_path):
    outs = []
    for name, seed in (("a", 1), ("b", 1), ("c", 2)):
        v2a(capsys, "baseline", "--data", syn, "--split", "test", "--kind", "random", "--seed", seed,
            "--out", tmp_path / name)
        outs.append((tmp_path / name).read_bytes())
    assert outs[0] == outs[1] and outs[0] != outs[2]
    plans = [json.loads(x)["plan"] for x in outs[0].decode().splitlines()]
    lengths = {len(p) for p in plans if p != ["INVALID"]}
    assert min(lengths) >= baselines.RANDOM_LENGTH[0] and max(lengths) <= baselines.RANDOM_LENGTH[1]
    assert 0 < sum(p == ["INVALID"] for p in plans) < len(plans)


def test_blind_prior_never_reads_scenes_or_gt(capsys, syn, tmp_path):
    v2a(capsys, "baseline", "--data", syn, "--split", "test", "--kind", "blind-prior", "--out", tmp_path / "a")
    (syn / "test" / "scenes.jsonl").unlink()
    p = syn / "test" / "instructions.jsonl"
    recs = [json.loads(x) for x in p.read_text().splitlines()]
    for q in recs:
        q["gt_plan"], q["targets"], q["valid"] = ["INVALID"], [0], False
    p.write_text("".join(json.dumps(q) + "\n" for q in recs))
    rc, _, err = v2a(capsys, "baseline", "--data", syn, "--split", "test", "--kind", "blind-prior",
                     "--out", tmp_path / "b")
    assert rc == 0, err
    assert (tmp_path / "a").read_bytes() == (tmp_path / "b").read_bytes()


@pytest.mark.parametrize("task,text", sorted(synthetic.PHRASES.items()))
def test_blind_prior_keywords_find_the_task(task, text):
    assert baselines.guess_task(text.format(a="red mug", b="white bowl", d="left")) == task


def test_blind_prior_plan_shapes():
    assert baselines.blind_prior("turn on the fork") == ["INVALID"]  # forks are never powered
    assert baselines.blind_prior("pick up the plate") == ["move::0", "move::down", "grasp::attach", "move::up"]
    plan = baselines.blind_prior("push the mug to the left of the bowl to the right")
    assert plan[-1] == "move::right"
    assert baselines.named_objects("put the glass bowl into the wine glass") == [("bowl", "glass"), ("wine_glass", "")]


def test_table_puts_baselines_beside_the_paper(capsys, tmp_path):
    from v2a_sim.evaluation import table
    root = synthetic.write(tmp_path / "d", "test", n_scenes=4, per_scene=6, seed=2)
    table.main(["--data", str(root), "--splits", "test", "--work", str(tmp_path / "w")])
    out = capsys.readouterr().out
    assert "| paper: Text LSTM (test) | 32.1 | 3.1 | 61.1 | 5.9 | 1.09 | 12.4 |" in out
    assert "| oracle (test) | 100.0 | 100.0 | 100.0 | 100.0 | 1.00 | 100.0 |" in out
    assert "| invalid (test) |" in out and "| blind-prior (test) |" in out and "seed 2" in out
