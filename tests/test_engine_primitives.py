"""Each primitive's preconditions (the error it reports) and effects."""
import pytest
from conftest import make_world, obj

from engine import checker, primitives
from engine.world import HOME, NONE, POINT


def run(w, plan):
    return checker.check(w, plan)


def final(w, plan):
    v = run(w, plan)
    assert v.error is None, v.message
    return v.state


def fails(w, plan, code, step=None):
    v = run(w, plan)
    assert v.error == code, v.message
    if step is not None:
        assert v.step == step
    return v


def test_every_primitive_is_registered():
    assert set(primitives.PRIMITIVES) == {
        "avoid", "move_to", "move_dir", "move_up", "move_down", "grasp", "release", "open",
        "close", "measure", "shake", "rotate", "flip", "press_button", "fill"}


def test_start_state(kitchen):
    s = kitchen.initial
    assert (s.arm, s.down, s.held, s.grip, s.avoid) == (HOME, False, NONE, "", frozenset())
    assert not s.facts


def test_kitchen_has_no_close_neighbours(kitchen):
    for i in range(kitchen.n):
        at_i = kitchen.initial._replace(arm=i, xy=kitchen.initial.pos[i])
        assert primitives.avoid_needs(kitchen, at_i) == frozenset()


def test_move_to_and_lowering(kitchen):
    s = final(kitchen, "move::1 move::down")
    assert s.arm == 1 and s.down and s.xy == kitchen.initial.pos[1]
    fails(kitchen, "move::down", "no_object", 0)
    fails(kitchen, "move::1 move::down move::2", "arm_down", 2)
    fails(kitchen, "move::1 move::down move::down", "arm_down", 2)
    fails(kitchen, "move::1 move::up", "arm_up", 1)


def test_grasp_needs_the_right_grip(kitchen):
    assert final(kitchen, "move::0 move::down grasp::soft").held == 0
    fails(kitchen, "move::0 move::down grasp::hard", "wrong_grip", 2)
    fails(kitchen, "move::3 move::down grasp::hard", "wrong_grip", 2)
    assert final(kitchen, "move::3 move::down grasp::attach").grip == "attach"
    fails(kitchen, "move::2 move::down grasp::hard", "not_liftable", 2)
    fails(kitchen, "move::0 grasp::soft", "arm_up", 1)
    fails(kitchen, "move::0 move::down grasp::soft grasp::soft", "gripper_full", 3)


def test_lift_carry_and_place_back(kitchen_tall):
    k = kitchen_tall
    s = final(k, "move::1 move::down grasp::hard move::up move::left move::down release")
    x, y = k.initial.pos[1]
    assert s.pos[1] == pytest.approx((x, y - k.step)) and s.held == NONE
    fails(k, "move::1 move::down grasp::hard move::up move::right move::right move::down", "blocked", 6)
    assert ("lifted", 1) in final(k, "move::1 move::down grasp::hard move::up").facts


def test_a_lidded_pot_is_too_wide_to_lift(kitchen):
    fails(kitchen, "move::1 move::down grasp::hard", "not_liftable", 2)


def test_release_raised_fragile_shatters(kitchen):
    s = final(kitchen, "move::0 move::down grasp::soft move::up release")
    assert ("shattered", 0) in s.facts
    fails(kitchen, "move::0 move::down grasp::soft move::up release move::0 move::down", "shattered", 6)


def test_lowered_release_is_gentle(kitchen):
    s = final(kitchen, "move::0 move::down grasp::soft move::up move::down release")
    assert ("shattered", 0) not in s.facts and s.support[0] == -1


def test_lid_open_close_and_fit(kitchen):
    fails(kitchen, "move::0 move::down open", "no_lid", 2)
    s = final(kitchen, "move::1 move::down open")
    assert ("open", 1) in s.facts
    fails(kitchen, "move::1 move::down open open", "already_open", 3)
    fails(kitchen, "move::1 move::down close", "already_closed", 2)
    fails(kitchen, "move::0 move::down grasp::soft move::up move::0", "is_held", 4)


