"""Held objects stay held through a flip: fingers by friction, the suction cup by its seal.

For one instance of every category the engine lets the arm lift, alone on the table, the
planner's ``check_other_side`` plan (lower, grasp with the catalogue's grip, lift, flip) must
succeed physically: the object turned past upside down and back, still held.  The negative
controls show the hold is physical (no weld): the same flip with a slack grip or a weak
vacuum drops the object, and the verdict says ``slip``.
"""
from __future__ import annotations

import math

import pytest

pytest.importorskip("mujoco")

from engine import planner
from engine.checker import parse_tokens
from engine.scene import from_record
from control_cases import recorded_scene
from engine.world import World
from test_control_grasp import needs_pack, scene
from v2a_sim.control.twin.physics import new
from v2a_sim.control.twin.setup import FINGER_CLOSE
from v2a_sim.control.primitives import CONTROLLERS
from v2a_sim.control.errors import PhysFail
from v2a_sim.control.verdict.rollout import execute, rollout

# (instance, variant seed): one per liftable category, fingers (soft, hard, rim) and suction
HELD = [("bowl2", 0), ("glass1", 0), ("wine_glass1", 0), ("mug1", 0), ("soda_can", 0), ("thermos1", 0),
        ("fork1", 0), ("knife1", 0), ("spoon1", 0), ("scissors1", 0), ("chopping_board1", 0),
        ("plate1", 0), ("baking_tray1", 0),
        ("glass3", 0),  # a plastic glass in a hard grip: it crept to the pad edge under per-tick servo steps
        ("pan2", 0)]  # 1.6 kg on the 24 mm cup: it peeled off when tilted under per-tick servo steps
# the pack's glass bowl1 held by its rim pivoted in an 18 N pinch when inverted (a strict known
# failure until the soft rim pinch went to grip.RIM_SOFT_N)
KNOWN = [("bowl1", 0)]


def _case(inst: str, seed: int):
    rec = scene((inst, 0.5, 0.05, 0.4), seed=seed)
    plan = planner.solve(World(from_record(rec)), "check_other_side", [0], {}).plan
    assert plan and plan[-1] == "flip", plan
    return rec, plan


@pytest.mark.slow
@pytest.mark.parametrize("inst,seed", HELD + KNOWN)
def test_flip_keeps_the_object_in_hand_and_turns_it_over(inst, seed):
    rec, plan = _case(inst, seed)
    ph = new(rec)
    out = rollout(ph, "check_other_side", [0], {}, plan)
    assert out["physical"]["success"], out["physical"]
    flip = out["steps"][-1]
    assert flip["token"] == "flip" and flip["least_up"] < -0.9, flip  # really upside down
    assert ph.obj_up(0) > 0.9  # and back upright, still in the hand
    assert ph.obj_pos(0)[2] > 0.1


def _lifted(inst: str):
    rec, plan = _case(inst, 0)
    ph = new(rec)
    toks = plan[:-1]
    rig, steps, fail, _ = execute(ph, parse_tokens(toks, ph.n), toks)
    assert fail is None, steps
    assert rig.held == 0
    return ph, rig


@pytest.mark.slow
def test_a_slack_finger_grip_drops_the_object_in_a_flip():
    ph, rig = _lifted("glass1")
    ph.set_fingers(FINGER_CLOSE, 0.3)  # 0.3 N per finger: friction cannot carry the glass
    rig.begin()
    with pytest.raises(PhysFail) as e:
        CONTROLLERS["flip"](rig, None)
    assert e.value.code == "slip"
    assert not rig.held_now(0)


@pytest.mark.slow
def test_a_weak_vacuum_drops_a_board_in_a_flip():
    ph, rig = _lifted("chopping_board1")
    ph.set_suction(0.06, on=True, force=1.0)  # far below the board's weight
    rig.begin()
    with pytest.raises(PhysFail) as e:
        CONTROLLERS["flip"](rig, None)
    assert e.value.code == "slip"
    assert not ph.cup_touches(0)


