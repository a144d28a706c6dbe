"""Instructions for one scene: template choice, target sampling, validity, programs.

A :class:`Balancer` (one per chunk of scenes, so the result never depends on
the number of workers) keeps template use uniform and valid:invalid near 1:1:
each slot asks for the validity that is behind, then tries templates from the
least used up. Targets are rejection-sampled: the planner (``engine.planner``)
decides validity; a plan means valid, ``None`` with a proof means invalid. A
search cut off by the planner's depth or state limit proves nothing, so such
samples are skipped and counted (``unproven``).
"""
from __future__ import annotations

import itertools
import math
import random
import signal
import threading
from dataclasses import dataclass, field
from functools import cache

from engine import planner, tasks as tasks_mod
from engine import catalogue as cat_mod
from engine import scene as scene_mod
from engine.primitives import PRIMITIVES, Fail, avoid_needs
from engine.tokens import DIRS
from engine.world import World

from . import language, programs, scenes

# Planner searches per template try when an invalid case is wanted but no rule forbids
# the task: where the search often proves impossibility (a push or a carried step out
# of the workspace, a blocked push) more, elsewhere a couple (it rarely does there).
BFS_BUDGET = {"push_dir": 12, "push_towards": 12, "pick_up_move_dir": 12}
BFS_BUDGET_OTHER = 2
UNPROVEN = ("no plan of at most",)
PLANNER_TIMEOUT_S = 3.0


@dataclass
class Balancer:
    total: dict = field(default_factory=dict)  # template id -> uses
    by: dict = field(default_factory=dict)  # (template id, valid) -> uses
    valid: int = 0
    invalid: int = 0

    def copy(self) -> Balancer:
        return Balancer(dict(self.total), dict(self.by), self.valid, self.invalid)

    def want_valid(self) -> bool:
        return self.valid <= self.invalid

    def key(self, tid: int, v: bool) -> int:
        """Uses so far, plus a penalty when this validity is already ahead for the template."""
        if tid in valid_only():
            return self.total.get(tid, 0)
        lead = self.by.get((tid, v), 0) - self.by.get((tid, not v), 0)
        return self.total.get(tid, 0) + 2 * max(0, lead)

    def order(self, v: bool, rng: random.Random) -> list:
        tpls = list(language.templates())
        ties = {t.id: rng.random() for t in tpls}
        return sorted(tpls, key=lambda t: (self.key(t.id, v), ties[t.id]))

    def lagging(self, rng: random.Random):
        """The least used template and the validity it lacks most (to seed a scene)."""
        tpls = language.templates()
        low = min(self.total.get(t.id, 0) for t in tpls)
        tpl = rng.choice([t for t in tpls if self.total.get(t.id, 0) == low])
        return tpl, tpl.id in valid_only() or self.by.get((tpl.id, True), 0) <= self.by.get((tpl.id, False), 0)

    def add(self, tid: int, v: bool) -> None:
        self.total[tid] = self.total.get(tid, 0) + 1
        self.by[(tid, v)] = self.by.get((tid, v), 0) + 1
        self.valid, self.invalid = self.valid + v, self.invalid + (not v)


# Tasks that no scene can make impossible: Table 2 of the paper says "never" for
# measure_roughness, and no precondition of touching and measuring can fail.
# (push_dir and push_towards are "never" by rule too, but the planner proves them
# impossible when the push leaves the workspace or is blocked, so they do get invalid cases.)
VALID_ONLY_TASKS = frozenset({"measure_roughness"})


@cache
def valid_only() -> frozenset:
    return frozenset(t.id for t in language.templates() if t.task in VALID_ONLY_TASKS)


# ---------------------------------------------------------------- seeding tables
@cache
def rule_table(split: str) -> dict:
    """task -> {possible_by_rule: [((key, variant), ...), ...]} over the split's instances.

    The task rules (``Task.impossible``) read only affordances and extents, so one
    world holding every (instance, variant) side by side answers them all.
    """
    cat = cat_mod.load()
    items = [(k, v) for keys in scenes.pool(split, cat).values() for k in keys
             for v in cat.instances[k]["variants"]]
    rng = random.Random(0)
    objs = [scenes.make_object(cat, k, dict(v, colour=("red" if v["colour"] == "palette" else v["colour"])),
                               rng, 0.45, 0.0, 0.0) for k, v in items]
    w = World(scene_mod.from_record({"objects": objs}, cat), cat)
    out = {}
    for t in tasks_mod.TASKS.values():
        params = {"direction": DIRS[0]} if t.params else {}
        table = {True: [], False: []}
        combos = ([(i,) for i in range(len(items))] if t.arity == 1
                  else list(itertools.permutations(range(len(items)), 2)))
        for c in combos:
            table[t.impossible(w, c, params) is None].append(tuple(items[i] for i in c))
        out[t.name] = table
    return out


# ---------------------------------------------------------------- planner guard
class _Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise _Timeout()


def solve_guarded(world, task: str, targets, params):
    """planner.solve, or None when it runs past PLANNER_TIMEOUT_S.

    A guard on every search: a sample whose search runs past it is skipped and
    counted (``planner_timeouts``). The engine refuses the release that would make a
    support cycle; the guard stays because the generator's draws depend on it.
    """
    if threading.current_thread() is not threading.main_thread():
        return planner.solve(world, task, targets, params)
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, PLANNER_TIMEOUT_S)
    try:
        return planner.solve(world, task, targets, params)
    except _Timeout:
        return None
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _cycle_hazard(world, task: str, targets) -> bool:
    """stack(A, B) with B an open container A fits in: A would land inside, never on top, so
    the search runs deep. Skipped deterministically (docs/dataset.md)."""
    if task != "stack":
        return False
    a, b = targets
    return world.aff[b].container and not world.aff[b].lid and world.fits(a, b)


