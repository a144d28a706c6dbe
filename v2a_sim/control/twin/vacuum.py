"""The suction pull, as :func:`v2a_sim.sim.suction.apply`, with a tolerant seal test.

``v2a_sim.sim.suction.touching`` holds only while a cup contact is closer than
the cup's margin; a held part settles where the contact force balances the
pull, which in MuJoCo is just inside the margin, so the seal flickered and
parts were dropped at random (reported to the sim owner).  Here the seal
holds up to ``SEAL_TOL`` beyond the margin; the force model (equal and
opposite wrenches on cup and part along the cup axis) is the sim module's.
"""
from __future__ import annotations

import weakref

import numpy as np

from v2a_sim.sim import suction

SEAL_TOL = 0.0015  # m beyond the cup's margin
LIP_HZ = 4.0  # lip bending spring (Hz, critically damped); 0 = off


_MODEL: list = [None, None]  # [model, its constants]: one entry (a strong reference, so no id reuse)


def _consts(model):
    """Ids and per-model constants, looked up once per model (named lookups cost more than the math)."""
    if _MODEL[0] is not model:
        cup, cup_body, margin = suction.cup_ids(model)
        _MODEL[:] = [model, (cup, cup_body, margin, int(model.body_parentid[cup_body]),
                             model.geom_bodyid.tolist(), model.body_rootid.tolist(), model.body_weldid.tolist(),
                             model.body_jntadr.tolist(), model.jnt_type.tolist())]
    return _MODEL[1]


def _cross(a, b) -> np.ndarray:
    """np.cross of two 3-vectors (the same products and differences), without its wrapper."""
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


def touching(model, data):
    """(body id, contact point) of what the cup seals on, or (-1, None)."""
    cup, _, margin, _, geom_body, *_ = _consts(model)
    n = data.ncon
    if n == 0:
        return -1, None
    c = data.contact
    rows, bodies = [], []
    for k, (g1, g2) in enumerate(c.geom[:n].tolist()):  # the few cup contacts, on plain ints
        if g1 == cup or g2 == cup:
            rows.append(k)
            bodies.append(geom_body[g2 if g1 == cup else g1])
    if not rows:
        return -1, None
    dist, lim = c.dist[:n], margin + SEAL_TOL
    keep = [j for j, k in enumerate(rows) if dist[k] < lim]
    if not keep:
        return -1, None
    rows, bodies = [rows[j] for j in keep], [bodies[j] for j in keep]
    body = max(sorted(set(bodies)), key=bodies.count)  # the most contacts; ties: the lowest id (as bincount.argmax)
    return body, c.pos[:n][[k for k, b in zip(rows, bodies) if b == body]].mean(axis=0)


# MjData -> (time, body, orientation of the part in the cup's frame at sealing).  Weakly keyed
# on the data (an id(data) key let a new rollout inherit a dead one's seal), and a seal whose
# time is after this tick's (a reset, or a new rollout on the same data) is stale.
_SEAL = weakref.WeakKeyDictionary()


def forget(data) -> None:
    """Drop the seal remembered for ``data`` (a reset): a rollout ending with a part on the cup
    left its seal, and the next rollout on the same data, sealing the same part later in its own
    time, took that seal's orientation for its own (results then hung on the rollouts before)."""
    _SEAL.pop(data, None)


def apply(model, data, on: bool, force: float) -> int:
    """Set this tick's suction wrenches; returns the body held (-1 for none).

    The sealed lip resists bending (``LIP_HZ`` > 0): a torsional spring-damper
    holds the part at the orientation it had in the cup's frame when the seal
    formed, equal and opposite on the hand (a point pull alone lets long light
    parts, forks and spoons, swing off the cup).  Its stiffness scales with the
    part's inertia so it stays slow against the once-per-tick update.
    """
    _, cup_body, _, hand, _, root, weld, jntadr, jtype = _consts(model)
    pulled = suction.release_pulls(data, cup_body)
    if not on:
        _SEAL.pop(data, None)
        return -1
    body, point = touching(model, data)
    if body < 0 or root[body] == 0 or weld[body] == 0:
        _SEAL.pop(data, None)
        return -1
    rc, rb = data.xmat[cup_body].reshape(3, 3), data.xmat[body].reshape(3, 3)
    last = _SEAL.get(data)
    if last is None or last[1] != body or last[0] > data.time:
        last = (0.0, body, rc.T @ rb)
    _SEAL[data] = last = (float(data.time), last[1], last[2])
    seal = last[1:]
    pull = -force * rc[:, 2]
    xfrc, xipos = data.xfrc_applied, data.xipos
    for b, f in ((body, pull), (cup_body, -pull)):
        xfrc[b, :3] += f
        xfrc[b, 3:] += _cross(point - xipos[b], f)
    pulled.add(body)
    if LIP_HZ <= 0 or jtype[jntadr[body]] != 0:  # the lip holds free parts, not lids
        return body
    err = (rb @ (rc @ seal[1]).T).tolist()  # the part's orientation error, world frame
    e = np.array([0.5 * (err[2][1] - err[1][2]), 0.5 * (err[0][2] - err[2][0]), 0.5 * (err[1][0] - err[0][1])])
    w = data.cvel[body, :3] - data.cvel[cup_body, :3]  # angular velocities (com-based, world axes)
    ri = data.ximat[body].reshape(3, 3)  # principal axes of inertia, world frame
    inertia = model.body_inertia[body]
    wn = 2 * np.pi * LIP_HZ
    tau = ri @ (-inertia * (wn * wn * (ri.T @ e) + 2.0 * wn * (ri.T @ w)))  # per principal axis
    xfrc[body, 3:] += tau
    xfrc[hand, 3:] -= tau  # the reaction goes to the hand (the cup only slides on it)
    pulled.add(hand)
    pulled.add(body)
    return body
