"""Kinematic checks on a scratch copy of the simulated state: which objects the arm would touch
moving through a list of poses."""
from __future__ import annotations

import math
import weakref
from contextlib import contextmanager

import numpy as np

from . import ik as ik_mod

_POSE_DATA = weakref.WeakKeyDictionary()  # Physics -> a scratch MjData for kinematic checks


def scratch_data(ph):
    """The scratch MjData of ``ph``'s model the kinematic checks pose the arm in (made once per Physics)."""
    d = _POSE_DATA.get(ph)
    if d is None:
        import mujoco
        d = _POSE_DATA[ph] = mujoco.MjData(ph.model)
    return d


@contextmanager
def raised_margins(ph, margin: float, bodies: bool = False):
    """The arm's collision margins raised to at least ``margin`` inside the block, restored after it,
    so a kinematic check counts near misses as touches.  MuJoCo prunes pairs by the bodies' compiled
    margins first (0 for the arm), so the geoms' alone count nothing: ``bodies`` raises the arm
    bodies' margins too (the push's check does; docs/control.md, kinematic checks)."""
    m, arm = ph.model, ph.arm_geom
    keep = m.geom_margin[arm].copy()
    ids = np.unique(m.geom_bodyid[arm]) if bodies else np.zeros(0, int)
    keep_b = m.body_margin[ids].copy()
    m.geom_margin[arm] = np.maximum(keep, margin)
    m.body_margin[ids] = np.maximum(keep_b, margin)
    try:
        yield
    finally:
        m.geom_margin[arm] = keep
        m.body_margin[ids] = keep_b


def path_hits(rig, poses, allowed, fingers: float | None = None, forbid=(), q0=None, margin: float = 0.0,
              cup: float | None = None, bodies: bool = False):
    """Objects outside ``allowed`` the arm would touch moving through ``poses`` (up to the first sample
    where it touches any: callers ask whether the path is clear) ((tcp point,
    orientation[, allowed here]) tuples): a kinematic check on a scratch copy of the state, every link, with the
    joint-space path between IK solutions sampled every 0.25 rad as the controller interpolates
    it; None when a pose is out of reach.  Contacts with the geoms ``forbid`` (an open lid of an
    allowed object) count wherever they are.  ``q0``: the joints the path starts from (default the
    current target).  ``margin``: near misses closer than this count as touches (the arm's collision
    margins raised that much for the check only, restored before returning).  ``cup``: the suction
    cup's extension (m) along the path (default: as it is now).  ``bodies``: the arm bodies' margins
    raised too, so the margin really counts (MuJoCo prunes pairs by body margins first)."""
    if margin > 0.0:
        with raised_margins(rig.ph, margin, bodies):
            return path_hits(rig, poses, allowed, fingers, forbid, q0, cup=cup)
    import mujoco
    ph = rig.ph
    d = scratch_data(ph)
    q, hits = np.asarray(rig.q if q0 is None else q0, float), set()
    d.qpos[:] = ph.data.qpos
    if fingers is not None:
        d.qpos[ph.finger_qadr] = fingers / 2
    if cup is not None:
        d.qpos[ph.suction_qadr] = cup
    for pose in poses:
        p, mat = pose[0], pose[1]
        ok = pose[2] if len(pose) > 2 else allowed
        r = rig.ik.solve(p, mat, q)
        if not r.ok:
            r = rig.ik.solve(p, mat, ik_mod.REST)
            if not r.ok:
                return None
        n = max(1, int(math.ceil(float(np.max(np.abs(r.q - q))) / 0.25)))
        for t in np.arange(1, n + 1) / n:
            d.qpos[ph.arm_qadr] = q + (r.q - q) * t
            mujoco.mj_fwdPosition(ph.model, d)
            hits.update(k for k in ph.arm_touches(d) if k not in ok)
            if forbid and d.ncon:
                pair = ph.arm_pair_l
                hits.update(pair[a][b] for a, b in d.contact.geom[:d.ncon].tolist()
                            if (a in forbid or b in forbid) and pair[a][b] >= 0)
            if hits:  # the path is not clear: the rest is not looked at
                return hits
        q = np.asarray(r.q, float)
    return hits
