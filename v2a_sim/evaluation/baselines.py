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

# (task, regex) in priority order on the lower-cased text with relation phrases
# masked; the first match wins, pick_up is the fallback.
TASK_RULES = (
    ("hide_in", r"\bhid(e|ing)\b|\bconceal|\bclose it\b|\bshut\b"),
    ("rotate_put_in", r"\brotat|\bturn\b.*\baround\b|\bquarter turn\b"),
    ("flip_shake_over", r"(\bflip|\bturn\b.*\bover\b|\bupside down\b).*\bshak|\bshak\w*\b.*\bafter flipping\b"),
    ("stack", r"\bstack|\bon top of\b|\bonto\b|\bset\b.*\bdown on\b"),
    ("push_towards", r"\b(push|slid|shove|nudge)\w*\b.*\b(towards? (?!the camera)|closer to\b|in the direction of\b)"),
    ("push_dir", r"\b(push|slid|shove|nudge)"),
    ("boil", r"\bboil|\bheat|\bfill\b.*\bturn it on\b"),
    ("fill", r"\bfill|\bpour some\b|\btop up\b"),
    ("empty", r"\bempty|\bpour\w*\b.*\bout\b|\btip\w*\b.*\bout\b"),
    ("check_moving_parts", r"\bto hear\b|\bmoving parts?\b|\brattl"),
    ("put_in", r"\b(put|place|drop|insert|lower|move)\w*\b.*\b(into|inside|in)\b(?! the air)"),
    ("pick_up_move_over", r"\b(pick|lift|raise|grab|take|carry|hold)\w*\b.*\b(over|above)\b"),
    ("pick_up_move_dir", r"\b(pick|lift|raise|grab|take)\w*\b.*\b(move|carry|shift|bring)\w*\b"),
    ("turn_on", r"\b(turn|switch|power)\w*\b.*\b(on|up)\b|\bstart\b|\bactivate"),
    ("shatter", r"\bshatter|\bbreak|\bsmash|\bdestroy"),
    ("check_moving_parts", r"\bmoving parts?\b|\brattl|\bshak"),
    ("check_other_side", r"\bother side\b|\bunderneath\b|\bunderside\b|\bbottom\b|\bflip|\bturn\w*\b.*\bover\b"),
    ("open", r"\bopen|\blid\b|\buncover"),
    ("measure_weight", r"\bweigh|\bhow heavy\b|\bmass\b"),
    ("measure_stiffness", r"\bstiff|\bsqueez|\bhow hard\b|\bhardness\b"),
    ("measure_roughness", r"\brough|\bsmooth|\btexture"),
    ("measure_elasticity", r"\belastic|\bbounc|\bspring"),
)
# Relation phrases of referring expressions, masked before any other rule reads the text.
RELATION_RX = re.compile(r"\b((to the |on the )?(left|right)( side)? of|in front of|behind|"
                         r"(nearer|closer) (to )?the camera than|farther from the camera than)\b")
DIRECTION_RX = (("front", r"\bforwards?\b|\btowards the camera\b|\bto the front\b|\bfront\b"),
                ("behind", r"\bbackwards?\b|\baway from the camera\b|\bto the back\b|\bbehind\b"),
                ("left", r"\bleft(wards)?\b"), ("right", r"\bright(wards)?\b"))
# Words for each category beside its own name (the usual English synonyms), longest matched first.
SYNONYMS = {"baking_tray": ["oven tray", "tray"], "blender": ["mixer"], "chopping_board": ["cutting board"],
            "coffee_maker": ["coffee machine"], "food_box": ["food container", "lunch box"],
            "glass": ["tumbler", "drinking glass"], "mug": ["cup"], "pan": ["frying pan", "skillet"],
            "plate": ["dish"], "pot": ["saucepan", "cooking pot"], "scissors": ["pair of scissors"],
            "soda_can": ["drink can", "can"], "thermos": ["vacuum flask", "flask"], "wine_glass": ["stemmed glass"]}
GENERIC = ("thing", "object", "item")  # "the red one of the mugs": the plural noun names it
MATERIAL_WORDS = {"porcelain": "ceramic", "wood": "wooden"}
CONNECTOR_RX = re.compile(r"\b(over|above|towards?|closer to|in the direction of|on top of|onto|on|into|inside|in)\b")
DEFAULT_CATEGORIES = ("mug", "bowl")  # when the text names fewer objects than the task needs
PROTO_XY = ((0.45, -0.25), (0.45, 0.25))


def masked(text: str) -> str:
    """Lower-cased text with every relation phrase replaced by ' rel '."""
    return RELATION_RX.sub(" rel ", text.lower())


def guess_task(text: str) -> str:
    low = masked(text)
    for name, rx in TASK_RULES:
        if re.search(rx, low):
            return name
    return "pick_up"


def guess_direction(text: str) -> str:
    """The last direction phrase outside relation phrases (the move's comes last)."""
    low = masked(text)
    hits = [(m.start(), d) for d, rx in DIRECTION_RX for m in re.finditer(rx, low)]
    return max(hits)[1] if hits else "left"


@lru_cache(maxsize=1)
def _nouns() -> tuple:
    """(regex, category or "") for every noun, longest first ("wine glass" before "glass")."""
    words = [(c.replace("_", " "), c) for c in cat_mod.load().categories]
    words += [(w, c) for c, ws in SYNONYMS.items() for w in ws] + [(g, "") for g in GENERIC]
    words.sort(key=lambda wc: -len(wc[0]))
    return tuple((re.compile(r"\b" + w.replace(" ", r"\s+") + r"(s|es)?\b"), c) for w, c in words) + (
        (re.compile(r"\bknives\b"), "knife"),)


def mentions(text: str) -> list:
    """(start, category or "" for a generic noun, material or "") of each noun, in text order."""
    low = masked(text)
    mats = cat_mod.load().materials
    spans = []
    for rx, cat in _nouns():
        for m in rx.finditer(low):
            if any(a < m.end() and m.start() < b for a, b, _ in spans):
                continue
            if cat == "glass" and any(rx2.match(low, m.end() + 1) for rx2, c2 in _nouns() if c2 != "glass"):
                continue  # "glass bowl": the material, not the object
            spans.append((m.start(), m.end(), cat))
    out = []
    for a, _, cat in sorted(spans):
        before = re.findall(r"[a-z]+", low[max(0, a - 40):a])[-3:]
        mat = next((MATERIAL_WORDS.get(w, w) for w in reversed(before) if MATERIAL_WORDS.get(w, w) in mats), "")
        out.append((a, cat, mat))
    return out


def named_objects(text: str, arity: int = 2) -> list:
    """(category, material) of the targets: the first noun, and the first after the connector."""
    ms = mentions(text)
    if not ms:
        return []
    first = [ms[0]]
    if arity > 1:
        low = masked(text)
        c = CONNECTOR_RX.search(low, ms[0][0] + 1)
        later = [m for m in ms if c and m[0] > c.start()]
        first.append(later[0] if later else ms[-1] if len(ms) > 1 else ("", "", ""))
    return [(cat, mat) for _, cat, mat in first]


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
    objs = named_objects(text)
    objs += [("", "")] * (2 - len(objs))
    objs = [(c or DEFAULT_CATEGORIES[k], m if c else "") for k, (c, m) in enumerate(objs)]
    if objs[0][0] == objs[1][0]:  # the prototype scene holds one instance per category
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
