"""One controller per engine primitive; importing this package registers them all in ``CONTROLLERS``.

travel (avoid, move_to, move_dir, move_up, move_down), push (move_dir lowered), grip (grasp,
release), held (shake, rotate, flip), lids (open, close), appliances (press_button, fill),
measure; lower, place, push_lift, lid_clear and turns are the motions they share.
"""
from __future__ import annotations

from ..registry import CONTROLLERS
from . import appliances, grip, held, lids, measure, travel  # noqa: F401  (each module registers its controllers)

__all__ = ["CONTROLLERS"]
