"""The touch read-out counts only contacts the solver makes active.

The suction cup's collision geom has a 4 mm gap (its seal test reads contacts that near), so MuJoCo
lists it as an inactive contact (no force) up to 4 mm beyond its margin; such a listing is no touch.
"""
from __future__ import annotations

import mujoco
import numpy as np
import pytest

pytest.importorskip("mujoco")

from test_control_grasp import scene
from v2a_sim.control.twin import ik as ik_mod
from v2a_sim.control.twin.physics import CUP_EXT_M, new
from v2a_sim.control.motion.rig import Rig


def _cup_over_board(ph, rig, z):
    """The arm set (no stepping) with the cup run out, the tcp at height z over the board's centre."""
    c = ph.obj_pos(0)
    r = rig.ik.solve([c[0], c[1], z], ik_mod.down_mat(0.0), rig.q)
    ph.data.qpos[ph.arm_qadr] = r.q
    ph.data.qpos[ph.suction_qadr] = CUP_EXT_M
    mujoco.mj_forward(ph.model, ph.data)


def _board_contacts(ph):
    """(distance, includemargin) of every contact between an arm geom and the board."""
    d, out = ph.data, []
    for k in range(d.ncon):
        a, b = d.contact.geom[k]
        if ph.arm_pair_l[a][b] == 0:
            out.append((float(d.contact.dist[k]), float(d.contact.includemargin[k])))
    return out


def test_touched_means_an_active_contact():
    rec = scene(("chopping_board1", 0.5, 0.0, 0.0))
    ph = new(rec)
    rig = Rig(ph)
    top = ph.obj_pos(0)[2] + ph.height[0]
    seen_inactive = seen_active = False
    for z in top + np.arange(0.04, 0.0, -0.0005):
        _cup_over_board(ph, rig, z)
        cons = _board_contacts(ph)
        active = any(dist < inc for dist, inc in cons)
        assert (0 in ph.arm_touches()) == active, (z - top, cons)
        seen_inactive |= bool(cons) and not active
        seen_active |= active
    assert seen_inactive and seen_active  # the scan passed through the cup's gap band and into contact
