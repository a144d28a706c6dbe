"""The empty hand's descent next to a tall neighbour (lower.lower_at) and the measurements after it.

A 15.6 cm knife lies 1.4 cm from a soda can (the val split's scene 4): over the knife's middle
every yaw of the 5 cm wide hand meets the can, so the hand comes down over a spot farther along
the blade, the suction cup seals there, and a fingertip measurement presses at that spot
instead of moving back over the middle.  Outcomes are read from the simulated state.
"""
from __future__ import annotations


import numpy as np
import pytest

pytest.importorskip("mujoco")

from test_control_grasp import needs_pack, scene
from v2a_sim.control.constants import FINGER_OPEN
from v2a_sim.control.twin import geometry as geo
from v2a_sim.control.twin import kinematics
from v2a_sim.control.primitives import lower, travel
from v2a_sim.control.twin.physics import new
from v2a_sim.control.motion.rig import Rig
from v2a_sim.control.verdict.rollout import rollout

KNIFE_BY_CAN = (("knife1", 0.404, -0.257, 2.902, "large"), ("soda_can", 0.444, -0.283, 0.4, "large"))


def _knife_by_can():
    rec = scene(*KNIFE_BY_CAN)
    assert max(rec["objects"][0]["bbox"][:2]) > 0.12 and rec["objects"][1]["bbox"][2] > 0.07
    return rec


def test_ray_down_sees_the_part_under_the_hand():
    """mj_ray excludes one body only: with the hand over the knife the rays met the arm, so no flat
    spot was ever found under a hand (the suction spot and the press spot fell back to the centre)."""
    rec = _knife_by_can()
    ph = new(rec)
    rig = Rig(ph)
    travel.move_to(rig, 0)
    c = ph.obj_pos(0)[:2]
    assert np.linalg.norm(ph.tcp_pos()[:2] - c) < 0.01
    k, z = geo.ray_down(ph, c)
    assert k == 0 and 0.0 < z < 0.01
    assert geo.long_axis_spots(ph, 0, 0.045), "the blade is flat along its axis"


def test_knife_beside_a_can_is_lifted_from_along_its_blade():
    rec = _knife_by_can()
    out = rollout(new(rec), "pick_up", [0], {}, "move::0 avoid::1 move::down grasp::attach move::up")
    assert out["physical"]["success"], out["physical"]
    down = out["steps"][2]
    assert down["ok"]


def test_roughness_presses_where_the_hand_came_down():
    rec = _knife_by_can()
    out = rollout(new(rec), "measure_roughness", [0], {}, "move::0 avoid::1 move::down measure::roughness")
    assert out["physical"]["success"], out["physical"]


def test_check_margin_leaves_the_model_as_it_was():
    rec = _knife_by_can()
    ph = new(rec)
    rig = Rig(ph)
    travel.move_to(rig, 0)
    before = ph.model.geom_margin.copy()
    from v2a_sim.control.twin import ik as ik_mod
    p = ph.obj_pos(1) + [0.0, 0.0, 0.05]
    near = kinematics.path_hits(rig, [(p + [0.0, 0.0, 0.1], ik_mod.down_mat(0.0))], frozenset(), margin=0.02)
    assert np.array_equal(before, ph.model.geom_margin)
    assert near == kinematics.path_hits(rig, [(p + [0.0, 0.0, 0.1], ik_mod.down_mat(0.0))], frozenset(), margin=0.02)


def test_bowl_rim_grip_keeps_the_hand_off_a_pots_lever():
    """The rim point with the most footprint clearance put the 20 cm hand on pot1's lid lever (val
    scene 395); the rim points are now checked kinematically, the closing fingers too."""
    rec = scene(("pot1", 0.373, -0.098, 3.005, "small"), ("bowl2", 0.543, 0.027, 5.798, "small"))
    out = rollout(new(rec), "pick_up", [1], {}, "move::1 move::down grasp::soft move::up")
    assert out["physical"]["success"], out["physical"]