def test_the_suction_cup_contact_is_the_cups_own():
    """The cup's lip sets its contact (priority over the objects' 1): stiff, with rolling friction
    for the seal's peel resistance; finger pads still take the object's friction (roughness)."""
    ph = new(scene(("spoon1", 0.5, 0.0, 0.0)))
    m = ph.model
    cup, pad = m.geom("suction_cup_collision").id, m.geom("left_pad").id
    obj = [g for g in range(m.ngeom) if ph.owner[g] == 0 and m.geom_contype[g]]
    assert m.geom_priority[cup] > max(m.geom_priority[g] for g in obj)
    assert m.geom_condim[cup] == 6 and math.isclose(m.geom_friction[cup][2], 0.006)
    assert m.geom_priority[pad] < max(m.geom_priority[g] for g in obj)


@pytest.mark.slow
def test_a_small_plastic_glass_stays_between_the_pads_on_the_way():
    """Lift and carry 25 cm: the rise and the travel are one smooth straight sweep each.  The
    rise's chain of 8 cm stop-and-go moves and the travel's single joint-space move (the hand
    tilts on the way) slid this 5 cm glass 10 mm along the 2 cm pads and out (a strict failure
    of val-0001263's scene before ``Rig.sweep_line``)."""
    rec = scene(("glass3", 0.272, 0.2113, -2.55, "small"), ("chopping_board1", 0.5208, 0.2239, 0.19, "small"))
    rec["objects"][0]["material"] = "plastic"
    ph = new(rec)
    toks = ["move::0", "move::down", "grasp::hard", "move::up", "move::1"]
    rig, steps, fail, _ = execute(ph, parse_tokens(toks, ph.n), toks)
    assert fail is None, steps[-1]
    assert rig.held_now(0)
    off = ph.tcp_mat().T @ (ph.obj_pos(0) - ph.tcp_pos())  # the glass in the hand's frame
    assert abs(off[0]) < 0.008 and abs(off[1]) < 0.003  # on the pads (1 cm either side), centred between them


# the paper preset's val scene 168
VAL_SCENE_168 = recorded_scene("test_control_hold.VAL_SCENE_168")


@needs_pack  # the grasp yaw that puts joint 7 near its limit is the pack meshes' one
@pytest.mark.slow
def test_a_held_glass_is_carried_where_its_grasp_yaw_is_out_of_reach():
    """Val scene 168: glass3 taken at yaw 1.83 (joint 7 at -2.54) and carried over plate1 at
    x 0.47, y -0.17, where that yaw needs joint 7 beyond its -2.90 limit (a strict ``unreachable``
    before ``travel.move_to``).  The hand turns half a turn on the way, in one sweep, and the
    glass arrives centred between the pads and is stacked on the plate."""
    ph = new(VAL_SCENE_168)
    toks = ["move::4", "move::down", "grasp::hard", "move::up", "move::1", "move::down", "release"]
    out = rollout(ph, "stack", [4, 1], {}, toks)
    assert out["physical"]["success"], out["physical"]
    assert any("turned" in n for n in out["steps"][4]["notes"]), out["steps"][4]  # the turn was needed
    assert out["steps"][4]["tcp"][:2] == pytest.approx([0.4245, -0.2112], abs=0.01)


