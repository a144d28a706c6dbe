"""Referring expressions and instruction text from ``assets/language.json``.

:func:`describe` finds a :class:`Ref` of a requested kind that picks out one
object uniquely (checked with the program semantics of
:mod:`v2a_sim.dataset.programs`); :func:`phrase` and :func:`sentence` turn
references into English with synonyms, relative clauses and plurals.
"""
from __future__ import annotations

import json
import random
from functools import cache
from pathlib import Path
from typing import NamedTuple

from engine.assets import asset
from engine.scene import RELATIONS

from .programs import Ref, apply_filters

VISUAL = ("size", "colour", "material")
PROPS = ("weight", "movability", "shape")
PLURAL_ADJ = ("size", "colour", "material", "weight")


class Template(NamedTuple):
    id: int
    task: str
    refs: tuple  # reference kind per target: attr | prop | plural | rel1 | rel2
    texts: tuple


@cache
def load(path: str | None = None) -> dict:
    return json.loads(Path(path or asset("language.json")).read_text())


@cache
def templates() -> tuple:
    lang = load()
    return tuple(Template(t["id"], t["task"], tuple(t["refs"]), tuple(t.get("texts") or lang["tasks"][t["task"]]))
                 for t in lang["templates"])


# ---------------------------------------------------------------- finding a reference
def _zero_hop(scene, t: int, base: tuple, rng: random.Random, kind: str) -> Ref | None:
    """Filters that leave only t in ``base``, greedy in a random attribute order."""
    o = scene.objects[t]
    if kind == "plural":
        same = apply_filters(scene, base, (("name", o.name),))
        if len(same) < 2:
            return None
        filters, noun, pool = [("name", o.name)], "name", list(PLURAL_ADJ)
    elif kind == "prop":
        lead = rng.choice(PROPS)
        filters, noun = [(lead, getattr(o, lead))], ("shape" if lead == "shape" else "generic")
        pool = [a for a in PROPS + VISUAL if a != lead]
    else:
        use_name = rng.random() < 0.7
        filters, noun = ([("name", o.name)], "name") if use_name else ([], "generic")
        pool = list(VISUAL)
    rng.shuffle(pool)
    hits = apply_filters(scene, base, filters)
    while len(hits) > 1 and pool:
        a = pool.pop()
        if len(apply_filters(scene, hits, ((a, getattr(o, a)),))) < len(hits):
            filters.append((a, getattr(o, a)))
            hits = apply_filters(scene, hits, filters[-1:])
    if hits != (t,) or (kind == "plural" and len(filters) < 2):
        return None
    if pool and kind == "attr" and rng.random() < 0.15:  # an occasional redundant adjective
        a = pool.pop()
        filters.append((a, getattr(o, a)))
    return Ref(tuple(filters), noun, plural=(kind == "plural"))


def _related(scene, t: int, exclude=()) -> list:
    pairs = [(a, r) for a in range(len(scene)) for r in RELATIONS
             if a != t and a not in exclude and t in scene.relate(a, r)]
    return pairs


def describe(scene, t: int, kind: str, rng: random.Random) -> Ref | None:
    """A reference of the given kind that resolves to object t alone, or None."""
    everything = tuple(range(len(scene)))
    if kind in ("attr", "prop", "plural"):
        return _zero_hop(scene, t, everything, rng, kind)
    pairs = _related(scene, t)
    rng.shuffle(pairs)
    for a, r in pairs[:8]:
        anchor = _zero_hop(scene, a, everything, rng, "attr") if kind == "rel1" else _one_hop(scene, a, t, rng)
        if anchor is None:
            continue
        own = _zero_hop(scene, t, scene.relate(a, r), rng, "attr")
        if own is not None:
            return Ref(own.filters, own.noun, r, anchor)
    return None


def _one_hop(scene, b: int, avoid: int, rng: random.Random) -> Ref | None:
    pairs = _related(scene, b, exclude=(avoid,))
    rng.shuffle(pairs)
    for c, r in pairs[:4]:
        anchor = _zero_hop(scene, c, tuple(range(len(scene))), rng, "attr")
        own = _zero_hop(scene, b, scene.relate(c, r), rng, "attr") if anchor else None
        if own is not None:
            return Ref(own.filters, own.noun, r, anchor)
    return None


# ---------------------------------------------------------------- text
def _word(rng, options, taken=()) -> str:
    """A random synonym, avoiding one that repeats an adjective ("the glass glass")."""
    used = {part for t in taken for part in t.split()}
    free = [w for w in options if not used & set(w.split())] or list(options)
    return rng.choice(free)


def phrase(ref: Ref, rng: random.Random) -> str:
    """English noun phrase of a reference, with its determiner."""
    lang = load()
    adj_map = lang["adjectives"]
    values = dict(ref.filters)
    material = values.get("material", "~")
    adjs = [_word(rng, [w for w in adj_map[a][values[a]] if not w.startswith(material)] or adj_map[a][values[a]])
            if a == "colour" else _word(rng, adj_map[a][values[a]])
            for a in lang["adjective_order"] if a in values and a != "name"]
    if ref.noun == "name":
        noun = _word(rng, lang["nouns"][values["name"]], taken=adjs)
    else:
        noun = _word(rng, lang["generic_nouns"])
    if ref.plural:
        frame = rng.choice(lang["plural_frames"])
        head = frame.format(adj=" ".join(adjs), plural=lang["plurals"].get(noun, noun + "s"))
    else:
        head = " ".join(["the"] + adjs + [noun])
    if ref.relation is None:
        return head
    clause = rng.choice(lang["relative_clause"])
    return f"{head} {clause}{rng.choice(lang['relations'][ref.relation])} {phrase(ref.anchor, rng)}"


def sentence(tpl: Template, refs, params: dict, rng: random.Random) -> str:
    lang = load()
    text = rng.choice(tpl.texts)
    slots = {"A": phrase(refs[0], rng)}
    if len(refs) > 1:
        slots["B"] = phrase(refs[1], rng)
    if "direction" in params:
        slots["D"] = rng.choice(lang["directions"][params["direction"]])
    out = text.format(**slots)
    return out[0].upper() + out[1:]
