"""A push whose hand leans sideways (v2a_sim/control/poses/push_way.py: side_leans, leaning_rise), and a stroke
that ends where the check says its next pose would touch (push.steer_pose).

A glass pushed behind (towards the arm's base) with a thermos 5.6 cm beside the push line at the
end of the stroke: the thermos's lid levers stand out 2 cm either side of its 4.4 cm body, 15 cm up,
and link 7 (the flange, 11-21 cm above the tcp) met one at every upright yaw, while a hand across the
push met the thermos with its 20 cm body. The fingers along the push, leaning 20 degrees about
them, keep link 7 5.5 cm aside. The hand came down leaning too (the descent's tilted straddle):
levelled at once for the push's rise, it swung link 7 into the same lever.
(The scene is from the dev sample, test split of the paper dataset, scene 460.)
"""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from v2a_sim.sim import meshes

pack_meshes = pytest.mark.skipif(meshes.mode() == "procedural" or meshes.pack_dir() is None,
                                 reason="needs the SHOP-VRB pack's meshes")


def _obj(file, cat, shape, size, mat, colour, xy, q, bbox, weight_g, weight, mov, stackable, base, pick):
    return {"file": file, "name": cat, "category": cat, "shape": shape, "size": size, "material": mat, "colour": colour,
            "3d_coords": [xy[0], xy[1], 0.0], "orientation": [q[0], 0.0, 0.0, q[1]], "bbox": bbox, "scale_factor": 0.6,
            "weight_gt": weight_g, "weight": weight, "movability": mov, "stackable": stackable, "stack_base": base,
            "pickupable": pick}


SCENE = {"objects": [
    _obj("plate1", "plate", "flat", "medium-sized", "ceramic", "white", (0.4716, 0.1068), (-0.549449, 0.835527),
         [0.14664, 0.14676, 0.01446], 480, "medium-weight", "portable", False, True, False),
    _obj("thermos1", "thermos", "cylindrical", "medium-sized", "metal", "cyan", (0.5996, 0.094), (-0.060477, 0.99817),
         [0.0441, 0.04428, 0.14694], 400, "medium-weight", "portable", False, False, True),
    _obj("pot1", "pot", "cylindrical", "large", "metal", "metallic", (0.5146, -0.177), (0.670486, 0.741922),
         [0.20418, 0.16488, 0.11076], 1100, "heavy", "portable", False, False, False),
    _obj("glass4", "glass", "cylindrical", "medium-sized", "plastic", "blue", (0.6721, 0.0379), (0.712433, 0.70174),
         [0.04992, 0.0501, 0.05646], 110, "light", "portable", True, False, True)]}
PLAN = "move::3 avoid::1 move::down avoid::0 avoid::1 move::behind"


@pack_meshes
@pytest.mark.slow
def test_push_leaning_sideways_past_a_thermos_lever(monkeypatch):
    from v2a_sim.control.primitives import push
    from v2a_sim.control.primitives import push_lift
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.verdict.rollout import rollout
    poses, tilts = [], []
    search, lean_rise = push.find_push_pose, push_lift.leaning_rise

    def spy(rig, *a):
        poses.append(search(rig, *a))
        return poses[-1]

    def spy_rise(rig, *a):
        tilts.append(rig.tilt)
        return lean_rise(rig, *a)
    monkeypatch.setattr(push, "find_push_pose", spy)
    monkeypatch.setattr(push_lift, "leaning_rise", spy_rise)
    ph = new(SCENE)
    out = rollout(ph, "push_dir", [3], {"direction": "behind"}, PLAN + " move::up")
    assert tilts and tilts[0] != 0.0  # the descent leaned: the push's rise kept its lean
    step = [s for s in out["steps"] if s["token"] == "move::behind"][0]
    assert step["ok"], (step, out["physical"])
    assert 0.06 <= step["moved_m"][0] <= 0.14 and step["moved_m"][1] < 0.04, step
    pose = poses[0]
    assert pose.clear and pose.roll != 0.0 and pose.tilt == 0.0, pose
    assert abs(math.cos(pose.yaw)) > 0.999  # the fingers along the push (behind: -x)
    assert out["physical"]["success"], out["physical"]  # the rise after it (move::up) kept clear too