def test_roughness_in_a_bowl_turns_the_hand_off_a_stand_mixer():
    """The rim grip's yaw pointed the hand at a stand mixer; the press into the bowl turns it first."""
    rec = scene(("bowl2", 0.336, 0.071, 0.443, "large"), ("blender1", 0.527, 0.066, 4.562, "large"))
    out = rollout(new(rec), "measure_roughness", [0], {}, "move::0 move::down measure::roughness")
    assert out["physical"]["success"], out["physical"]


SPOON_BY_COFFEE_MAKER = (("spoon1", 0.629, -0.169, 3.125, "small"), ("coffee_maker1", 0.4665, -0.0772, -1.92, "large"))


@needs_pack  # the procedural coffee maker is a full 21 cm box: its top still meets the wrist 6 cm along the spoon
def test_spoon_beside_a_coffee_maker_is_lifted_from_near_its_end():
    """A 21 cm coffee maker 6.6 cm from a spoon on the robot's side (the test split's scene 248, beyond
    the clearance, so the hand minds it): over the spoon's middle, and up to 0.3 of its length along it,
    the wrist (link 6, 8.8 cm off the flange axis towards the base, its underside about 17 cm over the
    tcp) met the coffee maker's top at every yaw; farther along the handle it passes beside it."""
    from v2a_sim.control.poses import descent
    rec = scene(*SPOON_BY_COFFEE_MAKER)
    ph = new(rec)
    assert geo.engine_gap(ph, 0, 1) > geo.clearance() and ph.height[1] > 0.2
    rig = Rig(ph)
    travel.move_to(rig, 0)
    lower.lower_at(rig, 0, frozenset())  # raises PhysFail('touched') if the arm meets the coffee maker
    length = max(ph.scene.objects[0].bbox[:2])
    off = float(np.linalg.norm(np.asarray(rig.spot[1]) - ph.obj_pos(0)[:2]))
    assert descent.OFFSET_REACH * length < off <= descent.OFFSET_REACH_FAR * length + 1e-6
    out = rollout(new(rec), "pick_up", [0], {}, "move::0 move::down grasp::attach move::up")
    assert out["physical"]["success"], out["physical"]


FORK_BY_BOARD = (("chopping_board2", 0.4364, 0.0052, 1.271, "large"), ("glass3", 0.3062, -0.0301, 2.342, "small"),
                 ("fork1", 0.338, -0.0525, 2.928, "small"))


def test_suction_check_runs_the_cup_out():
    """A fork 5 mm from a chopping board whose top stands above the fork's (the val split's scene 59): the
    descent's check with the cup retracted passed over the fork's middle, and grasp::attach's cup, run out
    to the fork's top and overhanging its edge, met the board.  The check now runs the cup out as the
    grasp does: over the spot it picks the run-out cup keeps off the board, and the plan succeeds."""
    from v2a_sim.control.poses import descent
    rec = scene(*FORK_BY_BOARD)
    ph = new(rec)
    rig = Rig(ph)
    travel.move_to(rig, 2)
    lower.lower_at(rig, 2, frozenset({0, 1}))
    from v2a_sim.control.twin import ik as ik_mod
    p = ph.tcp_pos()
    dont = descent.minded(rig, 2, frozenset({0, 1}))[0]
    assert descent.cup_clear(rig, (p[0], p[1], p[2] - descent.CUP_DESCENT), ik_mod.down_mat(rig.yaw), dont,
                              descent.CUP_OPENING, 0.0)
    out = rollout(new(rec), "pick_up", [2], {}, "move::2 avoid::0 avoid::1 move::down grasp::attach move::up")
    assert out["physical"]["success"], out["physical"]


GLASS_BY_KETTLE = (("kettle1", 0.4601, 0.0866, 1.76, "large"), ("glass4", 0.3212, 0.018, 4.86, "large"))


