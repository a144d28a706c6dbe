"""A small dataset writer for tests and benchmarks, independent of ``v2a generate``.

It writes the agreed layout (``DIR/<split>/scenes.jsonl``,
``DIR/<split>/instructions.jsonl``, ``DIR/dataset.json``) from engine scenes:
random catalogue objects on a grid, random (task, targets, params) per scene,
and ground truth from ``engine.planner.solve``. The instruction text is a plain
English line built from the task and the objects' names, good enough for the
blind-prior baseline's keyword rules; it is not the generator's templates.
"""
from __future__ import annotations

import json
import random
from pathlib import Path

from engine import catalogue as cat_mod
from engine import planner, scene as scene_mod, tasks as tasks_mod
from engine.tokens import DIRS
from engine.world import World
from v2a_sim.files import atomic_write

PHRASES = {  # task -> text with {a}, {b}, {d}; also a template id base
    "pick_up": "pick up the {a}", "open": "open the {a}", "measure_weight": "measure the weight of the {a}",
    "measure_stiffness": "measure the stiffness of the {a}", "measure_roughness": "how rough is the {a}",
    "measure_elasticity": "measure the elasticity of the {a}", "empty": "empty the {a}",
    "fill": "fill the {a}", "turn_on": "turn on the {a}", "boil": "boil water in the {a}",
    "shatter": "shatter the {a}", "check_moving_parts": "check whether the {a} has moving parts",
    "check_other_side": "check the other side of the {a}",
    "pick_up_move_dir": "pick up the {a} and move it {d}",
    "pick_up_move_over": "pick up the {a} and hold it over the {b}",
    "push_dir": "push the {a} {d}", "push_towards": "push the {a} towards the {b}",
    "stack": "stack the {a} on the {b}", "put_in": "put the {a} into the {b}", "hide_in": "hide the {a} in the {b}",
    "flip_shake_over": "flip and shake the {a} over the {b}", "rotate_put_in": "rotate the {a} and put it into the {b}",
}
GRID_X = (0.30, 0.45, 0.60)
GRID_Y = (-0.30, -0.15, 0.0, 0.15, 0.30)


def scene_record(rng: random.Random, k: int, split: str, n_objects: int, pool: str = "train") -> dict:
    """One random scene record: catalogue objects of ``pool`` on grid cells, no two in a cell."""
    cat = cat_mod.load()
    keys = sorted(key for key, v in cat.instances.items() if v["split"] == pool)
    cells = rng.sample([(x, y) for x in GRID_X for y in GRID_Y], n_objects)
    objs = []
    for key, (x, y) in zip(rng.sample(keys, n_objects), cells):
        inst = cat.instances[key]
        var = rng.choice(inst["variants"])
        colour = rng.choice(sorted(cat.palette)) if var["colour"] == "palette" else var["colour"]
        objs.append({"file": key, "name": inst["name"], "shape": inst["shape"], "size": var["size"],
                     "material": var["material"], "colour": colour, "3d_coords": [x, y, 0.0],
                     "orientation": [1.0, 0.0, 0.0, 0.0], "scale_factor": cat.scale(var["scale"])})
    sc = scene_mod.from_record({"objects": objs})
    return {"index": k, "split": split, "objects": objs, "relationships": sc.relationships()}


def instruction(rng: random.Random, split: str, serial: int, k: int, rec: dict, world: World) -> dict:
    """One random instruction on scene ``k`` with its planner ground truth."""
    t = rng.choice(sorted(tasks_mod.TASKS.values(), key=lambda t: t.id))
    targets = rng.sample(range(world.n), t.arity)
    params = {"direction": rng.choice(DIRS)} if "direction" in t.params else {}
    gt = planner.tokens_for(planner.solve(world, t.name, targets, params))
    names = [rec["objects"][i]["name"] for i in targets] + [""]
    text = PHRASES[t.name].format(a=names[0], b=names[1], d=params.get("direction", ""))
    return {"id": f"{split}-{serial:07d}", "split": split, "scene_index": k, "instruction": text,
            "task_id": t.id, "task": t.name, "template_id": t.id * 10 + rng.randrange(3),
            "valid": gt != ["INVALID"], "targets": targets, "params": params, "program": [],
            "gt_plan": gt}


def write(root, split: str = "test", n_scenes: int = 10, per_scene: int = 10, seed: int = 0,
          pool: str = "train") -> Path:
    """Write a synthetic split under ``root``; returns ``root``."""
    rng = random.Random(seed)
    root = Path(root)
    scenes, insts = [], []
    for k in range(n_scenes):
        rec = scene_record(rng, k, split, rng.randint(3, 6), pool)
        world = World(scene_mod.from_record(rec))
        scenes.append(rec)
        for _ in range(per_scene):
            insts.append(instruction(rng, split, len(insts), k, rec, world))
    write_split(root, split, scenes, insts, seed)
    return root


def write_split(root, split: str, scenes: list, insts: list, seed: int = 0) -> None:
    folder = Path(root) / split
    folder.mkdir(parents=True, exist_ok=True)
    _jsonl(folder / "scenes.jsonl", scenes)
    _jsonl(folder / "instructions.jsonl", insts)
    meta_path = Path(root) / "dataset.json"
    meta = json.loads(meta_path.read_text()) if meta_path.is_file() else {"version": "synthetic", "seed": seed,
                                                                          "counts": {}}
    meta["counts"][split] = {"scenes": len(scenes), "instructions": len(insts),
                             "valid": sum(q["valid"] for q in insts)}
    _write(meta_path, json.dumps(meta, indent=1) + "\n")


def _jsonl(path: Path, rows) -> None:
    _write(path, "".join(json.dumps(r) + "\n" for r in rows))


def _write(path: Path, text: str) -> None:
    atomic_write(path, text)