def test_side_leans_keep_the_pads_off_the_table_and_the_contact_low():
    from v2a_sim.control.poses import push_way
    from v2a_sim.control.poses import tipping
    ph = SimpleNamespace(height=[0.056])
    u = np.array([-1.0, 0.0])
    leans = push_way.side_leans(SimpleNamespace(height=[0.044]), 0, u, 0.024, 1.0)
    assert sorted(abs(r) for r in leans) == sorted(2 * list(push_way.SIDE_LEANS)) and sum(leans) == 0.0
    r20 = push_way.SIDE_LEANS[0]  # glass4 (5.6 cm) at 2.8 cm: 30 degrees lowers the body's edge onto its rim
    assert push_way.side_leans(ph, 0, u, 0.028, 1.0) == push_way.side_leans(ph, 0, u, 0.028, 0.0376) == [r20, -r20]
    for r in push_way.SIDE_LEANS:  # the pads' lowest corner of each lean stays PAD_CLEAR above the table
        assert 0.028 - tipping.TIP_DZ * math.cos(r) - push_way.PAD_HALF * math.sin(r) >= push_way.PAD_CLEAR
    assert push_way.side_leans(ph, 0, u, tipping.Z_THIN, 1.0) == []  # a knife's pads, 0.7 mm up: no lean
    assert push_way.side_leans(ph, 0, u, tipping.Z_LOW, 1.0) == []  # 1.5 mm up: no lean either
    assert push_way.side_leans(ph, 0, u, 0.028, 0.02) == []  # it would tip the glass
    assert push_way.side_leans(SimpleNamespace(height=[0.072]), 0, u, 0.064, 1.0) == []  # high on a mug: it tipped
    for h in (0.13, 0.147):  # a wine glass, a thermos: the body laid along the push would run into them
        assert push_way.side_leans(SimpleNamespace(height=[h]), 0, u, 0.017, 1.0) == []


def test_along_yaws_are_the_fingers_along_the_push():
    from v2a_sim.control.poses import push_way
    u = np.array([0.0, 1.0])
    yaws = [0.0, math.pi / 2, math.pi / 4, -math.pi / 2, math.pi / 2 + math.radians(15), 3 * math.pi / 2]
    assert push_way.along_yaws(yaws, u) == [math.pi / 2, -math.pi / 2, 3 * math.pi / 2]


KNIFE_SCENE = {"objects": [
    _obj("coffee_maker1", "coffee_maker", "cylindrical", "large", "plastic", "black", (0.5671, -0.0468), (0.823613,
                                                                                                          0.567152),
         [0.10974, 0.16458, 0.21], 3200, "heavy", "movable", False, False, False),
    _obj("knife1", "knife", "long and thin shaped", "small", "metal", "metallic", (0.4571, 0.1024), (0.065636,
                                                                                                     0.997844),
         [0.01794, 0.156, 0.00354], 70, "light", "portable", False, False, True),
    _obj("blender1", "blender", "irregularly shaped", "large", "plastic", "blue", (0.389, -0.2411), (0.181555,
                                                                                                     0.983381),
         [0.10884, 0.1836, 0.18054], 3000, "heavy", "movable", False, False, False)]}


@pack_meshes
@pytest.mark.slow
def test_the_stroke_ends_before_a_pose_the_check_says_touches(monkeypatch):
    """A knife pushed end-on towards a coffee maker turns broadside and the stroke runs past the pose
    search's 15 cm; where not even the checked push line is clear (link 7 would meet the coffee maker
    20 cm up) the stroke ends, judged by how far the knife went (dev sample, test scene 452)."""
    from v2a_sim.control.poses import push_way
    from v2a_sim.control.primitives import push
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.verdict.rollout import rollout
    steer, got = push.steer_pose, []

    def spy(rig, *a):
        got.append(steer(rig, *a))
        p, mat = got[-1]
        assert p is None or push_way.first_hit(rig, [(p, mat, a[-1])]) == 1  # every pose the stroke takes is clear
        return got[-1]
    monkeypatch.setattr(push, "steer_pose", spy)
    ph = new(KNIFE_SCENE)
    out = rollout(ph, "push_towards", [1, 0], {}, "move::1 move::down avoid::0 move::left")
    assert got and got[-1][0] is None  # the stroke ended on the check, not on the knife's travel
    assert out["physical"]["success"], out["physical"]