def test_straddle_beside_a_kettle_lever_keeps_room_to_spare():
    """glass4 5.7 cm from a kettle (the test split's scene 648, beyond the clearance, so the hand minds it):
    every pointing-down straddle meets the kettle's lever or passes it by under 2.5 mm (the check's margin
    was not applied: MuJoCo prunes pairs by body margins, 0 for the arm), and the one taken met the lever.
    The descent's check now raises the arm bodies' margins too, and a straddle asks every pointing-down and
    leaning pose for that room before any without it: the pose taken clears the kettle by ROOMY[-1]."""
    from v2a_sim.control.poses import descent
    from v2a_sim.control.poses import tilt
    rec = scene(*GLASS_BY_KETTLE)
    ph = new(rec)
    assert geo.engine_gap(ph, 1, 0) > geo.clearance()
    rig = Rig(ph)
    travel.move_to(rig, 1)
    top = ph.tcp_pos()[2]
    z, c = descent.grasp_height(ph, 1), ph.obj_pos(1)
    above = c[2] + ph.height[1] + 0.04
    hi = list(np.linspace(top, above, 2 + int((top - above) / 0.08))[:-1])
    path = [(c[0], c[1], h) for h in [*hi, *np.linspace(above, z, 4)]]
    yaw, lean = tilt.roomy_yaw(rig, 1, frozenset(), path, len(hi), free=True, fingers=FINGER_OPEN, straddle=True,
                               attach=False)
    assert yaw is not None
    pts, n_high = tilt.dense(path, len(hi)) if lean else (path, len(hi))
    assert descent.descent_clear(rig, 1, frozenset(), pts, n_high, yaw, fingers=FINGER_OPEN,
                                 margin=descent.ROOMY[-1], mat=tilt.mat(yaw, lean))
    out = rollout(new(rec), "empty", [1], {}, "move::1 move::down grasp::hard move::up flip")
    assert out["physical"]["success"], out["physical"]


def test_descent_margin_counts_with_the_bodies_raised():
    """kinematics.path_hits(bodies=True) counts a near miss the geoms' margins alone do not (MuJoCo prunes the
    pair by the bodies' compiled margins, 0 for the arm), and leaves the model's margins as they were."""
    from v2a_sim.control.twin import ik as ik_mod
    rec = scene(*GLASS_BY_KETTLE)
    ph = new(rec)
    rig = Rig(ph)
    travel.move_to(rig, 1)
    c, mat = ph.obj_pos(1) + [min(ph.scene.objects[1].bbox[:2]) / 2 - 0.006, 0.0, 0.0], ik_mod.down_mat(rig.yaw)

    # the closed hand held still over the glass's rim, tcp at height z: what it touches but the kettle
    def hits(z, **kw):
        r = rig.ik.solve([c[0], c[1], z], mat, rig.q)
        return kinematics.path_hits(rig, [([c[0], c[1], z], mat)], frozenset({0}), fingers=0.0, q0=r.q, **kw)

    zs = c[2] + ph.height[1] + np.arange(0.03, -0.02, -0.001)
    near = next(z for z, z_lower in zip(zs, zs[1:]) if hits(z) == set() and hits(z_lower) == {1})  # 1 mm off
    keep = ph.model.body_margin.copy(), ph.model.geom_margin.copy()
    assert hits(near, margin=0.005, bodies=True) == {1}
    assert np.array_equal(keep[0], ph.model.body_margin) and np.array_equal(keep[1], ph.model.geom_margin)
    assert hits(near + 0.02, margin=0.005, bodies=True) == set()


def test_only_a_straddle_check_raises_the_body_margins(monkeypatch):
    """A finger straddle's descent check counts its margin (the bodies' margins raised); a hover's (before
    open, press_button, a push) keeps the geoms' alone, whose choices the lid, button and push controllers
    were built on (counted there, 9 plans of test 4501-5500 failed that had passed)."""
    from v2a_sim.control.poses import descent
    seen = []
    real = descent.path_hits

    def spy(*a, **kw):
        seen.append(kw.get("bodies", False))
        return real(*a, **kw)
    monkeypatch.setattr(descent, "path_hits", spy)
    ph = new(scene(*GLASS_BY_KETTLE))
    for j, straddled in ((0, False), (1, True)):  # the kettle: a hover (its lid); the glass: a straddle
        assert geo.straddles(ph, j) == straddled
        rig = Rig(ph)
        travel.move_to(rig, j)
        seen.clear()
        lower.lower_at(rig, j, frozenset())
        assert seen and set(seen) == {straddled}, (j, seen)
        travel.rise(rig, rig.allowed())
