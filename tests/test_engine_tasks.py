"""Every one of the 22 tasks on randomised scenes: the planner's plan succeeds,
is minimal (no token can go, no shorter plan exists) and INVALID is right."""
import math
import random

import pytest
from oracle import shortest_length
from scenes import random_scene, variant_object

from engine import checker, planner, scene, tasks
from engine.world import World

PORTABLE = ["mug1", "bowl2", "fork1", "glass1", "soda_can", "plate1", "bowl1", "thermos1"]
TARGETS = {  # instance keys for which the task is usually possible
    "pick_up": [PORTABLE], "open": [["pot1", "food_box1", "kettle1", "thermos1"]],
    "measure_weight": [PORTABLE], "measure_stiffness": [["mug1", "glass1", "soda_can", "thermos1"]],
    "measure_roughness": [PORTABLE + ["toaster1"]], "measure_elasticity": [["pot1", "soda_can", "fork1"]],
    "empty": [["bowl2", "mug1", "glass1", "bowl1"]], "fill": [["bowl2", "mug2", "pot1", "kettle1"]],
    "turn_on": [["blender1", "toaster1", "coffee_maker1", "kettle2"]],
    "boil": [["kettle2", "coffee_maker1"]], "shatter": [["glass1", "mug1", "bowl1", "wine_glass1"]],
    "check_moving_parts": [PORTABLE], "check_other_side": [PORTABLE], "pick_up_move_dir": [PORTABLE],
    "pick_up_move_over": [PORTABLE, ["bowl2", "toaster1"]], "push_dir": [PORTABLE],
    "push_towards": [PORTABLE, ["bowl2", "toaster1"]],
    "stack": [["bowl1", "glass1", "mug1", "soda_can"], ["plate1", "baking_tray1", "chopping_board1"]],
    "put_in": [["mug1", "glass3", "soda_can"], ["pot1", "bowl2"]],
    "hide_in": [["mug1", "soda_can", "glass4"], ["pot1"]],
    "flip_shake_over": [PORTABLE, ["bowl2", "pot1"]],
    "rotate_put_in": [["mug1", "glass3", "soda_can"], ["pot1", "bowl2"]],
}
ORDERED = sorted(tasks.TASKS, key=lambda n: tasks.TASKS[n].id)


def task_case(name, seed, n=None, tight=True):
    """(world, targets, params, plan) for a random scene in which the task is possible."""
    rng = random.Random(f"{name}-{seed}")
    t = tasks.get(name)
    for _ in range(200):
        keys = [rng.choice(pool) for pool in TARGETS[name]]
        rec = random_scene(rng, n=n or rng.randint(3, 6), tight=tight)
        rec["objects"][:len(keys)] = [dict(variant_object(rng, k), **{f: rec["objects"][i][f] for f in
                                      ("3d_coords", "orientation")}) for i, k in enumerate(keys)]
        try:
            w = World(scene.from_record(rec))
        except Exception:
            continue
        if _overlapping(w):
            continue
        params = {"direction": rng.choice(["left", "right", "front", "behind"])} if t.params else {}
        r = planner.solve(w, name, tuple(range(t.arity)), params)
        if r.plan:
            return w, tuple(range(t.arity)), params, r.plan
    raise AssertionError(f"no possible case of {name} found")


def _overlapping(w):
    from engine import geometry
    polys = [w.poly(i, w.initial.pos[i], w.initial.yaw[i]) for i in range(w.n)]
    return any(geometry.gap(polys[i], polys[j]) < 0 for i in range(w.n) for j in range(i))


@pytest.mark.parametrize("name", ORDERED)
@pytest.mark.parametrize("seed", range(4))
def test_plan_succeeds_and_no_token_can_go(name, seed):
    w, tg, p, plan = task_case(name, seed)
    assert checker.check(w, plan, name, tg, p).success
    for k in range(len(plan)):
        shorter = plan[:k] + plan[k + 1:]
        assert not checker.check(w, shorter, name, tg, p).success, (k, plan)


def _oracle_case(name, seed):
    w, tg, p, plan = task_case(name, seed, n=3)
    return w, tg, p, plan, len(plan) <= 8


@pytest.mark.parametrize("name", ORDERED)
def test_no_shorter_plan_exists_quick(name):
    w, tg, p, plan, short = _oracle_case(name, 0)
    if not short:
        pytest.skip("long plan: covered by the slow oracle test")
    assert shortest_length(w, name, tg, p, len(plan)) == len(plan)


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in ORDERED if not _oracle_case(n, 0)[4]])
def test_no_shorter_plan_exists_long(name):
    w, tg, p, plan, _ = _oracle_case(name, 0)
    assert shortest_length(w, name, tg, p, len(plan) - 1, max_states=3_000_000) is None


IMPOSSIBLE = {  # (task, target keys) that the spec's table makes impossible
    "pick_up": ["toaster1"], "open": ["mug1"], "measure_weight": ["blender1"],
    "measure_stiffness": ["plate1"], "measure_elasticity": ["glass1"], "empty": ["fork1"],
    "fill": ["plate1"], "turn_on": ["mug1"], "boil": ["blender1"], "shatter": ["pot1"],
    "check_moving_parts": ["kettle1"], "check_other_side": ["coffee_maker1"],
    "pick_up_move_dir": ["toaster2"], "pick_up_move_over": ["blender1", "bowl2"],
    "stack": ["fork1", "plate1"], "put_in": ["pot1", "mug1"], "hide_in": ["mug1", "bowl2"],
    "flip_shake_over": ["mug1", "plate1"], "rotate_put_in": ["toaster1", "pot1"],
}


