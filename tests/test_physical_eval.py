"""Physical evaluation (``v2a evaluate --physical``): both verdicts, the rollout cache, and the
backends (local processes, Ray) giving the same report bytes."""
from __future__ import annotations

import json
import operator
import os
import socket

import pytest

pytest.importorskip("mujoco")

from v2a_sim import backends
from v2a_sim.evaluation import physical, synthetic


def test_chunks_keep_a_key_together_and_cut_long_runs():
    items = [0, 0, 0, 1, 2, 2]
    assert backends.chunks(items, lambda x: x, 2) == [(0, [0, 0]), (2, [0]), (3, [1]), (4, [2, 2])]
    assert backends.chunks([], None) == []


def test_map_gives_results_in_item_order_for_any_worker_count():
    items = list(range(23))
    want = [-x for x in items]
    assert backends.map(operator.neg, items, key=lambda x: x // 4, workers=1) == want
    assert backends.map(operator.neg, items, key=lambda x: x // 4, workers=2, chunk=3) == want


def test_map_rejects_an_unknown_backend():
    from engine.errors import V2AError
    with pytest.raises(V2AError):
        backends.map(operator.neg, [1], backend="spark")


def test_cache_skips_a_torn_line_and_cuts_it_before_appending(tmp_path):
    p = tmp_path / "c.jsonl"
    p.write_text(json.dumps({"key": "a", "id": "q1", "result": {"x": 1}}) + "\n" + '{"key": "b", "id": "q2", "res')
    c = physical.Cache(p)
    assert c.get("a") == {"x": 1} and c.get("b") is None and c.torn == 1
    c.put("b", "q2", {"x": 2})
    c.close()
    lines = p.read_text().splitlines()
    assert [json.loads(x)["key"] for x in lines] == ["a", "b"]
    assert physical.Cache(p).torn == 0


def test_cache_key_depends_on_plan_catalogue_and_scene():
    q = {"id": "t-1", "task": "pick_up", "targets": [0], "params": {}}
    k = physical.cache_key(q, ["move::0"], "s", 4, "pack")
    assert k == physical.cache_key(dict(q), ["move::0"], "s", 4, "pack")
    others = [(["move::1"], "s", 4, "pack"), (["move::0"], "s", 3, "pack"), (["move::0"], "s2", 4, "pack"),
              (["move::0"], "s", 4, "procedural")]
    assert len({k} | {physical.cache_key(q, *o) for o in others}) == 5


# ------------------------------------------------------------------ end to end on a small split
@pytest.fixture(scope="module")
def split(tmp_path_factory):
    """2 scenes x 3 instructions; predictions: ground truth, a plan with its last token cut, INVALID, and a plan
    for an invalid instruction, so every kind of outcome is there."""
    root = tmp_path_factory.mktemp("phys")
    synthetic.write(root, "test", n_scenes=2, per_scene=3, seed=5)
    insts = [json.loads(x) for x in (root / "test" / "instructions.jsonl").read_text().splitlines()]
    rows = []
    for k, q in enumerate(insts):
        if not q["valid"]:
            plan = ["move::0", "move::down"] if k % 2 else ["INVALID"]
        elif k % 3 == 1 and len(q["gt_plan"]) > 1:
            plan = q["gt_plan"][:-1]
        else:
            plan = q["gt_plan"]
        rows.append({"id": q["id"], "plan": plan})
    pred = root / "pred.jsonl"
    pred.write_text("".join(json.dumps(r) + "\n" for r in rows))
    cache = root / "cache1.jsonl"
    rep, run = physical.evaluate(root, "test", pred, workers=1, cache_path=cache, progress=False)
    return root, pred, cache, rep, run


def _bytes(rep) -> str:
    return json.dumps(rep, sort_keys=True)


def test_both_metric_sets_and_agreement_are_reported(split):
    root, pred, cache, rep, run = split
    assert run["rollouts_run"] == rep["rollouts"]["n"] > 0
    n_plans = sum(json.loads(x)["plan"] != ["INVALID"] for x in pred.read_text().splitlines())
    assert rep["rollouts"]["n"] == n_plans  # no INVALID prediction is rolled out
    for side in ("symbolic", "physical"):
        assert set(rep[side]) == {"SR", "VSR", "ISR", "HSR", "E_score", "A_acc"}
    assert rep["symbolic"]["ISR"] == rep["physical"]["ISR"]  # INVALID is judged the same both ways
    assert len(rep["per_task"]) >= 1 and "VSR_physical" in rep["per_task"][0]
    assert "agreement_valid_rolled_out" in rep["per_template"][0]
    c = rep["agreement"]["confusion_valid"]
    assert sum(c.values()) == rep["rollouts"]["valid"]
    md = physical.markdown(rep)
    assert "| symbolic |" in md and "| physical |" in md


def test_a_rerun_from_the_cache_rolls_nothing_out_and_gives_the_same_report(split):
    root, pred, cache, rep, run = split
    rep2, run2 = physical.evaluate(root, "test", pred, workers=1, cache_path=cache, progress=False)
    assert run2["rollouts_run"] == 0 and run2["rollouts_cached"] == run["rollouts_run"]
    assert _bytes(rep2) == _bytes(rep)


@pytest.mark.slow
def test_a_killed_evaluation_resumes_to_the_same_report(split, tmp_path):
    """A cache cut after its first line with half of the second (what a kill mid-write leaves)."""
    root, pred, cache, rep, run = split
    lines = cache.read_text().splitlines(keepends=True)
    cut = tmp_path / "cut.jsonl"
    cut.write_text(lines[0] + lines[1][: len(lines[1]) // 2])
    rep2, run2 = physical.evaluate(root, "test", pred, workers=1, cache_path=cut, progress=False)
    assert run2["cache_torn_lines"] == 1 and run2["rollouts_run"] == run["rollouts_run"] - 1
    assert _bytes(rep2) == _bytes(rep)
    assert len(cut.read_text().splitlines()) == run["rollouts_run"]


@pytest.mark.slow
def test_two_workers_give_the_same_report_bytes(split):
    root, pred, cache, rep, run = split
    rep2, run2 = physical.evaluate(root, "test", pred, workers=2, cache_path=None, progress=False)
    assert run2["rollouts_run"] == run["rollouts_run"]
    assert _bytes(rep2) == _bytes(rep)


@pytest.mark.render
def test_the_command_writes_json_markdown_and_the_plot(split, tmp_path, capsys):
    from v2a_sim import cli
    root, pred, cache, rep, run = split
    out = tmp_path / "r"
    assert cli.main(["evaluate", "--data", str(root), "--split", "test", "--predictions", str(pred), "--physical",
                     "--cache", str(cache), "--json", f"{out}.json", "--out", f"{out}.md", "--plot", f"{out}.png",
                     "--quiet"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["run"]["rollouts_run"] == 0 and summary["physical"] == rep["physical"]
    written = json.loads((tmp_path / "r.json").read_text())
    assert written["predictions"].pop("file") == str(pred)
    assert written == json.loads(json.dumps(rep))
    assert (tmp_path / "r.md").read_text().startswith("# V2A physical evaluation")
    assert (tmp_path / "r.png").read_bytes()[:4] == b"\x89PNG"


def test_the_command_rejects_address_without_ray(split, capsys):
    from v2a_sim import cli
    root, pred, cache, rep, run = split
    assert cli.main(["evaluate", "--data", str(root), "--split", "test", "--predictions", str(pred), "--physical",
                     "--no-cache", "--address", "auto"]) == 2


# ------------------------------------------------------------------ Ray
def _listeners() -> set:
    """(address, port) of every listening TCP socket on this machine (IPv4 and IPv6)."""
    out = set()
    for name in ("/proc/net/tcp", "/proc/net/tcp6"):
        if not os.path.exists(name):
            continue
        with open(name) as fh:
            lines = fh.read().splitlines()[1:]
        for line in lines:
            f = line.split()
            if f[3] != "0A":  # LISTEN
                continue
            addr, port = f[1].split(":")
            raw = bytes.fromhex(addr)
            if len(raw) == 4:
                ip = socket.inet_ntop(socket.AF_INET, raw[::-1])
            else:
                ip = socket.inet_ntop(socket.AF_INET6, b"".join(raw[i:i + 4][::-1] for i in range(0, 16, 4)))
            out.add((ip, int(port, 16)))
    return out


def _loopback(ip: str) -> bool:
    return ip.startswith("127.") or ip in ("::1", "::ffff:127.0.0.1") or ip.startswith("::ffff:127.")


@pytest.mark.slow
def test_ray_gives_the_local_report_and_listens_only_on_loopback(split):
    ray = pytest.importorskip("ray", reason="Ray is the optional extra v2a-sim[ray]")
    root, pred, cache, rep, run = split
    before = _listeners()
    assert backends.ray_init(None, num_cpus=2)
    try:
        new = _listeners() - before
        assert new and all(_loopback(ip) for ip, _ in new), sorted(new)
        assert backends.map(operator.neg, list(range(9)), key=lambda x: x // 2, workers=2, backend="ray") == \
            [-x for x in range(9)]
        rep2, run2 = physical.evaluate(root, "test", pred, workers=2, backend="ray", cache_path=None, progress=False)
    finally:
        ray.shutdown()
    assert run2["rollouts_run"] == run["rollouts_run"]
    assert _bytes(rep2) == _bytes(rep)
