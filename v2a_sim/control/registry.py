"""CONTROLLERS: engine op name -> physical controller, filled by the ``@controller`` decorator.

The keys are the op names of :data:`engine.primitives.PRIMITIVES`; the primitive modules register
themselves on import (:mod:`v2a_sim.control.primitives` imports them all).  Each controller is
``controller(rig, arg) -> dict`` (notes for the step record) and raises
:class:`~v2a_sim.control.errors.PhysFail`.
"""
from __future__ import annotations

from engine.primitives import PRIMITIVES

CONTROLLERS: dict = {}


def controller(op: str):
    """Register the decorated function as the controller of engine op ``op``."""
    if op not in PRIMITIVES:
        raise KeyError(f"{op!r} is not an engine primitive")

    def deco(fn):
        CONTROLLERS[op] = fn
        return fn
    return deco