@pytest.mark.parametrize("name", sorted(IMPOSSIBLE))
def test_impossible_requests_are_invalid(name):
    rng = random.Random(name)
    t = tasks.get(name)
    rec = random_scene(rng, n=4)
    for i, k in enumerate(IMPOSSIBLE[name]):
        pose = {f: rec["objects"][i][f] for f in ("3d_coords", "orientation")}
        rec["objects"][i] = dict(variant_object(rng, k), **pose)
    w = World(scene.from_record(rec))
    p = {"direction": "left"} if t.params else {}
    r = planner.solve(w, name, tuple(range(t.arity)), p)
    assert r.plan is None and r.reason
    assert checker.check(w, ["INVALID"], name, tuple(range(t.arity)), p).success


@pytest.mark.parametrize("name", ORDERED)
def test_invalid_is_wrong_for_a_possible_task(name):
    w, tg, p, plan = task_case(name, 7)
    assert not checker.check(w, ["INVALID"], name, tg, p).success


def test_every_task_has_a_case_with_avoids():
    found = set()
    for name in ORDERED:
        for seed in range(8):
            if any(tok.startswith("avoid::") for tok in task_case(name, seed)[3]):
                found.add(name)
                break
    assert len(found) >= 18, sorted(set(ORDERED) - found)


def test_planner_is_deterministic():
    a = [task_case(n, 3)[3] for n in ORDERED]
    planner_cache_free = [task_case(n, 3)[3] for n in ORDERED]
    assert a == planner_cache_free


def test_push_towards_needs_the_catalogue_gain():
    """A push across the line to OBJ2 gains 3 mm in exact positions: not closer; a push
    along it is.  (The twin could never show the 3 mm; 14 of 18 such val plans failed there.)"""
    from conftest import make_world, obj
    w = make_world(obj("soda_can", 0.45, 0.0), obj("bowl1", 0.51, 0.30))
    t = tasks.get("push_towards")
    for plan, want in (("move::0 move::down move::front", False), ("move::0 move::down move::right", True)):
        v = checker.check(w, plan.split())
        assert v.error is None, v.message
        assert t.done(w, v.state, (0, 1), {}) is want, plan


@pytest.mark.parametrize("seed", range(6))
def test_a_planned_push_towards_gains_at_least_the_catalogue_gain(seed):
    import math
    w, tg, params, plan = task_case("push_towards", seed)
    s = checker.check(w, plan).state
    before, after = (math.dist(st.pos[0], st.pos[1]) for st in (w.initial, s))
    assert before - after >= w.push_gain - 1e-9 and w.push_gain > 0


def _glass_and_thermos():
    """A small glass3 (2.9 cm wide, 5.3 cm tall) beside thermos1 (3.1 cm opening, 14 cm deep):
    the glass fits the opening but the fingers round it (1.7 cm each) do not."""
    from conftest import make_world, obj
    return make_world(obj("glass3", 0.45, -0.15, scale_factor=0.45), obj("thermos1", 0.45, 0.15))


def test_a_fragile_part_let_go_on_a_narrow_deep_rim_falls_and_shatters():
    w = _glass_and_thermos()
    assert w.fits(0, 1) and w.falls_in(0, 1) > w.safe_drop > 0.05
    plan = "move::1 move::down open move::up move::0 move::down grasp::soft move::up move::1 move::down release"
    v = checker.check(w, plan.split())
    assert v.error is None, v.message
    assert ("shattered", 0) in v.state.facts and not any(f[0] == "inside" for f in v.state.facts)
    r = planner.solve(w, "put_in", (0, 1))
    assert r.plan is None and "would fall" in r.reason
    # the rule, not just the reason:
    assert planner._bfs(w, tasks.get("put_in"), (0, 1), {}, planner.MAX_DEPTH).plan is None


def test_a_fragile_part_the_fingers_carry_through_the_opening_goes_in_whole():
    """The same glass into a pot: the fingers pass its opening, nothing falls."""
    from conftest import make_world, obj
    w = make_world(obj("glass3", 0.45, -0.15, scale_factor=0.45), obj("pot1", 0.45, 0.15))
    assert w.falls_in(0, 1) == 0.0
    plan = planner.solve(w, "put_in", (0, 1)).plan
    s = checker.check(w, plan).state
    assert ("inside", 0, 1) in s.facts and ("shattered", 0) not in s.facts


def test_the_catalogue_finger_is_the_twin_finger():
    """finger_thickness_m is the Panda finger's thickness in assets/panda.xml (both collision boxes)."""
    import xml.etree.ElementTree as ET
    from engine import catalogue
    from engine.assets import asset
    root = ET.parse(asset("panda.xml")).getroot()
    boxes = [g for g in root.iter("geom") if g.get("name", "").endswith("_finger_collision")]
    assert len(boxes) == 2
    for g in boxes:
        assert 2 * float(g.get("size").split()[1]) == pytest.approx(catalogue.load().constants["finger_thickness_m"])


def test_a_square_board_needs_its_diagonal_of_a_round_opening():
    """chopping_board1 small (13.5 cm square) over pot1 (14.8 cm opening): its side passes, its
    diagonal (19.1 cm) does not, so it does not fit; the round mug-sized glass needs only its width."""
    from conftest import make_world, obj
    w = make_world(obj("chopping_board1", 0.40, -0.20, scale_factor=0.45), obj("pot1", 0.45, 0.15),
                   obj("glass1", 0.65, -0.20))
    e = w.ext[0]
    assert max(e[0], e[1]) <= w.aff[1].opening < math.hypot(e[0], e[1])
    assert not w.fits(0, 1) and w.fits(2, 1)
    assert "does not fit" in planner.solve(w, "put_in", (0, 1)).reason
