"""CONTROLLERS: engine op name -> physical controller (one per primitive of engine.primitives)."""
from __future__ import annotations

from . import appliances, hands, held, lids, measure, moves  # noqa: F401  (each module registers its controllers)
from .moves import CONTROLLERS

__all__ = ["CONTROLLERS"]
