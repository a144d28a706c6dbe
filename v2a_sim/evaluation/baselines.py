"""Reference baselines: what a score means (``v2a baseline``).

* ``oracle``: the ground-truth plan of every instruction (must score 1.0).
* ``invalid``: always ``INVALID`` (VSR 0, ISR 1).
* ``random``: a fair coin says ``INVALID``; otherwise 3 to 10 tokens drawn
  uniformly from ``engine.tokens.vocabulary(n)`` without ``INVALID`` (n is the
  scene's object count, the only thing it reads of a scene). Seeded per
  instruction id, so the output does not depend on file order.
* ``blind-prior``: the instruction text only, never the scene or the ground
  truth. Keyword rules pick the task, the object nouns (catalogue category
  names) and the direction; the plan is the planner's shortest plan for that
  task on a *prototype* scene of the named categories (first catalogue
  instance and variant, objects 0 and 1 far apart), so the object indices are
  the fixed guess 0 (and 1), and it says ``INVALID`` when the prototype makes
  the task impossible (turn on a fork).
"""
from __future__ import annotations

import random
import re
from functools import lru_cache

from engine import catalogue as cat_mod
from engine import planner, scene as scene_mod, tasks as tasks_mod
from engine.tokens import INVALID, vocabulary
from engine.world import World

RANDOM_LENGTH = (3, 10)

# (task, regex) in priority order; the first match wins, pick_up is the fallback.
TASK_RULES = (
    ("hide_in", r"\bhid(e|ing)\b|\bconceal"),
    ("rotate_put_in", r"\brotat|\bturn .* round"),
    ("flip_shake_over", r"(\bflip|\bturn .* over|upside).*\bshak|\bshak.*(\bflip|upside)"),
    ("stack", r"\bstack|\bon top of\b|\bonto\b"),
    ("push_towards", r"\b(push|slide|shove)\w*\b.*\btowards?\b"),
    ("push_dir", r"\b(push|slide|shove)"),
    ("put_in", r"\b(put|place|drop|insert|move)\w*\b.*\b(in|into|inside)\b"),
    ("pick_up_move_over", r"\b(over|above)\b"),
    ("pick_up_move_dir", r"\b(pick|lift|raise|grab|take)\w*\b.*\b(move|carry|bring)\w*\b.*"
                         r"\b(left|right|front|forwards?|behind|back(wards?)?)\b"),
    ("boil", r"\bboil|\bheat"),
    ("turn_on", r"\b(turn|switch|power)\w*\b.*\bon\b|\bstart\b|\bactivate"),
    ("fill", r"\bfill"),
    ("empty", r"\bempty|\bpour\b.*\bout\b"),
    ("shatter", r"\bshatter|\bbreak|\bsmash|\bdestroy"),
    ("check_moving_parts", r"\bmoving parts?\b|\brattl|\bshak"),
    ("check_other_side", r"\bother side\b|\bunderneath\b|\bbottom\b|\bflip|\bturn\w*\b.*\bover\b"),
    ("measure_weight", r"\bweigh|\bheav|\bmass\b"),
    ("measure_stiffness", r"\bstiff|\bsqueez|\bsoft\b|\bhardness\b"),
    ("measure_roughness", r"\brough|\bsmooth|\btexture"),
    ("measure_elasticity", r"\belastic|\bbounc|\bspring"),
    ("open", r"\bopen|\blid\b"),
)
DIRECTION_WORDS = {"left": "left", "right": "right", "front": "front", "forward": "front", "forwards": "front",
                   "behind": "behind", "back": "behind", "backward": "behind", "backwards": "behind"}
DEFAULT_CATEGORIES = ("mug", "bowl")  # when the text names fewer objects than the task needs
PROTO_XY = ((0.45, -0.25), (0.45, 0.25))


def guess_task(text: str) -> str:
    low = text.lower()
    for name, rx in TASK_RULES:
        if re.search(rx, low):
            return name
    return "pick_up"


def guess_direction(text: str) -> str:
    words = re.findall(r"[a-z]+", text.lower())
    hits = [DIRECTION_WORDS[w] for w in words if w in DIRECTION_WORDS]
    return hits[-1] if hits else "left"  # the move's direction comes last in English


