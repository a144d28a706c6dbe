"""The suction pull, as :func:`v2a_sim.sim.suction.apply`, with a tolerant seal test.

``v2a_sim.sim.suction.touching`` holds only while a cup contact is closer than
the cup's margin; a held part settles where the contact force balances the
pull, which in MuJoCo is just inside the margin, so the seal flickered and
parts were dropped at random (reported to the sim owner).  Here the seal
holds up to ``SEAL_TOL`` beyond the margin; the force model (equal and
opposite wrenches on cup and part along the cup axis) is the sim module's.
"""
from __future__ import annotations

import numpy as np

from v2a_sim.sim import suction

SEAL_TOL = 0.0015  # m beyond the cup's margin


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


def apply(model, data, on: bool, force: float) -> int:
    """Set this tick's suction wrenches; returns the body held (-1 for none)."""
    cup_body = suction._ids(model)[1]
    pulled = suction._release(data, cup_body)
    if not on:
        return -1
    body, point = touching(model, data)
    if body < 0 or model.body_rootid[body] == 0 or model.body_weldid[body] == 0:
        return -1
    pull = -force * data.xmat[cup_body].reshape(3, 3)[:, 2]
    for b, f in ((body, pull), (cup_body, -pull)):
        data.xfrc_applied[b, :3] += f
        data.xfrc_applied[b, 3:] += np.cross(point - data.xipos[b], f)
    pulled.add(body)
    return body
