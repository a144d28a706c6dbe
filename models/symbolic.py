"""The symbolic half of the neuro-symbolic baseline.

A decoded program (postfix tokens, ``models.vocab.program_tokens``) is rebuilt
into the dataset's node schema, run by the dataset package's executor
(``v2a_sim.dataset.programs.execute``) on the scene the model reads, giving
task, targets and parameters; the engine's planner (``engine.planner.solve``)
then gives the shortest plan, or ``INVALID`` when it proves none exists.

A program that does not run (a reference matches no object or several, a
task node with the wrong inputs) gives ``INVALID`` too: the pipeline has no
better guess. ``outcome`` says which case happened.
"""
from __future__ import annotations

import signal
import threading
from typing import NamedTuple

from engine import planner, scene as scene_mod, tasks as tasks_mod
from engine.errors import V2AError
from engine.world import World

from .vocab import program_from_tokens


TIMEOUT_S = 5.0  # engine calls are ms; longer means the support-cycle loop (see guarded)


class Timeout(Exception):
    pass


def _alarm(signum, frame):
    raise Timeout()


def guarded(fn, *args, seconds: float = TIMEOUT_S):
    """fn(*args), raising Timeout after ``seconds`` (main thread only; elsewhere unguarded).

    Work-around for an engine bug the dataset package also guards against
    (v2a_sim.dataset.instructions.solve_guarded): a state where a held object is
    released over an object resting in or on it makes a support cycle, and the
    engine then loops forever. A wrong program (stack A on an open container A
    fits in) or a sampled plan can reach such a state.
    """
    if threading.current_thread() is not threading.main_thread():
        return fn(*args)
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        return fn(*args)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


class Outcome(NamedTuple):
    plan: list
    error: str | None  # None, or why the program gave no task


def _arity(fn: str):
    t = tasks_mod.TASKS.get(fn)
    return None if t is None else t.arity


def _world(record: dict, cache: dict) -> tuple:
    key = id(record)
    if key not in cache:
        sc = scene_mod.from_record(record)
        cache[key] = (record, sc, World(sc))  # the record is kept so its id stays unique
    return cache[key][1], cache[key][2]


def run_program(program: list, record: dict, cache: dict) -> Outcome:
    """Execute a program (dataset node schema) on a scene record and plan its task."""
    from v2a_sim.dataset import programs
    if not record.get("objects"):  # an inferred scene where nothing was detected
        return Outcome(["INVALID"], "the scene has no objects to refer to")
    sc, w = _world(record, cache)
    try:
        ex = programs.execute(program, sc)
        r = guarded(planner.solve, w, ex.task, ex.targets, ex.params)
    except Timeout:
        return Outcome(["INVALID"], f"planner gave no answer within {TIMEOUT_S} s")
    except (V2AError, KeyError, TypeError, ValueError, IndexError) as exc:
        return Outcome(["INVALID"], f"{type(exc).__name__}: {exc}")
    return Outcome(planner.tokens_for(r), None)


def outcome(tokens: list, record: dict, cache: dict) -> Outcome:
    try:
        prog = program_from_tokens(tokens, _arity)
    except ValueError as exc:
        return Outcome(["INVALID"], f"malformed program: {exc}")
    return run_program(prog, record, cache)


def plan_from_tokens(tokens: list, record: dict, cache: dict) -> list:
    return outcome(tokens, record, cache).plan
