"""Tilted hand poses for a finger straddle beside a standing obstacle (an open lid).

When no pointing-down descent at an object is clear (every yaw's hand body meets, say, the panel of
a neighbour's lid standing at its stop), the hand may lean: turned about its finger (closing) axis
by TILTS, the 6 cm thick body above the tcp swings sideways, away from the obstacle, while the pads,
about the tcp, still straddle the object at grasp height and still close along the same axis.  The
descent is checked by the same kinematic path check as the untilted one (descent.descent_clear with
the tilted orientation).  The rise after such a lowering (:func:`tilted_rise`) keeps the lean while
the body is beside the obstacle and levels it smoothly on the way up, as one joint sweep whose
waypoints are checked the same way first.
"""
from __future__ import annotations

import math

import numpy as np

from ..constants import FINGER_OPEN
from ..twin import ik as ik_mod
from .descent import MARGINS, ROOMY, clear_yaw, descent_clear, wide_straddle, yaw_order

TILTS = tuple(math.radians(d) for d in (15, 25, 35))  # smallest lean first
LEVEL_FROM = (0.0, 0.5, 0.8)  # share of the rise held at full lean before levelling (tried in turn)
OVER = (0.05, 0.10, 0.15)  # m: else the lean is held to travel height and levelled on up to this much higher
# (the hand levelled at travel height beside a kettle's open lid met the lid's top)
SHIFTS = (0.02, 0.04)  # m: else first this far aside while rising SHIFT_RISE
SHIFT_RISE = 0.04


def mat(yaw: float, tilt: float) -> np.ndarray:
    return ik_mod.down_mat(yaw, tilt, "y") if tilt else ik_mod.down_mat(yaw)


def dense(path, n_high: int) -> tuple:
    """(path, n_high) with the points below the top one 2 cm apart or closer: a rise along the 4
    points of the untilted check's last 10 cm met a kettle's lid at a height the check had not sampled."""
    low = path[n_high:]
    out = [low[0]]
    for a, b in zip(low[:-1], low[1:]):
        k = max(1, int(math.ceil((a[2] - b[2]) / 0.02)))
        out += [(a[0], a[1], a[2] + (b[2] - a[2]) * i / k) for i in range(1, k + 1)]
    return list(path[:n_high]) + out, n_high


def tilted_wide(rig, j: int, avoid, z: float, descent):
    """(yaw, tilt, centre) of :func:`descent.wide_straddle`'s off-axis straddles (a mug beside its
    handle) at a lean in TILTS (either side), the densely checked descent clear; None when none is."""
    for t in TILTS:
        for s in (1.0, -1.0):
            yaw, c = wide_straddle(rig, j, avoid, z, lambda xy: dense(*descent(xy)), tilt=s * t)
            if yaw is not None:
                return yaw, s * t, c
    return None


def tilted_yaw(rig, j: int, avoid, path, n_high: int, order, fingers: float = FINGER_OPEN, margins=None):
    """(yaw, tilt) of the first lean in TILTS (either side) and yaw in ``order`` whose descent along
    ``path`` checks clear (with the check's margins, or ``margins``, the roomiest first); None when none does."""
    path, n_high = dense(path, n_high)
    for margin in (MARGINS if margins is None else margins):
        for t in TILTS:
            for yaw in order:
                for s in (1.0, -1.0):
                    if descent_clear(rig, j, avoid, path, n_high, yaw, fingers, margin, mat=mat(yaw, s * t)):
                        return yaw, s * t
    return None


def knot_poses(knots) -> list:
    """(point, orientation) waypoints about 2 cm apart along straight legs between ``knots``
    ((point, yaw, lean) tuples, the first where the hand is), the lean interpolated linearly."""
    out = []
    for (p, yaw, t), (q, _, u) in zip(knots[:-1], knots[1:]):
        p, q = np.asarray(p, float), np.asarray(q, float)
        n = max(1, int(math.ceil(float(np.linalg.norm(q - p)) / 0.02)))
        out += [(p + (q - p) * k / n, mat(yaw, t + (u - t) * k / n)) for k in range(1, n + 1)]
    return out


def away_dirs(rig, p, allowed) -> list:
    """Unit table-plane directions, 8 of them, farthest from the nearest object the hand may not touch first."""
    ph = rig.ph
    others = [k for k in range(ph.n) if k not in allowed]
    dirs = [np.array([math.cos(a), math.sin(a), 0.0]) for a in np.arange(8) * math.pi / 4]
    if not others:
        return dirs
    k = min(others, key=lambda k: float(np.linalg.norm(ph.obj_pos(k)[:2] - p[:2])))
    v = p[:2] - ph.obj_pos(k)[:2]
    return sorted(dirs, key=lambda d: -float(d[:2] @ v))


def roomy_yaw(rig, j: int, avoid, path, n_high: int, free: bool, fingers: float, straddle: bool, attach: bool):
    """(yaw, lean) of the first descent along ``path`` with room to spare, else (None, 0.0): a straddle asks
    every pointing-down yaw, then every lean at twice the yaw resolution, for ROOMY before any pose without it
    (glass4's best pointing-down straddle 5.7 cm from a kettle passed its lever by 0.3 mm and met it; a lean
    7.5 degrees off the 15-degree grid cleared it by 5 mm); then the pointing-down yaws with no room."""
    if not straddle:
        return clear_yaw(rig, j, avoid, path, free, n_high, fingers, MARGINS[:1] if attach else MARGINS), 0.0
    order = yaw_order(rig, j, avoid, free)
    yaw = clear_yaw(rig, j, avoid, path, free, n_high, fingers, ROOMY)
    fine = order + [rig.near_yaw(y + s * math.pi / 24) for y in order for s in (1, -1)]
    found = (yaw, 0.0) if yaw is not None else tilted_yaw(rig, j, avoid, path, n_high, fine, margins=ROOMY)
    return found or (clear_yaw(rig, j, avoid, path, free, n_high, fingers, MARGINS[len(ROOMY):]), 0.0)
