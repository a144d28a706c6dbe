"""The push's pose search (v2a_sim/control/poses/push_pose.py) beside close neighbours.

Two scenes of the paper dataset's val split (records copied here) whose ground-truth pushes the hand
could not make clear of an avoided neighbour: a plate pushed front with a toaster 2.9 cm behind it
(the descending hand body met the toaster 3 cm behind the plate's rim) and a pan pushed behind beside
a larger pan (the hand met its lid and lever). The close-in ways in (the start 1.5 cm nearer) make
them; the kinematic check's margin is raised for the check only.
"""
from __future__ import annotations

import numpy as np
import pytest
from control_cases import recorded_scene

from v2a_sim.sim import meshes

pack_meshes = pytest.mark.skipif(meshes.mode() == "procedural" or meshes.pack_dir() is None,
                                 reason="needs the SHOP-VRB pack's meshes")

SCENES = {int(k): v for k, v in recorded_scene("test_control_push_pose.SCENES").items()}

CASES = [("plate_front_of_toaster", 405, [1, 3], "push_towards", "move::1 avoid::0 move::down avoid::0 move::front"),
         ("pan_behind_beside_a_pan", 46, [0], "push_dir", "move::0 avoid::1 move::down avoid::1 move::behind")]


@pack_meshes
@pytest.mark.slow
@pytest.mark.parametrize("name,scene,targets,task,plan", CASES, ids=[c[0] for c in CASES])
def test_push_clear_of_a_close_neighbour(name, scene, targets, task, plan):
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.verdict.rollout import rollout
    ph = new({"objects": SCENES[scene]})
    params = {"direction": plan.split("::")[-1]} if task == "push_dir" else {}
    out = rollout(ph, task, targets, params, plan)
    step = out["steps"][-1]
    assert step["ok"], (step, out["physical"])  # the push step itself: no touch, no block
    assert 0.06 <= step["moved_m"][0] <= 0.14 and step["moved_m"][1] < 0.04, step


def test_check_margin_counts_near_misses_and_is_restored():
    """A near miss counts as a touch with a margin and not without one, and the model's collision
    margins are what they were after the check (they are the simulation's too)."""
    from v2a_sim.control.poses import push_pose
    from v2a_sim.control.poses import push_way
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.motion.rig import Rig
    ph = new({"objects": SCENES[405]})
    rig = Rig(ph)
    before = ph.model.geom_margin.copy()
    p = ph.obj_pos(0)
    mat = push_pose.hand_mat(0.0, 0.0)
    near = [((p[0], p[1], 0.13), mat, frozenset())]  # the fingertips about a centimetre over the 11.2 cm toaster
    assert push_way.first_hit(rig, near) == 1
    assert push_way.first_hit(rig, near, margin=0.06) == 0
    assert np.array_equal(ph.model.geom_margin, before)
    assert push_way.first_hit(rig, [((p[0], p[1], 0.10), mat, frozenset())]) == 0  # on it


# val scenes where the clearest yaw was 45 degrees off square to the push, outside the friction cone
# (atan mu, 19 deg for metal): pot1 slid 4.4 cm aside along the slanted fingers pushed behind, kettle1
# 4.0 cm pushed left; a yaw within the cone is tried first through every centred and side way in.
CONE_SCENES = {int(k): v for k, v in recorded_scene("test_control_push_pose.CONE_SCENES").items()}
CONE_CASES = [("pot_behind", 76, [1], "move::1 avoid::2 move::down avoid::2 move::behind"),
              ("kettle_left", 111, [2], "move::2 move::down move::left")]


@pack_meshes
@pytest.mark.slow
@pytest.mark.parametrize("name,scene,targets,plan", CONE_CASES, ids=[c[0] for c in CONE_CASES])
def test_push_square_within_the_friction_cone(name, scene, targets, plan):
    import math
    from v2a_sim.control.primitives import push
    from v2a_sim.control.poses import push_pose
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.verdict.rollout import rollout
    ph = new({"objects": CONE_SCENES[scene]})
    seen = []
    orig = push.find_push_pose

    def spy(rig, i, start, u, *a):
        pose = orig(rig, i, start, u, *a)
        seen.append(push_pose.slant_yaw(pose.yaw, math.atan2(u[1], u[0]) + math.pi / 2) <= push_pose.friction_cone(ph,
                                                                                                                   i))
        return pose
    push.find_push_pose = spy
    try:
        out = rollout(ph, "push_dir", targets, {"direction": plan.split("::")[-1]}, plan)
    finally:
        push.find_push_pose = orig
    step = out["steps"][-1]
    assert seen == [True]
    assert step["ok"], (step, out["physical"])
    assert 0.06 <= step["moved_m"][0] <= 0.14 and step["moved_m"][1] <= 0.03, step  # landed within 3 cm aside


def test_check_margin_counts_a_near_miss_of_a_few_millimetres():
    """3 mm over the toaster's first contact the 5 mm check margin counts a touch, 8 mm over it not
    (the push's check raises the arm bodies' margins too: MuJoCo prunes pairs by them)."""
    from v2a_sim.control.poses import push_pose
    from v2a_sim.control.poses import push_way
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.motion.rig import Rig
    ph = new({"objects": SCENES[405]})
    rig = Rig(ph)
    p, mat = ph.obj_pos(0), push_pose.hand_mat(0.0, 0.0)
    hit = lambda z, m=0.0: push_way.first_hit(rig, [((p[0], p[1], z), mat, frozenset())], margin=m) == 0  # noqa: E731
    z = next(z for z in np.arange(0.16, 0.08, -0.001) if hit(z))  # the highest tcp height that touches
    assert hit(z + 0.003, push_pose.CHECK_MARGIN) and not hit(z + 0.008, push_pose.CHECK_MARGIN)


def test_travel_height_clears_the_tall_neighbours_under_the_way():
    """The turn and the crossing to above the drop point go TRAVEL_CLEAR over the top (lid lever
    included, above the bbox) of a tall neighbour within the hand's reach of the way; with the
    neighbour moved far off the height stays as it was."""
    import copy
    from v2a_sim.control.poses import push_way
    from v2a_sim.control.twin.physics import new
    objs = [copy.deepcopy(o) for o in CONE_SCENES[111][1:]]  # the pan and the purple kettle 28 cm from it
    ph = new({"objects": objs})
    c, k = ph.obj_pos(0)[:2], 1
    top = push_way.object_top(ph, k)
    assert top > ph.obj_pos(k)[2] + ph.height[k] - 0.005  # its lid and lever count
    near = ph.obj_pos(k)[:2] + np.array([0.0, 0.12])  # the hand 12 cm beside the kettle
    assert push_way.travel_z(ph, 0, near, c, 0.10, set()) == pytest.approx(top + push_way.TRAVEL_CLEAR)
    objs[1]["3d_coords"] = [0.25, -0.35, 0.0]
    ph = new({"objects": objs})
    assert push_way.travel_z(ph, 0, c + np.array([0.0, 0.05]), c, 0.10, set()) == 0.10
