"""Tilted hand poses for a finger straddle beside a standing obstacle (an open lid).

When no pointing-down descent at an object is clear (every yaw's hand body meets, say, the panel of
a neighbour's lid standing at its stop), the hand may lean: turned about its finger (closing) axis
by TILTS, the 6 cm thick body above the tcp swings sideways, away from the obstacle, while the pads,
about the tcp, still straddle the object at grasp height and still close along the same axis.  The
descent is checked by the same kinematic path check as the untilted one (descent._descent_clear with
the tilted orientation).  The rise after such a lowering (:func:`tilted_rise`) keeps the lean while
the body is beside the obstacle and levels it smoothly on the way up, as one joint sweep whose
waypoints are checked the same way first.
"""
from __future__ import annotations

import math

import numpy as np

from . import ik as ik_mod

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
    """(yaw, tilt, centre) of :func:`descent._wide_straddle`'s off-axis straddles (a mug beside its
    handle) at a lean in TILTS (either side), the densely checked descent clear; None when none is."""
    from .descent import _wide_straddle
    for t in TILTS:
        for s in (1.0, -1.0):
            yaw, c = _wide_straddle(rig, j, avoid, z, lambda xy: dense(*descent(xy)), tilt=s * t)
            if yaw is not None:
                return yaw, s * t, c
    return None


def tilted_yaw(rig, j: int, avoid, path, n_high: int, order, fingers: float = 0.08, margins=None):
    """(yaw, tilt) of the first lean in TILTS (either side) and yaw in ``order`` whose descent along
    ``path`` checks clear (with the check's margins, or ``margins``, the roomiest first); None when none does."""
    from .descent import MARGINS, _descent_clear
    path, n_high = dense(path, n_high)
    for margin in (MARGINS if margins is None else margins):
        for t in TILTS:
            for yaw in order:
                for s in (1.0, -1.0):
                    if _descent_clear(rig, j, avoid, path, n_high, yaw, fingers, margin, mat=mat(yaw, s * t)):
                        return yaw, s * t
    return None


def _knots(knots) -> list:
    """(point, orientation) waypoints about 2 cm apart along straight legs between ``knots``
    ((point, yaw, lean) tuples, the first where the hand is), the lean interpolated linearly."""
    out = []
    for (p, yaw, t), (q, _, u) in zip(knots[:-1], knots[1:]):
        p, q = np.asarray(p, float), np.asarray(q, float)
        n = max(1, int(math.ceil(float(np.linalg.norm(q - p)) / 0.02)))
        out += [(p + (q - p) * k / n, mat(yaw, t + (u - t) * k / n)) for k in range(1, n + 1)]
    return out


def _away(rig, p, allowed) -> list:
    """Unit table-plane directions, 8 of them, farthest from the nearest object the hand may not touch first."""
    ph = rig.ph
    others = [k for k in range(ph.n) if k not in allowed]
    dirs = [np.array([math.cos(a), math.sin(a), 0.0]) for a in np.arange(8) * math.pi / 4]
    if not others:
        return dirs
    k = min(others, key=lambda k: float(np.linalg.norm(ph.obj_pos(k)[:2] - p[:2])))
    v = p[:2] - ph.obj_pos(k)[:2]
    return sorted(dirs, key=lambda d: -float(d[:2] @ v))


def tilted_rise(rig, allowed, z: float, speed: float) -> None:
    """Rise from a tilted lowering to tcp height z, levelling the hand on the way: the first plan
    whose waypoints keep every link off what the rise may not touch (a kinematic check), as one
    smooth joint motion through IK waypoints each seeded by the last.  Plans: straight up,
    levelled from LEVEL_FROM of the way; straight up at full lean, levelled OVER higher; first
    SHIFTS aside (away from the nearest object first) and up, then as before (the closed pads
    rising beside a glass met the lever of a kettle's open lid the open fingers had passed)."""
    from .kinematics import path_hits
    ph = rig.ph
    yaw, tilt = rig.yaw, rig.tilt
    rig.tilt = 0.0
    p0 = ph.tcp_pos()
    up = lambda p, h: np.array([p[0], p[1], h])  # noqa: E731
    plans = [[(p0, yaw, tilt), (up(p0, p0[2] + (z - p0[2]) * h), yaw, tilt), (up(p0, z), yaw, 0.0)] for h in LEVEL_FROM]
    plans += [[(p0, yaw, tilt), (up(p0, z), yaw, tilt), (up(p0, z + e), yaw, 0.0)] for e in OVER]
    for s in SHIFTS:
        for d in _away(rig, p0, allowed):
            p1 = p0 + s * d + np.array([0.0, 0.0, SHIFT_RISE])
            plans += [[(p0, yaw, tilt), (p1, yaw, tilt), (up(p1, z), yaw, 0.0)],
                      [(p0, yaw, tilt), (p1, yaw, tilt), (up(p1, z), yaw, tilt), (up(p1, z + OVER[-1]), yaw, 0.0)]]
    chosen = None
    for knots in plans:
        poses = _knots(knots)
        if path_hits(rig, poses, allowed) == set():
            chosen = poses
            break
    chosen = chosen or _knots(plans[0])
    end = chosen[-1][0]
    qs = [rig.q.copy()]
    for p, m in chosen:
        r = rig.ik.solve(p, m, qs[-1])
        if not r.ok:
            r = rig.ik.solve(p, m, ik_mod.REST)
        qs.append(r.q)
    dist = float(sum(np.linalg.norm(b[0] - a[0]) for a, b in zip([(p0, None)] + chosen[:-1], chosen)))
    span = float(np.max(np.sum(np.abs(np.diff(np.asarray(qs), axis=0)), axis=0)))
    for _ in rig.sweep(qs, max(1.5 * dist / speed, 1.5 * span / 6.0, 0.024), allowed):
        pass
    rig.tick(2, allowed)
    rig.converge(end, allowed, True, 0.003)