# ---------------------------------------------------------------- which searches may prove impossibility
def _one_push_fails(w: World, i: int, d: str) -> bool:
    """Pushing object i one step d from the start fails (blocked or out of reach)."""
    P = PRIMITIVES
    try:
        s = P["move_to"](w, w.initial, i)
        for k in sorted(avoid_needs(w, s)):
            s = P["avoid"](w, s, k)
        s = P["move_down"](w, s, None)
        for k in sorted(avoid_needs(w, s)):
            s = P["avoid"](w, s, k)
        P["move_dir"](w, s, d)
    except Fail:
        return True
    return False


def worth_searching(w: World, task: str, targets, params) -> bool:
    """A cheap necessary-looking sign that the planner may prove a rule-possible case impossible.

    Only picks which candidates to hand to the planner when an invalid case is wanted;
    the planner alone labels them.
    """
    if task == "push_dir":
        return _one_push_fails(w, targets[0], params["direction"])
    if task == "push_towards":
        a, b = targets
        (ax, ay), (bx, by) = w.initial.pos[a], w.initial.pos[b]
        closer = [d for d, (dx, dy) in w.dirs.items()
                  if math.hypot(ax + dx - bx, ay + dy - by) < math.hypot(ax - bx, ay - by)]
        return all(_one_push_fails(w, a, d) for d in closer)
    if task == "pick_up_move_dir":
        (x, y), (dx, dy) = w.initial.pos[targets[0]], w.dirs[params["direction"]]
        return not w.in_reach((x + dx, y + dy))
    return True


# ---------------------------------------------------------------- one scene
def _candidates(n: int, t, rng: random.Random, focus: frozenset) -> list:
    tgs = [(i,) for i in range(n)] if t.arity == 1 else list(itertools.permutations(range(n), 2))
    ps = [{"direction": d} for d in DIRS] if t.params else [{}]
    out = [(tg, p) for tg in tgs for p in ps]
    rng.shuffle(out)
    if focus and rng.random() < 0.6:
        out.sort(key=lambda c: c[0][0] not in focus)
    return out


class SceneWork:
    """Everything needed to make the instructions of one scene."""

    def __init__(self, record: dict, focus: frozenset, rng: random.Random):
        self.record = record
        self.scene = scene_mod.from_record(record)
        self.world = World(self.scene)
        self.focus = focus
        self.rng = rng
        self.used: set = set()
        self.unproven = 0  # samples skipped: the planner could not prove them either way
        self.timeouts = 0  # of which cut by the time guard

    def attempt(self, tpl, want: bool) -> dict | None:
        """An instruction of this template with the wanted validity, or None."""
        t = tasks_mod.get(tpl.task)
        budget = BFS_BUDGET.get(t.name, BFS_BUDGET_OTHER)
        for targets, params in _candidates(self.world.n, t, self.rng, self.focus):
            key = (tpl.id, targets, tuple(params.items()))
            rule = t.impossible(self.world, targets, params)
            if key in self.used or (rule is not None and want) or (rule is None and not want and budget == 0):
                continue
            if rule is None and not want and not worth_searching(self.world, t.name, targets, params):
                continue
            refs = [language.describe(self.scene, x, kind, self.rng) for x, kind in zip(targets, tpl.refs)]
            if any(ref is None for ref in refs):
                continue
            if rule is None and not want:
                budget -= 1
            r = self._solve(t.name, targets, params)
            if r is not None and (r.plan is not None) == want:
                out = self._make(tpl, t, targets, params, r, refs)
                if out is not None:
                    self.used.add(key)
                    return out
        return None

    def _solve(self, task: str, targets, params):
        """The planner's answer, or None (counted) when it proves nothing either way."""
        if _cycle_hazard(self.world, task, targets):
            self.unproven += 1
            return None
        r = solve_guarded(self.world, task, targets, params)
        if r is None:
            self.timeouts += 1
        elif r.plan is None and r.reason.startswith(UNPROVEN):
            self.unproven += 1
            return None
        return r

    def _make(self, tpl, t, targets, params, r, refs) -> dict | None:
        prog = programs.build(t.name, refs, params)
        ex = programs.execute(prog, self.scene)
        if ex.targets != targets or ex.params != params:  # the executor is the judge of uniqueness
            return None
        return {"instruction": language.sentence(tpl, refs, params, self.rng), "task_id": t.id,
                "task": t.name, "template_id": tpl.id, "valid": r.plan is not None,
                "targets": list(targets), "params": dict(params), "program": prog,
                "gt_plan": planner.tokens_for(r)}


def fill_scene(work: SceneWork, n: int, bal: Balancer) -> list | None:
    """n instructions for the scene (updating ``bal``), or None when it cannot make n."""
    out, failed = [], set()
    for _ in range(n):
        first = bal.want_valid()
        made = None
        for v in (first, not first):
            for tpl in bal.order(v, work.rng):
                if (tpl.id, v) in failed:
                    continue
                made = work.attempt(tpl, v)
                if made is not None:
                    break
                failed.add((tpl.id, v))
            if made is not None:
                break
        if made is None:
            return None
        bal.add(made["template_id"], made["valid"])
        out.append(made)
    return out
