"""Reliability of the generator: determinism across workers, resume, atomic files, CLI."""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from engine import scene as scene_mod
from v2a_sim import cli
from v2a_sim.dataset import pipeline, programs, runner


def tree(root: Path) -> dict:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def tiny_one(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("one")
    runner.generate(out, preset="tiny", seed=11, workers=1, progress=False)
    return out


def test_same_bytes_whatever_the_workers(tiny_one, tmp_path):
    runner.generate(tmp_path / "two", preset="tiny", seed=11, workers=2, progress=False)
    a, b = tree(tiny_one), tree(tmp_path / "two")
    assert a == b and "train/instructions.jsonl" in a and not any(".partial" in k for k in a)


def test_another_seed_gives_another_dataset(tiny_one, tmp_path):
    runner.generate(tmp_path / "s", preset="tiny", seed=12, workers=1, progress=False)
    assert tree(tmp_path / "s")["train/scenes.jsonl"] != tree(tiny_one)["train/scenes.jsonl"]


def test_resume_after_an_interruption(tiny_one, tmp_path):
    out = tmp_path / "r"
    assert runner.generate(out, preset="tiny", seed=11, workers=1, progress=False, stop_after=3) is None
    partial = out / ".partial"
    done = sorted(partial.glob("*.done"))
    assert len(done) == 3 and not (out / "dataset.json").exists()
    # a kill during the next chunk: a half-written temp file and a shard without its marker
    job = [j for j in pipeline.jobs(pipeline.PRESETS["tiny"]) if not pipeline.shard_paths(partial, j)[2].exists()][0]
    s_path, i_path, _ = pipeline.shard_paths(partial, job)
    s_path.write_text('{"index": 0, "broken')
    (partial / f".{i_path.name}.tmp999").write_text("half a line")
    meta = runner.generate(out, preset="tiny", seed=11, workers=2, progress=False)
    assert meta["counts"] == json.loads((tiny_one / "dataset.json").read_text())["counts"]
    assert tree(out) == tree(tiny_one)
    # a finished dataset is not regenerated, another seed in the same folder is refused
    assert runner.generate(out, preset="tiny", seed=11, progress=False)["seed"] == 11
    with pytest.raises(Exception, match="already holds a dataset"):
        runner.generate(out, preset="tiny", seed=5, progress=False)


def test_unfinished_run_with_other_settings_is_refused(tmp_path):
    runner.generate(tmp_path, preset="tiny", seed=1, progress=False, stop_after=1)
    with pytest.raises(Exception, match="unfinished run"):
        runner.generate(tmp_path, preset="tiny", seed=2, progress=False)


def test_a_dataset_of_another_catalogue_version_is_not_taken_for_this_one(tiny_one, tmp_path):
    """A catalogue change moves labels and scenes: a finished or unfinished run made with
    another catalogue version is refused, never resumed or returned as if current."""
    old = tmp_path / "old"
    old.mkdir()
    meta = json.loads((tiny_one / "dataset.json").read_text())
    assert meta["catalogue"] == pipeline.config(11, "tiny")["catalogue"]
    (old / "dataset.json").write_text(json.dumps({k: v for k, v in meta.items() if k != "catalogue"}))
    with pytest.raises(Exception, match="catalogue version 1"):
        runner.generate(old, preset="tiny", seed=11, progress=False)
    part = tmp_path / "part"
    runner.generate(part, preset="tiny", seed=11, progress=False, stop_after=1)
    cfg = part / ".partial" / "config.json"
    cfg.write_text(json.dumps({k: v for k, v in json.loads(cfg.read_text()).items() if k != "catalogue"}))
    with pytest.raises(Exception, match="unfinished run"):
        runner.generate(part, preset="tiny", seed=11, progress=False)


def test_layout_gives_the_paper_counts():
    for total in pipeline.PRESETS["paper"].instructions.values():
        n, extra = pipeline.layout(total)
        per = [pipeline.per_scene(k, n, extra) for k in range(n)]
        assert sum(per) == total and set(per) == {9, 10}
        assert all(pipeline.offset(k, n, extra) == sum(per[:k]) for k in (0, 1, n // 2, n - 1))
    assert pipeline.PRESETS["paper"].instructions == {"train": 99876, "val": 14987, "test": 14994,
                                                      "benchmark": 14992}


@pytest.mark.parametrize("argv", [
    ["generate", "--out", "X", "--preset", "huge"],
    ["generate", "--out", "X", "--seed", "abc"],
    ["generate", "--out", "X", "--workers", "0"],
    ["generate"],
    ["stats", "--data", "NOPE"],
])
def test_bad_arguments_exit_2_with_one_line(argv, tmp_path, capsys):
    argv = [a.replace("X", str(tmp_path / "x")).replace("NOPE", str(tmp_path / "nope")) for a in argv]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("v2a") and len(err.splitlines()) == 1


def test_cli_generate_and_stats(tiny_one, tmp_path, capsys):
    assert cli.main(["generate", "--out", str(tmp_path / "c"), "--preset", "tiny", "--seed", "11", "--quiet"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["counts"]["train"]["instructions"] == 95
    assert tree(tmp_path / "c") == tree(tiny_one)
    assert cli.main(["stats", "--data", str(tmp_path / "c"), "--plot", str(tmp_path / "h.png")]) == 0
    st = json.loads(capsys.readouterr().out)
    assert st["splits"]["benchmark"]["instructions"] == 48
    assert sum(v["total"] for v in st["splits"]["train"]["templates"].values()) == 95
    assert sum(st["splits"]["val"]["tasks"].values()) == 48
    assert (tmp_path / "h.png").read_bytes()[:4] == b"\x89PNG"
    assert cli.main(["stats", "--data", str(tmp_path / "c")]) == 0
    assert (tmp_path / "c" / "stats.png").exists()


def test_executor_rejects_ambiguous_and_malformed_programs(tiny_one):
    rec = json.loads((tiny_one / "train" / "scenes.jsonl").read_text().splitlines()[0])
    sc = scene_mod.from_record(rec)
    everything = [{"function": "scene", "inputs": [], "side_inputs": []},
                  {"function": "unique", "inputs": [0], "side_inputs": []},
                  {"function": "pick_up", "inputs": [1], "side_inputs": []}]
    with pytest.raises(programs.ProgramError):
        programs.execute(everything, sc)  # three or more objects are not one
    with pytest.raises(programs.ProgramError):
        programs.execute([{"function": "scene", "inputs": [], "side_inputs": []}], sc)
    with pytest.raises(programs.ProgramError):
        programs.execute([{"function": "filter_colour", "inputs": [3], "side_inputs": ["red"]}], sc)
    one = [{"function": "scene", "inputs": [], "side_inputs": []},
           {"function": "filter_name", "inputs": [0], "side_inputs": [sc.objects[0].name]},
           {"function": "filter_colour", "inputs": [1], "side_inputs": [sc.objects[0].colour]},
           {"function": "filter_size", "inputs": [2], "side_inputs": [sc.objects[0].size]}]
    hits = [i for i, o in enumerate(sc.objects) if (o.name, o.colour, o.size) ==
            (sc.objects[0].name, sc.objects[0].colour, sc.objects[0].size)]
    prog = one + [{"function": "unique", "inputs": [3], "side_inputs": []},
                  {"function": "push_dir", "inputs": [4], "side_inputs": ["left"]}]
    if len(hits) == 1:
        assert programs.execute(prog, rec) == programs.Executed("push_dir", (0,), {"direction": "left"})
