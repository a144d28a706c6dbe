"""Suction for ``grasp::attach``: a vacuum pull that acts only while the cup touches.

MuJoCo's adhesion actuator (and a weld) inject their forces in joint space,
where the wrist force-torque sensor cannot see them, so a suction-held plate
would weigh nothing.  Here the pull is an equal and opposite pair of external
wrenches (``data.xfrc_applied``) on the suction cup and on the body it
touches, at the contact point, along the cup's axis: the contact carries the
compression, the sensor reads the payload's weight, and the object falls as
soon as the cup loses contact or the vacuum is switched off.

Call :func:`apply` before every ``mj_step`` while suction is wanted (and once
with ``on=False`` to release).  Touching means a cup contact closer than the
cup's margin (4 mm; such contacts are detected but carry no force).
"""
from __future__ import annotations

import weakref
from typing import NamedTuple

import numpy as np

SUCTION_N = 36.0  # a 24 mm cup at -80 kPa
CUP_GEOM, CUP_BODY = "suction_cup_collision", "suction_cup"


class Hold(NamedTuple):
    body: int  # MuJoCo body id pulled, -1 when none
    force: float  # newtons applied


# MjData -> (its time, body ids pulled on the last call).  Weakly keyed on the data itself: an
# id(data) key outlived its MjData, and a new one at the same address inherited stale body ids
# (an IndexError on a smaller model); a data whose clock went back (reset) starts clean.
_PULLED = weakref.WeakKeyDictionary()


def cup_ids(model):
    """(cup geom id, cup body id, the cup geom's margin) of ``model``."""
    g = model.geom(CUP_GEOM)
    return g.id, model.body(CUP_BODY).id, float(g.margin[0])


def release_pulls(data, cup_body) -> set:
    """Clear the pull wrenches last applied in ``data`` (and the cup body's); the new, empty set of pulled bodies."""
    t, pulled = _PULLED.get(data, (-1.0, set()))
    if data.time < t:
        pulled = set()  # reset: the wrenches were cleared with the state
    for b in pulled | {cup_body}:
        data.xfrc_applied[b] = 0.0
    pulled = set()
    _PULLED[data] = (float(data.time), pulled)
    return pulled


def touching(model, data):
    """(body id, contact point) of what the cup touches, or (-1, None)."""
    cup, _, margin = cup_ids(model)
    n = data.ncon
    if n == 0:
        return -1, None
    c = data.contact
    g1, g2, dist = c.geom1[:n], c.geom2[:n], c.dist[:n]
    mask = ((g1 == cup) | (g2 == cup)) & (dist < margin)
    if not mask.any():
        return -1, None
    other = np.where(g1[mask] == cup, g2[mask], g1[mask])
    bodies = model.geom_bodyid[other]
    body = int(np.bincount(bodies).argmax())
    return body, c.pos[:n][mask][bodies == body].mean(axis=0)


def apply(model, data, on: bool, force: float = SUCTION_N) -> Hold:
    """Set this step's suction wrenches; returns which body is held."""
    cup_body = cup_ids(model)[1]
    pulled = release_pulls(data, cup_body)
    if not on:
        return Hold(-1, 0.0)
    body, point = touching(model, data)
    if body < 0 or model.body_rootid[body] == 0 or model.body_weldid[body] == 0:
        return Hold(-1, 0.0)  # nothing, or something fixed to the world (the table)
    pull = -force * data.xmat[cup_body].reshape(3, 3)[:, 2]  # towards the cup (against its axis)
    for b, f in ((body, pull), (cup_body, -pull)):
        data.xfrc_applied[b, :3] += f
        data.xfrc_applied[b, 3:] += np.cross(point - data.xipos[b], f)
    pulled.add(body)
    return Hold(body, force)
