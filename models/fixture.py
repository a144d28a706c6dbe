"""A tiny dataset in the project's file layout, built from the engine alone.

For tests and smoke runs that must not depend on the full generator: 3 to 5
objects per scene on a jittered grid (no overlap), five simple templates
("pick up the red mug", "put the red mug into the white bowl", ...),
CLEVR-style programs in the dataset's node schema, validity and ``gt_plan``
from ``engine.planner.solve``. Seeded: the same seed writes the same bytes.
"""
from __future__ import annotations

import json
import math
import random
from pathlib import Path

from engine import catalogue as cat_mod, geometry, planner, scene as scene_mod
from engine.world import World
from v2a_sim.files import atomic_write

TEMPLATES = (  # (template id, task, text, needs a direction)
    (1, "pick_up", "pick up the {0}", False),
    (2, "open", "open the {0}", False),
    (3, "turn_on", "turn on the {0}", False),
    (4, "push_dir", "push the {0} to the {d}", True),
    (5, "put_in", "put the {0} into the {1}", False),
)
SPOTS = [(x, y) for x in (0.30, 0.48, 0.66) for y in (-0.28, 0.0, 0.28)]


def _object(rng: random.Random, cat, key: str, x: float, y: float) -> dict:
    inst = cat.instances[key]
    v = rng.choice(inst["variants"])
    colour = rng.choice(sorted(cat.palette)) if v["colour"] == "palette" else v["colour"]
    scale = cat.scale(v["scale"])
    yaw = rng.uniform(-0.3, 0.3)
    return {"file": key, "name": inst["name"], "shape": inst["shape"], "size": v["size"],
            "material": v["material"], "colour": colour, "3d_coords": [x, y, 0.0],
            "orientation": [round(math.cos(yaw / 2), 6), 0.0, 0.0, round(math.sin(yaw / 2), 6)],
            "bbox": [round(e * scale, 5) for e in inst["extents"]], "scale_factor": scale,
            "weight_gt": inst["weight_g"], "weight": inst["weight_class"], "movability": inst["movability"],
            "stackable": inst["stackable"], "stack_base": inst["stack_base"], "pickupable": inst["pickupable"]}


def scene(rng: random.Random, index: int, split: str) -> dict:
    cat = cat_mod.load()
    keys = sorted(k for k, v in cat.instances.items() if v["split"] == "train")
    objs, polys = [], []
    for x, y in rng.sample(SPOTS, rng.randint(3, 5)):
        o = _object(rng, cat, rng.choice(keys), x + rng.uniform(-0.02, 0.02), y + rng.uniform(-0.02, 0.02))
        p = geometry.rect(x, y, 0.0, o["bbox"][0] * 1.1, o["bbox"][1] * 1.1)
        if all(geometry.gap(p, q) > 0.01 for q in polys):
            objs.append(o)
            polys.append(p)
    return {"index": index, "split": split, "objects": objs}


def _ref(objs: list, i: int):
    """(phrase, program nodes) naming object i uniquely, or None."""
    o = objs[i]
    for filters in ((("name", o["name"]),), (("colour", o["colour"]), ("name", o["name"]))):
        if sum(all(p[a] == v for a, v in filters) for p in objs) == 1:
            nodes = [("scene", [])] + [(f"filter_{a}", [v]) for a, v in filters] + [("unique", [])]
            return " ".join(v for _, v in filters), nodes
    return None


def _program(refs: list, task: str, side: list) -> list:
    prog, outs = [], []
    for _, nodes in refs:
        for fn, s in nodes:
            ins = [] if fn == "scene" else [len(prog) - 1]
            prog.append({"function": fn, "inputs": ins, "side_inputs": list(s)})
        outs.append(len(prog) - 1)
    prog.append({"function": task, "inputs": outs, "side_inputs": list(side)})
    return prog


def instructions(rng: random.Random, rec: dict, split: str, first: int, per_scene: int) -> list:
    w = World(scene_mod.from_record(rec))
    objs, out = rec["objects"], []
    for _ in range(per_scene * 4):
        if len(out) == per_scene:
            break
        tid, task, text, has_dir = rng.choice(TEMPLATES)
        targets = rng.sample(range(len(objs)), 2 if task == "put_in" else 1)
        refs = [_ref(objs, i) for i in targets]
        if any(r is None for r in refs):
            continue
        params = {"direction": rng.choice(("left", "right", "front", "behind"))} if has_dir else {}
        r = planner.solve(w, task, targets, params)
        if r.plan is None and r.reason.startswith("no plan of at most"):
            continue
        out.append({"id": f"{split}-{first + len(out):07d}", "split": split, "scene_index": rec["index"],
                    "instruction": text.format(*[p for p, _ in refs], d=params.get("direction")),
                    "task_id": {"pick_up": 1, "open": 2, "turn_on": 9, "push_dir": 16, "put_in": 19}[task],
                    "task": task, "template_id": tid, "valid": r.plan is not None, "targets": targets,
                    "params": params, "program": _program(refs, task, list(params.values())),
                    "gt_plan": planner.tokens_for(r)})
    return out


def write(out_dir, seed: int = 0, scenes_per_split: int = 12, per_scene: int = 6) -> Path:
    """Write DIR/<split>/{scenes,instructions}.jsonl and DIR/dataset.json; returns DIR."""
    root = Path(out_dir)
    counts = {}
    for s_no, split in enumerate(("train", "val", "test", "benchmark")):
        rng = random.Random(seed * 101 + s_no)
        scenes, insts = [], []
        for k in range(scenes_per_split):
            rec = scene(rng, k, split)
            scenes.append(rec)
            insts += instructions(rng, rec, split, len(insts), per_scene)
        (root / split).mkdir(parents=True, exist_ok=True)
        _write(root / split / "scenes.jsonl", "".join(json.dumps(r) + "\n" for r in scenes))
        _write(root / split / "instructions.jsonl", "".join(json.dumps(q) + "\n" for q in insts))
        counts[split] = {"scenes": len(scenes), "instructions": len(insts), "valid": sum(q["valid"] for q in insts)}
    _write(root / "dataset.json", json.dumps({"version": "fixture", "seed": seed, "counts": counts}) + "\n")
    return root


def _write(path: Path, text: str) -> None:
    atomic_write(path, text)