def test_put_in_needs_open_lid(kitchen):
    closed = "move::0 move::down grasp::soft move::up move::1 move::down release"
    fails(kitchen, closed, "cannot_place", 6)
    s = final(kitchen, "move::1 move::down open move::up " + closed + " close")
    assert ("inside", 0, 1) in s.facts and ("open", 1) not in s.facts and s.pos[0] == s.pos[1]


def test_objects_inside_a_closed_container_cannot_be_reached(kitchen):
    hide = ("move::1 move::down open move::up move::0 move::down grasp::soft move::up "
            "move::1 move::down release close move::up")
    fails(kitchen, hide + " move::0 move::down", "lid_closed", 14)


def test_stack_on_base(kitchen):
    s = final(kitchen, "move::0 move::down grasp::soft move::up move::4 move::down release")
    assert ("on_top", 0, 4) in s.facts and s.support[0] == 4
    fails(kitchen, "move::0 move::down grasp::soft move::up move::4 move::down release "
                   "move::up move::4 move::down grasp::attach", "blocked", 10)

def test_only_stackable_objects_stack(kitchen_tall):
    fails(kitchen_tall, "move::1 move::down grasp::hard move::up move::4 move::down release", "cannot_place", 6)


def test_drop_onto_object_topples(kitchen_tall):
    fails(kitchen_tall, "move::1 move::down grasp::hard move::up move::4 release", "unstable_drop", 5)


def test_measurements(kitchen):
    s = final(kitchen, "move::0 move::down measure::stiffness measure::roughness")
    assert {("measured", "stiffness", 0), ("measured", "roughness", 0)} <= s.facts
    fails(kitchen, "move::0 move::down measure::elasticity", "fragile", 2)
    fails(kitchen, "move::4 move::down measure::stiffness", "not_squeezable", 2)
    fails(kitchen, "move::0 move::down measure::weight", "gripper_empty", 2)
    fails(kitchen, "move::0 move::down grasp::soft measure::weight", "arm_down", 3)
    s = final(kitchen, "move::0 move::down grasp::soft move::up measure::weight")
    assert ("measured", "weight", 0) in s.facts
    fails(kitchen, "move::0 move::down grasp::soft measure::roughness", "gripper_full", 3)


def test_held_actions_record_where_they_happen(kitchen):
    s = final(kitchen, "move::3 move::down grasp::attach move::up move::1 shake flip rotate")
    assert ("shaken", 3, 1) in s.facts and ("flipped", 3, 1) in s.facts and ("rotated", 3) in s.facts
    assert s.yaw[3] != kitchen.initial.yaw[3]
    fails(kitchen, "move::3 move::down grasp::attach shake", "arm_down", 3)
    fails(kitchen, "move::3 shake", "gripper_empty", 1)


def test_flip_spills(kitchen):
    fill_then_flip = "move::0 move::down fill grasp::soft move::up flip"
    s = final(kitchen, fill_then_flip)
    assert ("filled", 0) not in s.facts


def test_power_and_fill(kitchen):
    s = final(kitchen, "move::2 move::down press_button")
    assert ("on", 2) in s.facts
    assert ("on", 2) not in final(kitchen, "move::2 move::down press_button press_button").facts
    fails(kitchen, "move::0 move::down press_button", "not_powered", 2)
    fails(kitchen, "move::2 move::down fill", "lid_closed", 2)
    assert ("filled", 2) in final(kitchen, "move::2 move::down open fill").facts
    fails(kitchen, "move::4 move::down fill", "not_fillable", 2)
    fails(kitchen, "move::0 move::down fill fill", "already_filled", 3)


def test_push_moves_one_step_and_carries_the_arm(kitchen):
    s = final(kitchen, "move::0 move::down move::right")
    x, y = kitchen.initial.pos[0]
    assert s.pos[0] == pytest.approx((x, y + kitchen.step)) and s.xy == s.pos[0]
    assert ("pushed", 0) in s.facts and ("lifted", 0) not in s.facts
    fails(kitchen, "move::0 move::down move::left move::left", "out_of_reach", 3)
    fails(kitchen, "move::0 move::down move::front", "not_avoided", 2)


