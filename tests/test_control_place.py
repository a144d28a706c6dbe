"""Placing held parts into containers, and grips that keep glass and ceramic whole.

Each test runs the planner's plan (or a plain token sequence) on the twin and reads the
outcome from the simulated state:
- a part released from travel height over an open container lands inside it (the hand
  aims the part's own centre over the opening and lets go just above the rim), and the
  hand is back at travel height afterwards, as the engine's state says;
- a 7.4 cm bowl in the 7.7 cm open fingers is taken by its rim, lifts whole and stays
  upright when the hand only comes down beside it;
- the crush detector still fires: a hard grip on a glass breaks it.
"""
from __future__ import annotations

import pytest

pytest.importorskip("mujoco")

from control_cases import recorded_scene
from engine import planner
from engine.scene import from_record
from engine.world import World
from test_control_grasp import scene
from v2a_sim.control.verdict import facts
from v2a_sim.control.twin.physics import new
from v2a_sim.control.verdict.rollout import rollout


def _scene(*placed, want=None):
    """scene(*placed) for the first seed whose objects have the wanted (index, material, size)."""
    for seed in range(200):
        rec = scene(*placed, seed=seed)
        if all(rec["objects"][i]["material"] == m and rec["objects"][i]["size"] == s for i, m, s in want or ()):
            return rec
    raise AssertionError(f"no seed gives {want}")


def _run(rec, task, targets, plan=None):
    w = World(from_record(rec))
    plan = plan or planner.solve(w, task, targets, {}).plan
    assert plan, f"the planner has no plan for {task} {targets}"
    ph = new(rec)
    return ph, rollout(ph, task, targets, {}, plan, world=w)


@pytest.mark.slow
def test_a_small_glass_dropped_into_a_tall_glass_lands_inside():
    """A 2.9 cm plastic glass let go over a 4.2 cm opening 12 cm up: the grasp holds it up to
    1 cm off the tcp and the opening fingers push it, so dropped as it hung it missed."""
    rec = _scene(("glass3", 0.40, -0.12, 0.0, "small"), ("glass2", 0.34, 0.10, 0.0),
                 want=[(0, "plastic", "small")])
    plan = ["move::0", "move::down", "grasp::hard", "move::up", "move::1", "release"]
    ph, out = _run(rec, "put_in", [0, 1], plan)
    assert out["symbolic"]["success"]
    assert out["physical"]["success"], out["physical"]
    assert ph.obj_up(0) > 0.9 and ph.obj_up(1) > 0.9
    assert ph.tcp_pos()[2] > 0.25  # the hand is back up: the engine's arm never went down


@pytest.mark.slow
def test_thin_scissors_dropped_into_an_open_box_stay_on_its_floor():
    """Let go from travel height, 4 mm scissors met the box's floor at 2.1 m/s (4 mm per 2 ms
    step) and went through it; let go 3 cm above the rim they rest inside."""
    rec = scene(("food_box1", 0.55, -0.10, 0.0), ("scissors1", 0.50, 0.10, 0.3))
    ph, out = _run(rec, "put_in", [1, 0])
    assert out["physical"]["success"], (out["physical"], out["plan"])
    assert "open" in out["plan"]
    assert ph.obj_pos(1)[2] > ph.obj_pos(0)[2] + 0.002  # on the floor, not under the box


@pytest.mark.slow
@pytest.mark.parametrize("task", ["pick_up", "fill"])
def test_the_small_bowl_is_taken_by_its_rim_and_stays_whole(task):
    """The 7.4 cm bowl2 between 7.7 cm open fingers: straddled, a finger a few mm off landed on
    its rim, tipped it (fill: not_upright) or closed on its inner curve (crushed)."""
    rec = _scene(("bowl2", 0.62, 0.28, 0.4, "small"), want=[(0, "ceramic", "small")])
    ph, out = _run(rec, task, [0])
    down = next(s for s in out["steps"] if s["token"] == "move::down")
    assert down.get("rim") is True, down
    assert out["physical"]["success"], out["physical"]
    assert ph.obj_up(0) > 0.9
    assert not any(e[0] == "shattered" for e in out["facts"]["events"])


@pytest.mark.slow
def test_a_hard_grip_still_breaks_a_glass():
    """The crush reading is the fingers' net press: a 70 N hard grip on a glass still breaks it."""
    rec = scene(("glass1", 0.5, 0.0, 0.0))
    ph, out = _run(rec, "pick_up", [0], ["move::0", "move::down", "grasp::hard"])
    assert out["physical"]["error"] == "crushed", out["physical"]
    assert not out["symbolic"]["success"]  # the engine wants grasp::soft for glass


def test_facts_inside_needs_the_part_within_the_cavity():
    """facts.inside is not loosened: a part beside the container is not inside it."""
    rec = scene(("glass2", 0.40, 0.10, 0.0), ("glass3", 0.40, 0.20, 0.0))
    ph = new(rec)
    from v2a_sim.control.motion.rig import Rig
    rig = Rig(ph, None)
    rig.tick(10, watch=False)
    assert not facts.inside(rig, 1, 0)


