"""Learned baselines: vocabularies, subset, training, decoding, checkpoints, neuro-symbolic path."""
from __future__ import annotations

from collections import Counter

import pytest
import torch

from engine import tokens as tok_mod
from engine import tasks as tasks_mod
from models import bundle, configs, data, decode, fixture, symbolic, train
from models.vocab import PlanSpace, program_from_tokens, program_tokens, words

torch.set_num_threads(1)


@pytest.fixture(scope="module")
def ds(tmp_path_factory):
    return fixture.write(tmp_path_factory.mktemp("models_ds"), seed=3)


def _arity(fn):
    return tasks_mod.TASKS[fn].arity if fn in tasks_mod.TASKS else None


def test_words_and_plan_space():
    assert words("Put the RED mug, into the bowl.") == ["put", "the", "red", "mug", "into", "the", "bowl"]
    sp = PlanSpace(6)
    plan = ["avoid::2", "move::5", "move::down", "grasp::soft", "move::up"]
    assert sp.decode(sp.encode(plan)) == plan
    assert sp.object_of(sp.move_id(4)) == 4 and sp.object_of(sp.avoid_id(1)) == 1
    assert sp.object_of(sp.stoi["release"]) == -1
    assert sp.decode(sp.encode(["INVALID"])) == ["INVALID"]


def test_program_tokens_round_trip(ds):
    for it in data.load(ds, "train"):
        prog = it.q["program"]
        assert program_from_tokens(program_tokens(prog), _arity) == prog
    with pytest.raises(ValueError):
        program_from_tokens(["unique"], _arity)
    with pytest.raises(ValueError):
        program_from_tokens(["scene", "scene"], _arity)


def test_gt_program_executes_to_gt_plan(ds):
    """The execution path alone: the gt program, run by the dataset's executor on the
    scene and planned by the engine, gives back every gt plan (valid and invalid)."""
    items = data.load(ds, "test")
    cache = {}
    outs = [symbolic.outcome(program_tokens(it.q["program"]), it.scene, cache) for it in items]
    assert all(o.error is None for o in outs)
    assert [o.plan for o in outs] == [it.q["gt_plan"] for it in items]
    assert {it.q["valid"] for it in items} == {True, False}


def test_wrong_program_is_invalid_not_a_crash(ds):
    it = data.load(ds, "test")[0]
    o = symbolic.outcome(["scene", "filter_name:no such thing", "unique", "pick_up"], it.scene, {})
    assert o.plan == ["INVALID"] and "unique" in o.error
    assert symbolic.outcome(["pick_up"], it.scene, {}).error.startswith("malformed")


def test_subset_uniform_over_templates_and_ratio(ds):
    items = data.load(ds, "train") + data.load(ds, "val")
    sub = data.subset(items, 40, 0.5, seed=1)
    assert len(sub) == 40 and len({id(x) for x in sub}) == 40
    per = Counter(x.q["template_id"] for x in sub)
    assert max(per.values()) - min(per.values()) <= 1
    assert [x.q["id"] for x in data.subset(items, 40, 0.5, seed=1)] == [x.q["id"] for x in sub]
    assert len(data.subset(items, 10 ** 6, 0.5, seed=1)) == len(items)


def _fit(kind, ds, epochs=6):
    cfg = configs.get("tiny", epochs=epochs)
    torch.manual_seed(0)
    items = data.load(ds, "train")
    b = bundle.Bundle.new(kind, cfg, [i.q["instruction"] for i in items], [i.q["program"] for i in items])
    return b, items, cfg


def _loss(b, items):
    b.net.eval()
    with torch.no_grad():
        return sum(decode.nll(b.net, bt, b.mask).item() for bt in data.batches(items, b.encode, 64))


@pytest.mark.parametrize("kind", ["text_lstm", "mam", "neuro_symbolic"])
def test_training_reduces_loss(kind, ds):
    b, items, cfg = _fit(kind, ds)
    before = _loss(b, items)
    cfg = dict(cfg, patience=99, lr=1e-2)
    train.supervised(b, items, items[:16], cfg, seed=0, deadline=float("inf"))
    after = _loss(b, items)
    assert after < 0.7 * before, (before, after)


@pytest.mark.parametrize("kind", ["text_lstm", "mam", "neuro_symbolic"])
def test_predictions_are_plans(kind, ds):
    b, items, cfg = _fit(kind, ds, epochs=2)
    train.supervised(b, items, items[:16], cfg, seed=0, deadline=float("inf"))
    test = data.load(ds, "test")
    plans = b.predict(test)
    assert len(plans) == len(test)
    for it, p in zip(test, plans):
        if p == ["INVALID"]:
            continue
        n = len(it.scene["objects"]) if kind != "text_lstm" else None  # the blind model may name any slot
        tok_mod.parse(p, n)  # raises ParseError when not a plan
        assert "INVALID" not in p


def test_mam_points_only_at_scene_objects(ds):
    b, items, _ = _fit("mam", ds, epochs=1)
    bt = data.batches(items[:8], b.encode, 8)[0]
    st = b.net.start(bt)
    logits, _ = b.net.step(st, torch.full((8,), 2, dtype=torch.long))
    sp = b.out
    for row, n in zip(logits, bt.n_obj.tolist()):
        for i in range(sp.max_objects):
            assert (row[sp.move_id(i)] > -1e8) == (i < n)
            assert (row[sp.avoid_id(i)] > -1e8) == (i < n)