def test_travel_step_leaves_workspace():
    w = make_world(obj("mug1", 0.30, -0.35), obj("bowl1", 0.6, 0.2))
    fails(w, "move::0 move::left", "out_of_reach", 1)


def test_close_neighbour_needs_avoid_and_avoid_is_consumed():
    w = make_world(obj("mug1", 0.45, 0.0), obj("glass1", 0.45, 0.085), obj("bowl1", 0.62, -0.2))
    assert primitives.avoid_needs(w, w.initial._replace(arm=0, xy=w.initial.pos[0])) == {1}
    v = fails(w, "move::0 move::down", "not_avoided", 1)
    assert "avoid::1" in v.message
    assert run(w, "move::0 avoid::1 move::down").error is None
    fails(w, "avoid::1 move::0 move::down", "not_avoided", 2)


def test_push_corridor_blocked_and_avoided():
    w = make_world(obj("mug1", 0.45, 0.0), obj("glass1", 0.45, 0.09), obj("bowl1", 0.62, -0.25))
    fails(w, "move::0 avoid::1 move::down move::right", "blocked", 3)
    fails(w, "move::0 avoid::1 move::down move::front", "not_avoided", 3)
    assert run(w, "move::0 avoid::1 move::down avoid::1 move::front").error is None
    # pushing away from the glass puts the gripper between the two: still avoid it
    fails(w, "move::0 avoid::1 move::down move::left", "not_avoided", 3)


def test_verdict_state_is_the_one_before_the_failing_step(kitchen):
    v = run(kitchen, "move::0 move::down grasp::hard")
    assert v.state.arm == 0 and v.state.down and v.state.held == NONE


def test_point_lowering_lands_on_nothing(kitchen):
    s = final(kitchen, "move::3 move::down grasp::attach move::up move::behind move::down")
    assert s.arm == POINT and s.down


def _data_world(name):
    import json
    from pathlib import Path

    from engine import scene
    from engine.world import World
    return World(scene.from_record(json.loads((Path(__file__).parent / "data" / name).read_text())))


def test_an_object_cannot_go_into_what_rests_in_it():
    """Regression: releasing bowl 1 into bowl 5 while 5 sat in 1 made a support cycle
    and both the checker and the planner looped forever."""
    from engine import planner
    w = _data_world("support_cycle_scene.json")
    plan = ("move::5 avoid::1 avoid::3 move::down grasp::soft move::up move::1 avoid::3 avoid::5 "
            "move::down release move::up avoid::3 avoid::5 move::down grasp::soft move::up move::5 "
            "avoid::3 move::down release move::up move::1 move::down")
    v = run(w, plan)
    assert v.error in ("is_held", "cannot_place", "not_avoided", "lid_closed"), v.message
    s = final(w, "move::5 avoid::1 avoid::3 move::down grasp::soft move::up move::1 avoid::3 avoid::5 "
                 "move::down release")
    assert ("inside", 5, 1) in s.facts
    fails(w, "move::5 avoid::1 avoid::3 move::down grasp::soft move::up move::1 avoid::3 avoid::5 "
             "move::down release move::up avoid::3 avoid::5 move::down grasp::soft move::up move::5 "
             "move::down", "is_held", 18)
    # the small bowl always nests inside the big one, never on top: proven, not looped
    r = planner.solve(w, "stack", (5, 1), {})
    assert r.plan is None and r.reason.startswith("no sequence"), r.reason


def test_a_push_and_its_reverse_return_to_the_same_state():
    """Regression: float drift (x + 0.1 - 0.1 != x) kept impossible pushes unproven."""
    from engine import planner
    w = make_world(obj("thermos1", 0.4922, -0.0246), obj("bowl1", 0.62, 0.25))
    s = final(w, "move::0 move::down move::front move::behind move::right move::left")
    assert s.pos[0] == w.initial.pos[0]
    w = _data_world("push_drift_scene.json")
    r = planner.solve(w, "push_towards", (2, 3), {})
    assert r.plan is None and r.reason.startswith("no sequence"), r.reason
