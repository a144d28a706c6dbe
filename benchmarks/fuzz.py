"""Fuzz the boundaries: generated plans through the checker, malformed files through the CLI.

    python benchmarks/fuzz.py [--plans 100000] [--files 500] [--subprocess 30] [--seed 0]

Prints one JSON line. Healthy means every count below is zero:

- ``plan_exceptions``: plans for which ``engine.checker.check`` raised instead of giving a
  verdict; ``plan_non_json``: verdicts whose ``as_dict()`` is not strict JSON;
  ``plan_grammar_mismatch``: plans the checker and the environment's token parser
  (``engine.tokens.parse_token``, what ``v2a_sim.envs`` calls) disagree on.
- ``cli_tracebacks``: CLI runs that raised out of ``v2a_sim.cli.main`` or printed a traceback;
  ``cli_wrong_exit``: runs whose exit code is not the one expected (2 for a bad file or value,
  0 where the input is fine and the bad part is judged, e.g. a plan that does not parse);
  ``cli_bad_error_line``: exit-2 runs whose stderr is not exactly one ``v2a: error:`` line;
  ``cli_non_json``: exit-0 runs whose stdout is not strict JSON (no NaN).
- the same four for the ``--subprocess`` sample, run as real ``python -m v2a_sim`` processes.

The CLI cases are built from a MuBlE scene file (tests/muble_writer.py), one of our scene
records, a small synthetic dataset and a few checkpoints, each broken one way.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import random
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]
os.environ.setdefault("MUJOCO_GL", "egl")

NAN = float("nan")
INF = float("inf")

# ---------------------------------------------------------------- plans


def plan_tokens(rng: random.Random, n: int) -> list:
    from engine.tokens import vocabulary
    good = list(vocabulary(n))
    odd = ["move::０", "move::²", "move::١", "avoid::٣", "move::" + "9" * 5000, "move::00", "move::-1",
           "move::" + str(n), "move::99", "move:: 1", "move::1 ", "MOVE::1", "grasp::", "grasp::firm", "",
           " ", "INVALID", "move::1e3", "move::0x1", "move::½", "avoid::", "::", "move", "\x00", "move::𝟏",
           "measure::weight\n", "x" * 300]
    weird = [None, 1, 1.5, NAN, INF, True, [], {}, ["move::0"], {"a": 1}]
    k = rng.randrange(12)
    length = rng.choice((0, 1, 2, 3, 5, 8, 13, 40))
    if k < 6:  # valid tokens, sometimes one odd one in
        toks = [rng.choice(good) for _ in range(length)]
        if toks and k >= 3:
            toks[rng.randrange(len(toks))] = rng.choice(odd)
        return toks
    if k < 8:
        toks = [rng.choice(good + odd) for _ in range(length)]
        if toks and k == 7:
            toks[rng.randrange(len(toks))] = rng.choice(weird)
        return toks
    if k == 8:
        return " ".join(rng.choice(good + odd[:20]) for _ in range(length))
    if k == 9:
        try:
            return json.dumps([rng.choice(good + odd) for _ in range(length)])
        except ValueError:
            return "[]"
    if k == 10:
        depth = rng.choice((2, 50, 1000, 5000))
        return "[" * depth + "]" * rng.choice((0, depth))
    return rng.choice(["[", "[1, 2]", "[null]", '["move::0", NaN]', "{}", '"move::0"', "", "   ", "INVALID",
                       "[\"INVALID\"]", "[[[]]]", 5, None, NAN, ["INVALID", "INVALID"], ("move::0",)])


def fuzz_plans(n_plans: int, seed: int) -> dict:
    from engine import checker, scene as scene_mod, tokens
    from engine.errors import ParseError
    from engine.tasks import TASKS
    from engine.world import World
    from muble_writer import scene as muble_scene
    from v2a_sim.sim.sampler import random_scene
    rng = random.Random(seed)
    worlds = [World(scene_mod.from_record(muble_scene(s))) for s in range(2)]
    worlds += [World(scene_mod.from_record(random_scene(random.Random(s)))) for s in range(3)]
    tasks = sorted(TASKS)
    exc = non_json = mismatch = 0
    examples = []
    t0 = time.perf_counter()
    for _ in range(n_plans):
        w = rng.choice(worlds)
        plan = plan_tokens(rng, w.n)
        task = rng.choice(tasks + [None])
        t = TASKS.get(task)
        targets = tuple(rng.randrange(w.n) for _ in range(t.arity if t else 1))
        try:
            v = checker.check(w, plan, task, targets, None)
        except Exception as e:  # a TaskError for targets the task does not take is bad input, not a plan
            from engine.errors import TaskError
            if isinstance(e, TaskError):
                continue
            exc += 1
            if len(examples) < 5:
                examples.append(f"{type(e).__name__}: {str(e)[:80]} <- {str(plan)[:60]!r}")
            continue
        try:
            json.dumps(v.as_dict(), allow_nan=False)
        except (TypeError, ValueError):
            non_json += 1
        # the environment parses one token at a time with tokens.parse_token: same grammar
        if isinstance(plan, list) and plan and v.error == "parse" and v.step is not None:
            try:
                tokens.parse_token(plan[v.step], v.step, w.n)
                mismatch += 1
            except ParseError:
                pass
        elif isinstance(plan, list) and v.error not in ("parse",) and plan != ["INVALID"]:
            for k, tok in enumerate(plan):
                try:
                    tokens.parse_token(tok, k, w.n)
                except ParseError:
                    mismatch += 1
                    break
    dt = time.perf_counter() - t0
    return {"plans": n_plans, "plan_exceptions": exc, "plan_non_json": non_json,
            "plan_grammar_mismatch": mismatch, "plans_per_s": round(n_plans / dt), "plan_examples": examples}


# ---------------------------------------------------------------- malformed files

BAD = {
    "3d_coords": [[NAN, 0.0, 0.0], [INF, 0.0, 0.0], [1e300, 0.0, 0.0], [0.5, 0.0], "abc", [0.5, "a", 0.0], 5,
                  {}, [0.5, 5.0, 0.0], [True, 0.0, 0.0], [-3.0, 0.0, 0.0], [0.5, 0.0, 9.0], None],
    "bbox": [0, [0.0, 0.1, 0.1], [-0.1, 0.1, 0.1], [NAN, 0.1, 0.1], [1e300, 0.1, 0.1], "x", [0.1, 0.1],
             {"x": 0.1}, {"x": 0.1, "y": 0.1, "z": "a"}, [2.0, 0.1, 0.1], {"x": INF, "y": 0.1, "z": 0.1},
             ["0.1", "0.1", "0.1"], [0.1, 0.1, 0.0001]],
    "orientation": [[1.0, 0.0], "q", [0.0, 0.0, 0.0, 0.0], [NAN, 0.0, 0.0, 1.0], 7, [1, 0, 0, INF]],
    "scale_factor": ["0.6", -1, 0, NAN, 1e300, [0.6], True],
    "weight_gt": ["heavy", -5, 0, NAN, INF, 1e300, [1], True],
    "stackable": ["yes", 1, [True]], "pickupable": ["no", 0.0],
    "name": [5, [], {}, "x" * 1000], "file": [5, []],
    "material": [5, "plasma", []], "colour": [5, ["red"]], "shape": [3, {}], "size": [1, []],
    "movability": [False, ["portable"]], "weight": [1, []],
}


def _dump(value) -> str:
    return json.dumps(value)  # NaN / Infinity written as their JS names, as a careless writer would


def malformed_scenes(rng: random.Random, base_muble: dict, base_ours: dict) -> list:
    """(file text or bytes, description) of broken scene files."""
    out = []
    for field, values in BAD.items():
        for v in values:
            base = rng.choice((base_muble, base_ours))
            rec = json.loads(json.dumps(base))
            k = rng.randrange(len(rec["objects"]))
            rec["objects"][k][field] = v
            if field == "3d_coords" and v is None:
                del rec["objects"][k][field]
            out.append((_dump(rec), f"object {k} {field}={str(v)[:30]}"))
    rec = json.loads(json.dumps(base_muble))
    rec["objects"][0].update(file="spaceship1", name="spaceship")  # neither a known file nor a category
    out.append((_dump(rec), "object 0 of no known category"))
    for bad_obj in (5, [], "str", None, [1, 2, 3]):
        rec = json.loads(json.dumps(base_muble))
        rec["objects"][0] = bad_obj
        out.append((_dump(rec), f"object 0 is {bad_obj!r}"))
    for objs in ([], {}, "x", None, 5):
        out.append((_dump({"objects": objs}), f"objects={objs!r}"))
    big = json.loads(json.dumps(base_ours))
    big["objects"] = (big["objects"] * 200)[:500]
    out.append((_dump(big), "500 objects"))
    eleven = json.loads(json.dumps(base_ours))
    eleven["objects"] = (eleven["objects"] * 11)[:11]
    out.append((_dump(eleven), "11 objects"))
    for rels in ("x", {"left": 5}, {"left": [[9]] * 4, "right": [], "front": [], "behind": []}, [],
                 {r: [["a"]] * 4 for r in ("left", "right", "front", "behind")}):
        rec = json.loads(json.dumps(base_muble))
        rec["relationships"] = rels
        out.append((_dump(rec), f"relationships={str(rels)[:30]}"))
    out += [("[" * 1000 + "]" * 1000, "list nested 1000 deep"), ('{"objects": ' + "[" * 1000 + "]" * 1000 + "}",
            "objects nested 1000 deep"), ("", "empty file"), ("{", "truncated"), ("[]", "a list"),
            ("5", "a number"), ('"scene"', "a string"), ("null", "null"), (b"\xff\xfe\x00bad", "not UTF-8"),
            (json.dumps(base_muble)[:-40], "cut short"), ('{"objects": [NaN]}', "NaN object"),
            (_dump({"info": {}, "scenes": "x"}), "scenes not a list"), (_dump({"info": {}, "scenes": []}), "no scenes"),
            (_dump({"info": {}, "scenes": [5]}), "scenes[0] a number")]
    return out


def _write(path: Path, data) -> str:
    if isinstance(data, bytes):
        path.write_bytes(data)
    else:
        path.write_text(data)
    return str(path)


def cli_cases(tmp: Path, rng: random.Random, n_random: int = 400) -> tuple:
    """([(argv, expected exit codes, description)], number of malformed files written)."""
    import torch

    from muble_writer import combined, scene as muble_scene
    from v2a_sim.evaluation import synthetic
    from v2a_sim.sim.sampler import random_scene
    base_m = muble_scene(1)
    base_o = random_scene(random.Random(2), 4)
    good = _write(tmp / "good.json", json.dumps(base_m))
    comb = _write(tmp / "combined.json", json.dumps(combined([muble_scene(i, index=i) for i in range(3)])))
    cases = []
    commands = (
        lambda f: ["plan", "--scene", f, "--task", "pick_up", "--targets", "0"],
        lambda f: ["check", "--scene", f, "--task", "pick_up", "--targets", "0", "--plan", "move::0 move::down"],
        lambda f: ["render", "--scene", f, "--out", str(tmp / "render_out")],
        lambda f: ["rollout", "--scene", f, "--task", "pick_up", "--targets", "0", "--plan", "move::0"],
    )
    files = 0
    for k, (data, what) in enumerate(malformed_scenes(rng, base_m, base_o)):
        f = _write(tmp / f"scene_{k}.json", data)
        files += 1
        for c in commands:
            cases.append((c(f), {2}, f"scene {what}"))
    # more files: two or three bad fields at once, each file through one command
    fields = sorted(BAD)
    for k in range(n_random):
        rec = json.loads(json.dumps(rng.choice((base_m, base_o))))
        what = []
        for _ in range(rng.randint(2, 3)):
            field = rng.choice(fields)
            v = rng.choice([x for x in BAD[field] if x is not None])
            j = rng.randrange(len(rec["objects"]))
            rec["objects"][j][field] = v
            what.append(f"{j}.{field}")
        f = _write(tmp / f"scene_r{k}.json", _dump(rec))
        files += 1
        cases.append((commands[k % len(commands)](f), {2}, f"scene {' '.join(what)}"))
    # SHOP-VRB files broken where only they can be
    from muble_writer import shop_vrb_scene
    sv = shop_vrb_scene(0)
    sv_breaks = [("directions", None), ("directions", {"front": [0, 0, 1], "right": [0, 1, 0]}),
                 ("directions", {"front": [NAN, 0, 0], "right": [0, 1, 0]}), ("directions", "x")]
    for k, (key, v) in enumerate(sv_breaks):
        rec = json.loads(json.dumps(sv))
        if v is None:
            del rec[key]
        else:
            rec[key] = v
        f = _write(tmp / f"shop_vrb_{k}.json", _dump(rec))
        files += 1
        cases.append((commands[k % 4](f), {2}, f"SHOP-VRB {key}={str(v)[:20]}"))
    for k, (field, v) in enumerate((("name", "spaceship"), ("name", 5), ("3d_coords", [NAN, 0, 0]),
                                    ("rotation", "x"), ("3d_coords", "a"), ("rotation", INF))):
        rec = json.loads(json.dumps(sv))
        rec["objects"][1][field] = v
        f = _write(tmp / f"shop_vrb_o{k}.json", _dump(rec))
        files += 1
        cases.append((commands[k % 4](f), {2}, f"SHOP-VRB object 1 {field}={str(v)[:20]}"))
    # command-line values
    task = ["--task", "pick_up"]
    for tg in ("０", "²", "١", "9" * 5000, "-1", "0,1,2", "", "a", "0,,1", "99", " 0"):
        cases.append((["plan", "--scene", good, *task, "--targets", tg], {2}, f"--targets {tg[:10]!r}"))
    for t in ("fly", "", "x" * 5000, "pick_up\x00"):
        cases.append((["plan", "--scene", good, "--task", t, "--targets", "0"], {2}, f"--task {t[:10]!r}"))
    for prm in ("direction", "=left", "direction=up", "x=y"):
        cases.append((["plan", "--scene", good, "--task", "push_dir", "--targets", "0", "--param", prm], {2},
                      f"--param {prm}"))
    for idx in ("-1", "x", "99", "３", "1.0", "9" * 40):
        cases.append((["plan", "--scene", comb, "--index", idx, *task, "--targets", "0"], {2}, f"--index {idx[:10]}"))
    cases.append((["plan", "--scene", comb, *task, "--targets", "0"], {2}, "combined file without --index"))
    cases.append((["plan", "--scene", str(tmp / "missing.json"), *task, "--targets", "0"], {2}, "no such file"))
    cases.append((["plan", "--scene", str(tmp), *task, "--targets", "0"], {2}, "a folder as --scene"))
    for plan in ("move::０", "move::²", "move::١", "move::" + "9" * 5000, "[" * 1000, "[", "[1]", '["a", NaN]',
                 "INVALID INVALID", "", "[]", "move::0 " * 3000, '[' * 1000 + ']' * 1000, "\udcff"):
        for cmd in ("check", "rollout"):
            cases.append(([cmd, "--scene", good, *task, "--targets", "0", "--plan", plan], {0},
                          f"{cmd} --plan {plan[:12]!r}"))
    cases.append((["rollout", "--scene", good, *task, "--targets", "0", "--plan", "move::0", "--video",
                   str(tmp / "no" / "such" / "v.mp4")], {2}, "--video in a missing folder"))
    for size in ("0x0", "99999x10", "axb", "10", "-5x-5"):
        cases.append((["rollout", "--scene", good, *task, "--targets", "0", "--plan", "move::0", "--size", size],
                      {2}, f"--size {size}"))
    cases.append((["render", "--scene", good, "--out", str(tmp / "no" / "such" / "dir")], {2}, "render --out missing"))
    cases.append((["render", "--scene", good, "--out", good], {2}, "render --out a file"))
    for wh in (("--width", "0"), ("--width", "100000"), ("--height", "-3"), ("--camera", "nope")):
        cases.append((["render", "--scene", good, "--out", str(tmp / "r2"), *wh], {2}, f"render {wh}"))
    # a dataset, broken one record at a time
    data = tmp / "data"
    synthetic.write(data, "test", n_scenes=3, per_scene=3, seed=1)
    insts = [json.loads(x) for x in (data / "test" / "instructions.jsonl").read_text().splitlines()]
    scenes = [json.loads(x) for x in (data / "test" / "scenes.jsonl").read_text().splitlines()]
    preds = tmp / "preds.jsonl"
    preds.write_text("".join(json.dumps({"id": q["id"], "plan": q["gt_plan"]}) + "\n" for q in insts))
    inst_breaks = [("scene_index", [0]), ("scene_index", None), ("scene_index", "0"), ("scene_index", 99),
                   ("params", []), ("params", "x"), ("targets", [[0]]), ("targets", [NAN]), ("targets", []),
                   ("targets", [99]), ("gt_plan", []), ("gt_plan", "move::0"), ("gt_plan", [1]), ("id", None),
                   ("id", [1]), ("valid", "yes"), ("task", 5), ("template_id", [1]), ("instruction", 5)]
    mk = 0

    def dataset(mut_insts=None, mut_scenes=None, meta=None, raw_inst=None) -> str:
        nonlocal mk
        nonlocal files
        mk += 1
        files += 1
        d = tmp / f"data_{mk}"
        (d / "test").mkdir(parents=True)
        (d / "dataset.json").write_text(meta if meta is not None else (data / "dataset.json").read_text())
        lines = [json.dumps(q) for q in (mut_insts or insts)]
        if raw_inst is not None:
            lines[0] = raw_inst
        text = "\n".join(lines) + "\n"
        (d / "test" / "instructions.jsonl").write_bytes(text.encode("utf-8", "surrogateescape"))
        (d / "test" / "scenes.jsonl").write_text("".join(json.dumps(s) + "\n" for s in (mut_scenes or scenes)))
        return str(d)

    def data_commands(d, reads_instructions=True):
        return [["evaluate", "--data", d, "--split", "test", "--predictions", str(preds)],
                ["stats", "--data", d, "--plot", str(tmp / "stats.png")],
                ["compare", "--data", d, "--split", "test", "--limit", "1", "--quiet"],
                ["render", "--data", d, "--split", "test", "--limit", "1"],
                ["predict", "--model", str(tmp / "no_model.pt"), "--data", d, "--split", "test",
                 "--out", str(tmp / "p.jsonl")]]

    for key, v in inst_breaks:
        q = [dict(x) for x in insts]
        q[0][key] = v
        for argv in data_commands(dataset(q))[:3]:
            cases.append((argv, {2}, f"instruction {key}={str(v)[:12]}"))
    q = [dict(x) for x in insts]
    del q[0]["gt_plan"]
    for argv in data_commands(dataset(q))[:3]:
        cases.append((argv, {2}, "instruction lacks gt_plan"))
    for raw, what in (("\udcff\udcfe", "non-UTF-8 line"), ("[1, 2]", "a list line"), ("{", "truncated line"),
                      ("[" * 1000 + "]" * 1000, "line nested 1000 deep"), ('{"id": NaN}', "NaN line")):
        for argv in data_commands(dataset(raw_inst=raw))[:3]:
            cases.append((argv, {2}, f"instructions {what}"))
    for meta, what in (("[]", "dataset.json a list"), ("{", "dataset.json truncated"), ("5", "dataset.json 5")):
        for argv in data_commands(dataset(meta=meta))[:2]:
            cases.append((argv, {2}, what))
    for sdata, what in malformed_scenes(rng, scenes[0], scenes[0])[::3]:
        if isinstance(sdata, bytes) or "\n" in sdata:
            continue
        try:
            rec = json.loads(sdata)
        except (ValueError, RecursionError):
            continue
        if isinstance(rec, dict) and "objects" in rec:
            rec.setdefault("index", 0)
        s = list(scenes)
        s[0] = rec
        for argv in data_commands(dataset(mut_scenes=s))[:4:1]:
            cases.append((argv, {2}, f"scenes.jsonl {what}"))
    # predictions: a bad line is judged (exit 0), an unreadable file is exit 2
    good_data = str(data)
    plines = [json.dumps({"id": insts[0]["id"], "plan": ["move::０"]}), json.dumps({"id": None, "plan": []}),
              "[1]", "{", '{"id": "x", "plan": NaN}', "[" * 1000, json.dumps({"id": insts[1]["id"], "plan": 5}),
              json.dumps({"id": insts[2]["id"], "plan": "move::" + "9" * 5000})]
    for k, line in enumerate(plines):
        pf = _write(tmp / f"preds_{k}.jsonl", line + "\n")
        files += 1
        cases.append((["evaluate", "--data", good_data, "--split", "test", "--predictions", pf], {0},
                      f"prediction line {line[:15]!r}"))
    pf = _write(tmp / "preds_bad.jsonl", b"\xff\xfe")
    cases.append((["evaluate", "--data", good_data, "--split", "test", "--predictions", pf], {2},
                  "predictions not UTF-8"))
    for opt in (["--out", str(tmp / "no" / "r.md")], ["--plot", str(tmp / "no" / "f.png")], ["--out", str(tmp)]):
        cases.append((["evaluate", "--data", good_data, "--split", "test", "--predictions", str(preds), *opt], {2},
                      f"evaluate {opt[0]} bad path"))
    for split in ("../data", "", "te/st", "x" * 100):
        cases.append((["evaluate", "--data", good_data, "--split", split, "--predictions", str(preds)], {2},
                      f"--split {split[:10]!r}"))
    for out in (str(tmp) + "/", str(tmp / "no" / "rep"), str(tmp / ".json"), str(tmp)):
        cases.append((["compare", "--data", good_data, "--split", "test", "--out", out, "--quiet"], {2},
                      f"compare --out {out[-8:]!r}"))
    # checkpoints that load but hold the wrong contents
    from models import bundle as B, configs, features
    cfg = dict(configs.get("tiny")) if hasattr(configs, "get") else {"emb": 8, "hidden": 8, "proj": 8,
                                                                         "max_objects": 10, "max_len": 32}
    st = {"format": B.FORMAT, "kind": "mam", "config": cfg, "words": ["<pad>", "<unk>", "pick"], "out": 10,
          "features": {"values": features.catalogue_values()}, "weights": {}, "info": {}}
    breaks = [None, [], "text", {"format": "other"}, {**st, "kind": "gpt"}, {**st, "config": []},
              {**st, "config": {**cfg, "emb": "8"}}, {**st, "config": {**cfg, "emb": 0}}, {**st, "words": 5},
              {**st, "words": []}, {**st, "out": []}, {**st, "out": 0}, {**st, "features": {}},
              {**st, "features": {"values": {"name": [1]}}}, {**st, "weights": {"x": torch.zeros(2)}},
              {**st, "weights": []}, {**st, "info": 5}, {k: v for k, v in st.items() if k != "weights"},
              {**st, "kind": "neuro_symbolic", "out": 10}, torch.zeros(3)]
    for k, b in enumerate(breaks):
        path = tmp / f"ckpt_{k}.pt"
        torch.save(b, path)
        files += 1
        cases.append((["predict", "--model", str(path), "--data", good_data, "--split", "test", "--out",
                       str(tmp / "p.jsonl")], {2}, f"checkpoint break {k}"))
    for raw, what in ((b"", "empty checkpoint"), (b"not a checkpoint", "text checkpoint"),
                      (b"PK\x03\x04junk", "bad zip")):
        path = tmp / f"ckpt_{what.replace(' ', '_')}.pt"
        path.write_bytes(raw)
        files += 1
        cases.append((["predict", "--model", str(path), "--data", good_data, "--split", "test", "--out",
                       str(tmp / "p.jsonl")], {2}, what))
    # generate: bad values, and an --out in a folder that does not exist
    for extra in (["--seed", "x"], ["--seed", "²"], ["--seed", "9" * 5000], ["--workers", "0"], ["--preset", "huge"]):
        cases.append((["generate", "--out", str(tmp / "gen"), "--quiet", *extra], {2}, f"generate {extra}"))
    cases.append((["generate", "--out", str(tmp / "no" / "such" / "gen"), "--quiet"], {2}, "generate --out missing"))
    return cases, files


def run_inprocess(argv) -> tuple:
    """(rc, stdout, stderr, raised) of v2a_sim.cli.main(argv), as a process would show them."""
    from v2a_sim import cli
    out, err = io.StringIO(), io.StringIO()
    raised = None
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = cli.main(argv)
        except SystemExit as e:
            rc = e.code if isinstance(e.code, int) else 1
        except BaseException as e:  # what a process would print as a traceback
            rc, raised = 1, f"{type(e).__name__}: {str(e)[:100]}"
    return rc, out.getvalue(), err.getvalue(), raised


def run_subprocess(argv) -> tuple:
    p = subprocess.run([sys.executable, "-m", "v2a_sim", *argv], capture_output=True, text=True, cwd=ROOT,
                       env={**os.environ, "PYTHONPATH": str(ROOT)}, errors="replace", timeout=300)
    return p.returncode, p.stdout, p.stderr, None


def _strict_json(text: str) -> bool:
    def no_constant(name):
        raise ValueError(name)
    try:
        for line in text.splitlines():
            if line.strip():
                json.loads(line, parse_constant=no_constant)
        return bool(text.strip())
    except ValueError:
        return False


def judge(cases, runner) -> dict:
    c = {"tracebacks": 0, "wrong_exit": 0, "bad_error_line": 0, "non_json": 0}
    examples = []
    for argv, want, what in cases:
        rc, out, err, raised = runner(argv)
        bad = []
        if raised or "Traceback" in err:
            c["tracebacks"] += 1
            bad.append(f"traceback {raised or err.strip().splitlines()[-1][:100]}")
        if rc not in want:
            c["wrong_exit"] += 1
            bad.append(f"exit {rc} (want {sorted(want)}) {err.strip()[:120]}")
        if rc == 2:
            lines = err.strip().splitlines()
            if len(lines) != 1 or not lines[0].startswith("v2a: error: "):
                c["bad_error_line"] += 1
                bad.append(f"stderr {err.strip()[:120]!r}")
        if rc == 0 and not _strict_json(out):
            c["non_json"] += 1
            bad.append(f"stdout {out[:80]!r}")
        if bad and len(examples) < 12:
            examples.append(f"{what}: {'; '.join(bad)}")
    c["examples"] = examples
    return c


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plans", type=int, default=100_000)
    ap.add_argument("--files", type=int, default=500, help="at least this many malformed files through the CLI")
    ap.add_argument("--subprocess", type=int, default=30, help="CLI cases also run as real processes")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--quiet-examples", action="store_true")
    a = ap.parse_args(argv)
    sys.setrecursionlimit(max(sys.getrecursionlimit(), 1000))
    res = fuzz_plans(a.plans, a.seed)
    rng = random.Random(a.seed)
    with tempfile.TemporaryDirectory() as d:
        cases, files = cli_cases(Path(d), rng, max(0, a.files - 150))
        assert files >= a.files, f"only {files} malformed files"
        t0 = time.perf_counter()
        inproc = judge(cases, run_inprocess)
        dt = time.perf_counter() - t0
        sample = random.Random(a.seed + 1).sample(cases, min(a.subprocess, len(cases)))
        t1 = time.perf_counter()
        sub = judge(sample, run_subprocess)
        dt_sub = time.perf_counter() - t1
    res.update({"malformed_files": files, "cli_cases": len(cases), **{f"cli_{k}": v for k, v in inproc.items()},
                "cli_cases_per_s": round(len(cases) / dt, 1), "subprocess_cases": len(sample),
                **{f"subprocess_{k}": v for k, v in sub.items()},
                "subprocess_cases_per_s": round(len(sample) / dt_sub, 2)})
    if a.quiet_examples:
        res = {k: v for k, v in res.items() if not k.endswith("examples")}
    print(json.dumps(res, allow_nan=False))
    zero = ("plan_exceptions", "plan_non_json", "plan_grammar_mismatch", "cli_tracebacks", "cli_wrong_exit",
            "cli_bad_error_line", "cli_non_json", "subprocess_tracebacks", "subprocess_wrong_exit",
            "subprocess_bad_error_line", "subprocess_non_json")
    return 0 if all(res[k] == 0 for k in zero) else 1


if __name__ == "__main__":
    sys.exit(main())