@lru_cache(maxsize=1)
def _nouns() -> tuple:
    """(regex, category) for every category name, longest first ("wine glass" before "glass")."""
    cats = cat_mod.load().categories
    names = sorted(cats, key=lambda c: -len(c))
    return tuple((re.compile(r"\b" + c.replace("_", r"[ _]") + r"(e?s)?\b"), c) for c in names)


def named_objects(text: str) -> list:
    """(category, material or "") of each object noun in text order."""
    low = text.lower()
    mats = cat_mod.load().materials
    spans = []
    for rx, cat in _nouns():
        for m in rx.finditer(low):
            if any(a < m.end() and m.start() < b for a, b, _ in spans):
                continue
            after = low[m.end():]
            if cat == "glass" and any(re.match(r"\s+" + c.replace("_", " "), after) for c in cat_mod.load().categories):
                continue  # "glass bowl": the material, not the object
            spans.append((m.start(), m.end(), cat))
    out = []
    for a, _, cat in sorted(spans):
        before = re.findall(r"[a-z]+", low[max(0, a - 40):a])
        out.append((cat, next((w for w in reversed(before[-3:]) if w in mats), "")))
    return out


def _proto_object(cat_name: str, material: str, xy) -> dict:
    c = cat_mod.load()
    keys = [k for k, v in c.instances.items() if v["category"] == cat_name and v["split"] == "train"]
    inst = c.instances[keys[0]]
    var = next((v for v in inst["variants"] if v["material"] == material), inst["variants"][0])
    colour = sorted(c.palette)[0] if var["colour"] == "palette" else var["colour"]
    return {"file": keys[0], "name": inst["name"], "shape": inst["shape"], "size": var["size"],
            "material": var["material"], "colour": colour, "3d_coords": [xy[0], xy[1], 0.0],
            "orientation": [1.0, 0.0, 0.0, 0.0], "scale_factor": c.scale(var["scale"])}


@lru_cache(maxsize=4096)
def prototype_plan(task: str, objects: tuple, direction: str) -> tuple:
    """The planner's plan for ``task`` on a two-object prototype scene (or INVALID)."""
    world = World(scene_mod.from_record({"objects": [_proto_object(c, m, xy)
                                                     for (c, m), xy in zip(objects, PROTO_XY)]}))
    t = tasks_mod.get(task)
    params = {"direction": direction} if "direction" in t.params else {}
    return tuple(planner.tokens_for(planner.solve(world, task, tuple(range(t.arity)), params)))


def blind_prior(text: str) -> list:
    task = guess_task(text)
    objs = named_objects(text)[:2]
    objs += [(c, "") for c in DEFAULT_CATEGORIES[len(objs):]]
    if objs[0][0] == objs[1][0]:
        objs[1] = (DEFAULT_CATEGORIES[1] if objs[0][0] != DEFAULT_CATEGORIES[1] else DEFAULT_CATEGORIES[0], "")
    return list(prototype_plan(task, tuple(objs), guess_direction(text)))


def random_plan(rng: random.Random, n_objects: int) -> list:
    if rng.random() < 0.5:
        return [INVALID]
    vocab = [t for t in vocabulary(n_objects) if t != INVALID]
    return [rng.choice(vocab) for _ in range(rng.randint(*RANDOM_LENGTH))]


def predict(kind: str, split, seed: int = 0):
    """Yield (id, plan) for every instruction of the split."""
    if kind == "oracle":
        for q in split.instructions:
            yield q["id"], list(q["gt_plan"])
    elif kind == "invalid":
        for q in split.instructions:
            yield q["id"], [INVALID]
    elif kind == "random":
        for q in split.instructions:
            n = len(split.scenes[q["scene_index"]]["objects"])
            yield q["id"], random_plan(random.Random(f"{seed}:{q['id']}"), n)
    elif kind == "blind-prior":
        for q in split.instructions:
            yield q["id"], blind_prior(str(q.get("instruction", "")))
    else:
        raise ValueError(kind)


KINDS = ("oracle", "invalid", "random", "blind-prior")
NEEDS_SCENES = {"random"}
