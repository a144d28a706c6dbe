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

from engine import planner  # noqa: E402
from engine.checker import parse_tokens  # noqa: E402
from engine.scene import from_record  # noqa: E402
from engine.world import World  # noqa: E402
from test_control_grasp import scene  # noqa: E402
from v2a_sim.control.physics import new  # noqa: E402
from v2a_sim.control.physics_setup import FINGER_CLOSE  # noqa: E402
from v2a_sim.control.registry import CONTROLLERS  # noqa: E402
from v2a_sim.control.rig import PhysFail  # noqa: E402
from v2a_sim.control.rollout import execute, rollout  # noqa: E402

# (instance, variant seed): one per liftable category, fingers (soft, hard, rim) and suction
HELD = [("bowl2", 0), ("glass1", 0), ("wine_glass1", 0), ("mug1", 0), ("soda_can", 0), ("thermos1", 0),
        ("fork1", 0), ("knife1", 0), ("spoon1", 0), ("scissors1", 0), ("chopping_board1", 0),
        ("plate1", 0), ("baking_tray1", 0),
        ("glass3", 0),  # a plastic glass in a hard grip: it crept to the pad edge under per-tick servo steps
        ("pan2", 0)]  # 1.6 kg on the 24 mm cup: it peeled off when tilted under per-tick servo steps
# the pack's glass bowl1 held by its rim pivoted in an 18 N pinch when inverted (a strict known
# failure until the soft rim pinch went to hands.RIM_SOFT_N)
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
    toks = "move::0 move::down grasp::hard move::up move::1".split()
    rig, steps, fail, _ = execute(ph, parse_tokens(toks, ph.n), toks)
    assert fail is None, steps[-1]
    assert rig.held_now(0)
    off = ph.tcp_mat().T @ (ph.obj_pos(0) - ph.tcp_pos())  # the glass in the hand's frame
    assert abs(off[0]) < 0.008 and abs(off[1]) < 0.003  # on the pads (1 cm either side), centred between them