@pytest.mark.slow
def test_a_held_descent_stops_without_pressing_the_support():
    """The fingers closed on a small glass meet a tall glass's rim before the part reaches its
    floor: the guarded descent stops there and holds, it does not keep pushing (the target left
    two 1 cm steps lower pressed about 250 N on the rim and slid the hand 2 cm aside)."""
    import numpy as np
    from engine.checker import parse_tokens
    from v2a_sim.control.verdict.rollout import execute
    rec = _scene(("glass3", 0.40, -0.12, 0.0, "small"), ("glass2", 0.34, 0.10, 0.0),
                 want=[(0, "plastic", "small")])
    toks = ["move::0", "move::down", "grasp::hard", "move::up", "move::1", "move::down"]
    ph = new(rec)
    rig, steps, fail, _ = execute(ph, parse_tokens(toks, ph.n), toks)
    assert fail is None, steps
    assert abs((ph.wrist_force() - rig.tare)[2]) < 20.0
    assert np.linalg.norm(ph.tcp_pos()[:2] - ph.obj_pos(1)[:2]) < 0.015
    assert ph.obj_up(1) > 0.99




# the paper preset's val scene 29 (v2a generate --preset paper --seed 0)
VAL_SCENE_29 = recorded_scene("test_control_place.VAL_SCENE_29")


@pytest.mark.slow
def test_a_ceramic_mug_lowered_into_a_deep_kettle_lands_whole():
    """Val scene 29: a 5.2 cm ceramic mug into the 15 cm kettle beside a baking tray.  The lid
    check planned the descent to the floor, which no hand yaw clears, so the hand stayed across
    the hinge, met the standing lid 15 cm up, and the mug let go there broke (1.8 m/s).  Planned to
    where the palm stops, a yaw clears the lid; the mug slides down the eased pads, lands whole."""
    idx = {o["file"]: k for k, o in enumerate(VAL_SCENE_29["objects"])}
    m, k = idx["mug1"], idx["kettle1"]
    plan = [f"move::{k}", "move::down", "open", "move::up", f"move::{m}", "move::down", "grasp::soft", "move::up",
            f"move::{k}", "move::down", "release"]
    ph, out = _run(VAL_SCENE_29, "put_in", [m, k], plan)
    assert out["symbolic"]["success"], out["symbolic"]
    assert out["physical"]["success"], out["physical"]
    assert not any(e[0] == "shattered" for e in out["facts"]["events"])


# the paper preset's val scene 95
VAL_SCENE_95 = recorded_scene("test_control_place.VAL_SCENE_95")


@pytest.mark.slow
def test_a_bowl_pinched_by_its_rim_goes_into_a_pot_whole():
    """Val scene 95: the glass bowl1 pinched by its rim (one finger outside its wall) into pot1.
    Lowered towards the floor, the outer finger came down on the pot's rim (170 N) and tore the
    bowl out of the pinch (slip); the fingers now stop above the walls they do not pass."""
    idx = {o["file"]: k for k, o in enumerate(VAL_SCENE_95["objects"])}
    b, k = idx["bowl1"], idx["pot1"]
    plan = [f"move::{k}", "move::down", "open", "move::up", f"move::{b}", "move::down", "grasp::soft", "move::up",
            f"move::{k}", "move::down", "release", "close"]
    ph, out = _run(VAL_SCENE_95, "hide_in", [b, k], plan)
    assert out["symbolic"]["success"], out["symbolic"]
    assert out["physical"]["success"], out["physical"]
    assert not any(e[0] == "shattered" for e in out["facts"]["events"])


# the paper preset's val scene 180: two kettles 4 cm apart
VAL_SCENE_180 = recorded_scene("test_control_place.VAL_SCENE_180")


@pytest.mark.slow
def test_a_raised_release_does_not_meet_the_close_neighbour():
    """Val scene 180: a soda can released from travel height over kettle1, whose twin stands 4 cm
    away with its lid lever towards it.  The engine lowers nothing in a raised release, so the
    controller's own descent into the kettle minds every other object: the descent the lid check
    passed with the hand body under 1 mm from the twin's lever met it (a strict ``touched`` before
    ``grip.release``).  The can still ends inside, the twin untouched."""
    plan = ["move::1", "avoid::0", "move::down", "open", "move::up", "move::2", "move::down", "grasp::hard",
            "move::up", "move::1", "rotate", "release"]
    ph, out = _run(VAL_SCENE_180, "rotate_put_in", [2, 1], plan)
    assert out["symbolic"]["success"], out["symbolic"]
    assert out["physical"]["success"], out["physical"]
    assert out["facts"]["moved_m"][0] < 0.002
