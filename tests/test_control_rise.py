"""A held part's rise keeps off a standing open lid (v2a_sim/control/poses/held_rise.py).

bowl1 stands 2.5 cm from a food box's hinge (the layout of test-0004744, scene 499); the box is
opened first, then the bowl is gripped by its rim and raised.  Straight up, its rim met the lid's
tab 17 cm up and pushed the lid back (in the full scene it fell shut and hide_in failed
already_closed); the rise must slant off the lid without touching it, and the kinematic check must
see the straight path's contact (a check that never fires would pass only by luck).
"""
from __future__ import annotations

import math
import random

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from engine import catalogue
from v2a_sim.control.poses import held_rise
from v2a_sim.control.poses import lid as lid_pose
from v2a_sim.control.primitives import CONTROLLERS
from v2a_sim.control.twin.physics import new
from v2a_sim.control.verdict.rollout import physical
from v2a_sim.dataset.scenes import make_object

CAT = catalogue.load()
OPEN_GRASP = "move::1 avoid::0 move::down open move::up move::0 avoid::1 move::down grasp::soft"


def _obj(key, size, material, x, y, qw, qz):
    variant = next(v for v in CAT.instances[key]["variants"] if v["size"] == size and v["material"] == material)
    o = make_object(CAT, key, variant, random.Random(0), x, y, 2.0 * math.atan2(qz, qw))
    o["orientation"] = [qw, 0.0, 0.0, qz]
    return o


def _scene(full: bool = False):
    """bowl1 (0) and the food box (1); ``full``: scene 499's other objects too (the box is 5, the bowl 2)."""
    if full:
        return {"objects": [_obj("blender1", "large", "plastic", 0.5835, 0.0194, 0.679471, 0.733702),
                            _obj("food_box1", "medium-sized", "plastic", 0.5456, 0.2476, -0.326538, 0.945184),
                            _obj("bowl1", "medium-sized", "glass", 0.3556, 0.1357, -0.372906, 0.927869),
                            _obj("plate1", "medium-sized", "ceramic", 0.3979, -0.2102, 0.494059, 0.869428),
                            _obj("scissors1", "small", "metal", 0.5785, -0.1837, 0.432439, 0.901663),
                            _obj("food_box1", "medium-sized", "plastic", 0.3694, 0.2716, 0.758921, 0.651182)]}
    return {"objects": [_obj("bowl1", "medium-sized", "glass", 0.3556, 0.1357, -0.372906, 0.927869),
                        _obj("food_box1", "medium-sized", "plastic", 0.3694, 0.2716, 0.758921, 0.651182)]}


def test_held_rise_beside_an_open_lid_keeps_off_it():
    ph = new(_scene())
    v, steps, rig = physical(ph, OPEN_GRASP, "pick_up", [0], {})
    assert v.error is None and rig.held == 0, (v, steps[-1])
    m, d, step = ph.model, ph.data, ph.step
    lid = m.jnt_bodyid[m.joint(ph.twin.objects[1].lid_hinge).id]
    met = []

    def watched(n=1):  # every tick of the rise: the bowl's geoms against the lid body's
        ok = step(n)
        met.extend(1 for g1, g2 in d.contact.geom[:d.ncon].tolist()
                   if {m.geom_bodyid[g1], m.geom_bodyid[g2]} == {lid, m.body(ph.twin.objects[0].body).id})
        return ok
    ph.step = watched
    rig.notes = []
    CONTROLLERS["move_up"](rig)
    assert not met  # straight up, the bowl's rim met the tab 17 cm up (and in scene 499 the lid fell shut)
    assert ph.lid_angle(1) > lid_pose.OPEN_RAD
    assert any("slants" in n for n in rig.notes), rig.notes


def test_the_check_sees_the_lid_in_the_straight_rise():
    ph = new(_scene())
    v, steps, rig = physical(ph, OPEN_GRASP, "pick_up", [0], {})
    assert ph.lid_angle(1) > lid_pose.OPEN_RAD and rig.held == 0
    p = ph.tcp_pos()
    top = np.array([p[0], p[1], rig.travel_z()])
    assert held_rise.standing_lids(ph, 0) == [1]
    assert held_rise.rise_hits(rig, p, top, rig.allowed())  # the bowl's rim meets the tab
    q = held_rise.rise_top(rig, p, top[2], rig.allowed())
    assert np.linalg.norm(q[:2] - p[:2]) > 0.015 and not held_rise.rise_hits(rig, p, q, rig.allowed())


def test_hide_in_beside_the_open_box_is_done():
    ph = new(_scene(full=True))  # test-0004744: already_closed at the close before the slanted rise
    plan = ("move::5 avoid::1 avoid::2 move::down open move::up move::2 avoid::5 move::down grasp::soft "
            "move::up move::5 avoid::1 move::down release close")
    v, steps, _ = physical(ph, plan, "hide_in", [2, 5], {})
    assert v.success, (v, steps[-1])
