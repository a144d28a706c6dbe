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


def touching(model, data):
    """(body id, contact point) of what the cup seals on, or (-1, None)."""
    cup, _, margin = suction._ids(model)
    n = data.ncon
    if n == 0:
        return -1, None
    c = data.contact
    g1, g2, dist = c.geom1[:n], c.geom2[:n], c.dist[:n]
    mask = ((g1 == cup) | (g2 == cup)) & (dist < margin + SEAL_TOL)
    if not mask.any():
        return -1, None
    other = np.where(g1[mask] == cup, g2[mask], g1[mask])
    bodies = model.geom_bodyid[other]
    body = int(np.bincount(bodies).argmax())
    return body, c.pos[:n][mask][bodies == body].mean(axis=0)


# MjData -> (time, body, orientation of the part in the cup's frame at sealing).  Weakly keyed
# on the data (an id(data) key let a new rollout inherit a dead one's seal), and a seal whose
# time is after this tick's (a reset, or a new rollout on the same data) is stale.
_SEAL = weakref.WeakKeyDictionary()


def apply(model, data, on: bool, force: float) -> int:
    """Set this tick's suction wrenches; returns the body held (-1 for none).

    The sealed lip resists bending (``LIP_HZ`` > 0): a torsional spring-damper
    holds the part at the orientation it had in the cup's frame when the seal
    formed, equal and opposite on the hand (a point pull alone lets long light
    parts, forks and spoons, swing off the cup).  Its stiffness scales with the
    part's inertia so it stays slow against the once-per-tick update.
    """
    cup_body = suction._ids(model)[1]
    pulled = suction._release(data, cup_body)
    if not on:
        _SEAL.pop(data, None)
        return -1
    body, point = touching(model, data)
    if body < 0 or model.body_rootid[body] == 0 or model.body_weldid[body] == 0:
        _SEAL.pop(data, None)
        return -1
    rc, rb = data.xmat[cup_body].reshape(3, 3), data.xmat[body].reshape(3, 3)
    last = _SEAL.get(data)
    if last is None or last[1] != body or last[0] > data.time:
        last = (0.0, body, rc.T @ rb)
    _SEAL[data] = last = (float(data.time), last[1], last[2])
    seal = last[1:]
    pull = -force * rc[:, 2]
    for b, f in ((body, pull), (cup_body, -pull)):
        data.xfrc_applied[b, :3] += f
        data.xfrc_applied[b, 3:] += np.cross(point - data.xipos[b], f)
    pulled.add(body)
    if LIP_HZ <= 0 or model.jnt_type[model.body_jntadr[body]] != 0:  # the lip holds free parts, not lids
        return body
    err = rb @ (rc @ seal[1]).T  # the part's orientation error, world frame
    e = 0.5 * np.array([err[2, 1] - err[1, 2], err[0, 2] - err[2, 0], err[1, 0] - err[0, 1]])
    w = data.cvel[body, :3] - data.cvel[cup_body, :3]  # angular velocities (com-based, world axes)
    ri = data.ximat[body].reshape(3, 3)  # principal axes of inertia, world frame
    inertia = model.body_inertia[body]
    wn = 2 * np.pi * LIP_HZ
    tau = ri @ (-inertia * (wn * wn * (ri.T @ e) + 2.0 * wn * (ri.T @ w)))  # per principal axis
    hand = model.body_parentid[cup_body]  # the reaction goes to the hand (the cup only slides on it)
    data.xfrc_applied[body, 3:] += tau
    data.xfrc_applied[hand, 3:] -= tau
    pulled.add(hand)
    pulled.add(body)
    return body
