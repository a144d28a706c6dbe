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

from v2a_sim.sim import meshes

pack_meshes = pytest.mark.skipif(meshes.mode() == "procedural" or meshes.pack_dir() is None,
                                 reason="needs the SHOP-VRB pack's meshes")

SCENES = {405: [
    {"file": "toaster1", "name": "toaster", "category": "toaster", "shape": "cuboid", "size": "large",
     "material": "metal", "colour": "metallic", "3d_coords": [0.3075, -0.1623, 0.0],
     "orientation": [0.695903, 0.0, 0.0, 0.718135], "bbox": [0.19746, 0.10884, 0.1122], "scale_factor": 0.6,
     "weight_gt": 3800, "weight": "heavy", "movability": "movable", "stackable": False, "stack_base": False,
     "pickupable": False},
    {"file": "plate1", "name": "plate", "category": "plate", "shape": "flat", "size": "medium-sized",
     "material": "ceramic", "colour": "white", "3d_coords": [0.4758, -0.1244, 0.0],
     "orientation": [-0.114399, 0.0, 0.0, 0.993435], "bbox": [0.14664, 0.14676, 0.01446], "scale_factor": 0.6,
     "weight_gt": 480, "weight": "medium-weight", "movability": "portable", "stackable": False, "stack_base": True,
     "pickupable": False},
    {"file": "toaster1", "name": "toaster", "category": "toaster", "shape": "cuboid", "size": "large",
     "material": "metal", "colour": "metallic", "3d_coords": [0.4319, 0.1089, 0.0],
     "orientation": [-0.844007, 0.0, 0.0, 0.536332], "bbox": [0.19746, 0.10884, 0.1122], "scale_factor": 0.6,
     "weight_gt": 3800, "weight": "heavy", "movability": "movable", "stackable": False, "stack_base": False,
     "pickupable": False},
    {"file": "scissors1", "name": "scissors", "category": "scissors", "shape": "irregularly shaped", "size": "small",
     "material": "metal", "colour": "black", "3d_coords": [0.6081, 0.0536, 0.0],
     "orientation": [0.901597, 0.0, 0.0, 0.432578], "bbox": [0.09006, 0.03324, 0.00396], "scale_factor": 0.6,
     "weight_gt": 120, "weight": "light", "movability": "portable", "stackable": False, "stack_base": False,
     "pickupable": False}],
    46: [
    {"file": "pot1", "name": "pot", "category": "pot", "shape": "cylindrical", "size": "medium-sized",
     "material": "metal", "colour": "metallic", "3d_coords": [0.3815, -0.1321, 0.0],
     "orientation": [0.43182, 0.0, 0.0, 0.90196], "bbox": [0.15313, 0.12366, 0.08307], "scale_factor": 0.45,
     "weight_gt": 1100, "weight": "heavy", "movability": "portable", "stackable": False, "stack_base": False,
     "pickupable": False},
    {"file": "pot1", "name": "pot", "category": "pot", "shape": "cylindrical", "size": "large", "material": "metal",
     "colour": "metallic", "3d_coords": [0.5486, -0.2185, 0.0], "orientation": [-0.392542, 0.0, 0.0, 0.919734],
     "bbox": [0.20418, 0.16488, 0.11076], "scale_factor": 0.6, "weight_gt": 1100, "weight": "heavy",
     "movability": "portable", "stackable": False, "stack_base": False, "pickupable": False},
    {"file": "fork1", "name": "fork", "category": "fork", "shape": "long and thin shaped", "size": "small",
     "material": "metal", "colour": "metallic", "3d_coords": [0.4505, 0.1688, 0.0],
     "orientation": [0.970177, 0.0, 0.0, 0.242398], "bbox": [0.01716, 0.156, 0.00744], "scale_factor": 0.6,
     "weight_gt": 70, "weight": "light", "movability": "portable", "stackable": False, "stack_base": False,
     "pickupable": True}]}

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
CONE_SCENES = {76: [
    {'file': 'spoon1', 'name': 'spoon', 'category': 'spoon', 'shape': 'long and thin shaped', 'size': 'small',
     'material': 'metal', 'colour': 'metallic', '3d_coords': [0.5159, -0.1057, 0.0],
     'orientation': [-0.016672, 0.0, 0.0, 0.999861], 'bbox': [0.02502, 0.14838, 0.01242], 'scale_factor': 0.6,
     'weight_gt': 90, 'weight': 'light', 'movability': 'portable', 'stackable': False, 'stack_base': False,
     'pickupable': True},
    {'file': 'pot1', 'name': 'pot', 'category': 'pot', 'shape': 'cylindrical', 'size': 'large', 'material': 'metal',
     'colour': 'metallic', '3d_coords': [0.5656, 0.1575, 0.0], 'orientation': [0.957049, 0.0, 0.0, 0.289925],
     'bbox': [0.20418, 0.16488, 0.11076], 'scale_factor': 0.6, 'weight_gt': 1100, 'weight': 'heavy',
     'movability': 'portable', 'stackable': False, 'stack_base': False, 'pickupable': False},
    {'file': 'spoon1', 'name': 'spoon', 'category': 'spoon', 'shape': 'long and thin shaped', 'size': 'small',
     'material': 'metal', 'colour': 'metallic', '3d_coords': [0.5776, -0.0158, 0.0],
     'orientation': [-0.988156, 0.0, 0.0, 0.15345], 'bbox': [0.02502, 0.14838, 0.01242], 'scale_factor': 0.6,
     'weight_gt': 90, 'weight': 'light', 'movability': 'portable', 'stackable': False, 'stack_base': False,
     'pickupable': True}],
    111: [
    {'file': 'kettle1', 'name': 'kettle', 'category': 'kettle', 'shape': 'irregularly shaped', 'size': 'large',
     'material': 'metal', 'colour': 'brown', '3d_coords': [0.365, -0.1068, 0.0],
     'orientation': [-0.796832, 0.0, 0.0, 0.604201], 'bbox': [0.14844, 0.13248, 0.15306], 'scale_factor': 0.6,
     'weight_gt': 2400, 'weight': 'heavy', 'movability': 'movable', 'stackable': False, 'stack_base': False,
     'pickupable': False},
    {'file': 'pan1', 'name': 'pan', 'category': 'pan', 'shape': 'irregularly shaped', 'size': 'large',
     'material': 'metal', 'colour': 'black', '3d_coords': [0.5049, 0.1678, 0.0],
     'orientation': [-0.141266, 0.0, 0.0, 0.989972], 'bbox': [0.30738, 0.16806, 0.03192], 'scale_factor': 0.6,
     'weight_gt': 2900, 'weight': 'heavy', 'movability': 'portable', 'stackable': False, 'stack_base': True,
     'pickupable': False},
    {'file': 'kettle1', 'name': 'kettle', 'category': 'kettle', 'shape': 'irregularly shaped', 'size': 'large',
     'material': 'metal', 'colour': 'purple', '3d_coords': [0.5867, -0.0779, 0.0],
     'orientation': [-0.517657, 0.0, 0.0, 0.855588], 'bbox': [0.14844, 0.13248, 0.15306], 'scale_factor': 0.6,
     'weight_gt': 2400, 'weight': 'heavy', 'movability': 'movable', 'stackable': False, 'stack_base': False,
     'pickupable': False}]}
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