def test_checkpoint_round_trip(ds, tmp_path):
    b, items, cfg = _fit("mam", ds, epochs=1)
    train.supervised(b, items, items[:16], cfg, seed=0, deadline=float("inf"))
    path = tmp_path / "m.pt"
    bundle.save(b, path, extra={"note": "x"})
    b2 = bundle.load(path)
    test = data.load(ds, "test")
    assert b2.kind == "mam" and b2.config == b.config and b2.info == {"note": "x"}
    assert b2.predict(test) == b.predict(test)
    for k, v in b.net.state_dict().items():
        assert torch.equal(v, b2.net.state_dict()[k])


def test_same_seed_same_weights(ds):
    outs = []
    for _ in range(2):
        b, items, cfg = _fit("text_lstm", ds, epochs=1)
        train.supervised(b, items, items[:8], cfg, seed=5, deadline=float("inf"))
        outs.append(b.net.state_dict())
    assert all(torch.equal(outs[0][k], outs[1][k]) for k in outs[0])


def test_reinforce_runs_and_reports_throughput(ds):
    b, items, cfg = _fit("mam", ds, epochs=1)
    r = train.reinforce(b, items, items[:16], dict(cfg, rl_epochs=1), seed=0, deadline=float("inf"))
    assert r["reward_calls"] == 2 * len(items) and r["engine_rewards_per_s"] > 0  # sampled and greedy plans
    assert r["steps"] == -(-len(items) // cfg["rl_batch"])


def test_factored_argmax_prefers_a_kind_over_a_single_token():
    # fixed tokens 0..2, then 2 kinds x 3 objects; INVALID-like token 2 has 0.3, move kind 0.45 in total
    p = torch.tensor([[0.0, 0.1, 0.3, 0.15, 0.2, 0.1, 0.05, 0.05, 0.05]])
    assert decode.factored_argmax(p.log(), None).item() == 2
    assert decode.factored_argmax(p.log(), (3, 3, 2)).item() == 4  # move kind, its best object
    q = torch.tensor([[0.0, 0.6, 0.1, 0.1, 0.05, 0.05, 0.02, 0.03, 0.05]])
    assert decode.factored_argmax(q.log(), (3, 3, 2)).item() == 1
    r = torch.tensor([[0.0, 0.1, 0.1, 0.1, 0.05, 0.05, 0.1, 0.4, 0.1]])
    assert decode.factored_argmax(r.log(), (3, 3, 2)).item() == 7  # avoid kind, object 1


def test_neuro_symbolic_reads_the_scene_it_is_given(ds):
    """Inferred scenes plug in: the same program on a scene whose attributes differ
    (here every object renamed) no longer resolves, and the pipeline says INVALID."""
    it = next(i for i in data.load(ds, "test") if i.q["valid"])
    toks = program_tokens(it.q["program"])
    assert symbolic.outcome(toks, it.scene, {}).plan == it.q["gt_plan"]
    other = dict(it.scene, objects=[dict(o, name="no such thing") for o in it.scene["objects"]])
    o = symbolic.outcome(toks, other, {})
    assert o.plan == ["INVALID"] and o.error is not None


def test_guarded_stops_a_call_that_never_returns():
    import time
    t0 = time.time()
    with pytest.raises(symbolic.Timeout):
        symbolic.guarded(time.sleep, 10, seconds=0.2)
    assert time.time() - t0 < 2
    assert symbolic.guarded(sum, [1, 2]) == 3


def test_self_critical_baseline_is_the_greedy_plans_reward(ds):
    """Under the greedy baseline a sampled plan equal to the greedy one has advantage 0, and a right
    INVALID under the batch baseline is pushed away when valid successes lift the batch mean."""
    b, items, cfg = _fit("mam", ds, epochs=1)
    bt = data.batches(items[:16], b.encode, 16)[0]
    judge = train.Judge()
    with torch.no_grad():
        ids, _ = decode.run(b.net, bt, b.mask, cfg["max_len"], slots=b.slots())
    scfg = dict(cfg, rl_baseline="greedy", reward_valid=1.0, reward_invalid=1.0)
    w = train.ClassWeights(scfg, 0.3, 0.7)
    r = train.rewards(train.successes(judge, bt.items, b.plans(ids, bt.items, {})), bt.items, w)
    assert torch.equal(r - train.baseline(b, bt, r, judge, w, scfg), torch.zeros(len(r)))
    r = torch.tensor([5.0, 0.2, 0.0, 0.0])  # one valid success, one right INVALID
    assert (r - train.baseline(b, bt, r, judge, w, dict(cfg, rl_baseline="batch")))[1] < 0


def test_hsr_weights_are_the_harmonic_means_gradient():
    w = train.ClassWeights({"rl_reward": "hsr"}, 0.3, 0.7)
    wv, wi = w.pair()
    hsr = lambda v, i: 2 * v * i / (v + i)  # noqa: E731
    eps = 1e-6
    assert abs(wv - (hsr(0.3 + eps, 0.7) - hsr(0.3, 0.7)) / eps) < 1e-4
    assert abs(wi - (hsr(0.3, 0.7 + eps) - hsr(0.3, 0.7)) / eps) < 1e-4
    assert wv > wi  # the lagging rate is worth more


def test_reinforce_anchor_adds_supervised_steps(ds, monkeypatch):
    b, items, cfg = _fit("mam", ds, epochs=1)
    calls = []
    real = decode.nll
    monkeypatch.setattr(decode, "nll", lambda *a, **k: calls.append(1) or real(*a, **k))
    r = train.reinforce(b, items, items[:16], dict(cfg, rl_epochs=1, rl_sup_weight=0.5), seed=0,
                        deadline=float("inf"), sup=items[:32])
    assert len(calls) == r["steps"] and set(r["val_after"]) == {"sr", "vsr", "isr", "hsr"}