def test_the_flip_duration_bounds_every_joints_peak_speed():
    """``held.half_turn_s`` with the flip's ``by_travel`` sweep (``rig.sweep_path``, the sweep's own
    interpolation) peaks at most FLIP_JOINT_SPEED on every joint of random paths where one segment
    carries most of a joint's travel; the same duration spent evenly on the segments (the old sweep)
    outruns it (joint 5 at 5-7 rad/s flung scissors off the cup, test-0001120)."""
    import numpy as np

    from v2a_sim.control.primitives import held
    from v2a_sim.control.twin.ik import sweep_path

    class _Rig:
        grip = "attach"
    rng = np.random.default_rng(0)
    worst_even = 0.0
    for trial in range(40):
        steps = rng.uniform(0.0, 0.3, size=(6, 7))
        steps[rng.integers(6), rng.integers(7)] = rng.uniform(0.5, 1.5)  # one long segment
        qs = np.vstack([np.zeros(7), np.cumsum(steps, axis=0)])
        dur, n = held.half_turn_s(_Rig, qs), 20000
        for by_travel in (True, False):
            peak = float(np.max(np.abs(np.diff(sweep_path(qs, n, by_travel)[:n + 1], axis=0)))) / (dur / n)
            if by_travel:
                assert peak <= held.FLIP_JOINT_SPEED * 1.01, (trial, peak)
            else:
                worst_even = max(worst_even, peak)
    assert worst_even > held.FLIP_JOINT_SPEED * 1.2  # spent evenly, the same duration did not bound it


# the paper preset's test scene 117 (scissors 5 sealed 3 cm off its centre)
TEST_SCENE_117 = recorded_scene("test_control_hold.TEST_SCENE_117")


@pytest.mark.slow
def test_scissors_sealed_off_centre_stay_on_the_cup_in_a_flip():
    """Test scene 117: scissors sealed 3 cm off their centre of mass (the flat spot a clear yaw
    allows); the half turn's wrist swings joint 5 1.03 rad in its last 30 degrees, which at the
    span-only duration ran at 5-7 rad/s and flung them off (a strict ``slip`` before the duration
    counted the sweep's peak joint speed, ``held.half_turn_s``)."""
    out = rollout(new(TEST_SCENE_117), "check_other_side", [5], {}, "move::5 move::down grasp::attach move::up flip")
    assert out["physical"]["success"], out["physical"]
    assert out["steps"][-1]["least_up"] < -0.9


TEST_SCENE_577 = recorded_scene("test_control_hold.TEST_SCENE_577")
    # the paper preset's test scene 577 (catalogue v4)


@pytest.mark.slow
def test_a_flip_keeps_the_wrist_a_margin_off_a_tall_neighbour():
    """Test scene 577: glass2 flipped 25 cm from coffee_maker1's centre.  The first reachable pose
    passed the kinematic check with no margin, and the inverted wrist (link6), a little off its
    checked path, met the coffee maker's top (a strict ``touched`` before ``held.FLIP_MARGIN``)."""
    from v2a_sim.control.verdict.rollout import rollout
    out = rollout(new(TEST_SCENE_577), "empty", [0], {}, "move::0 move::down grasp::soft move::up flip")
    assert out["physical"]["success"], out["physical"]


TEST_SCENE_720 = recorded_scene("test_control_hold.TEST_SCENE_720")
    # the paper preset's test scene 720 (catalogue v4)


@pytest.mark.slow
def test_a_carried_step_is_bounded_at_the_hands_point_and_reached_leaning():
    """Test scene 720: scissors1 sealed 2.2 cm off its centre and carried one step front, to x 0.73
    by the engine's hand point (its centre), x 0.753 by the tcp: out of the engine's workspace read
    at the tcp, and out of the pointing-down hand's reach at travel height (a strict ``out_of_reach``,
    then ``unreachable``).  Read at the hand's commanded point and reached with the hand leaning,
    the step is done; a second step front leaves the workspace physically as symbolically."""
    from v2a_sim.control.verdict.rollout import rollout
    plan = "move::1 move::down grasp::attach move::up move::front"
    out = rollout(new(TEST_SCENE_720), "pick_up_move_dir", [1], {"direction": "front"}, plan)
    assert out["physical"]["success"], out["physical"]
    out = rollout(new(TEST_SCENE_720), "pick_up_move_dir", [1], {"direction": "front"}, plan + " move::front")
    assert out["symbolic"]["error"] == "out_of_reach"
    assert out["physical"]["error"] == "out_of_reach", out["physical"]
