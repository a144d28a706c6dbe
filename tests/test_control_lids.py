"""Physical open / close (v2a_sim/control/primitives/lids.py) on the twin's hinged lids.

Every lidded catalogue instance is opened and closed again by the arm, on both
mesh sources where the pack is present and with the container's hinge towards
and away from the robot; the engine's preconditions are mirrored; a rollout is
deterministic.
"""
from __future__ import annotations

import math
import random

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from engine import catalogue
from v2a_sim.control.poses import lid as lid_pose
from v2a_sim.control.twin.physics import new
from v2a_sim.control.verdict.rollout import physical
from v2a_sim.dataset.scenes import make_object
from v2a_sim.sim import meshes, objects

CAT = catalogue.load()
LIDDED = [(k, v) for k, inst in CAT.instances.items() if CAT.categories[inst["category"]]["lid"]
          for v in range(len(inst["variants"]))]
MODES = ["procedural"] + (["pack"] if meshes.pack_dir() is not None else [])
CYCLE = "move::0 move::down open move::up move::0 move::down close"
# The pack saucepan (pot2) tips over on its own at rest in the twin (up axis 0.89 after 0.4 s with the
# arm at home, before any lid motion), so nothing it does is a test of the lid.
TIPS_AT_REST = {("pot2", "pack")}


def scene(key, vi=0, x=0.5, y=0.0, yaw=0.0, extra=()):
    rng = random.Random(0)
    objs = [make_object(CAT, key, CAT.instances[key]["variants"][vi], rng, x, y, yaw)]
    objs += [make_object(CAT, k, CAT.instances[k]["variants"][v], rng, ox, oy, 0.0) for k, v, ox, oy in extra]
    return {"objects": objs}


def _cases():
    for key, vi in LIDDED:
        for mode in MODES:
            marks = [pytest.mark.xfail(strict=True, reason="the pack pot2 tips over at rest")] \
                if (key, mode) in TIPS_AT_REST else []
            for yaw in (0.0, math.pi):  # hinge towards the robot, and away from it
                yield pytest.param(key, vi, mode, yaw, marks=marks, id=f"{key}-{vi}-{mode}-{yaw:.1f}")


@pytest.mark.slow
@pytest.mark.parametrize("key,vi,mode,yaw", list(_cases()))
def test_open_then_close_turns_the_lid(key, vi, mode, yaw):
    ph = new(scene(key, vi, yaw=yaw + 0.3), mode)
    physical(ph, "move::0 move::down", "open", [0], {})
    before = ph.obj_pos(0)[:2]  # where move::down left it (a narrow one is straddled and may shift)
    v, steps, rig = physical(ph, "move::0 move::down open", "open", [0], {})  # same start: deterministic
    assert v.success, (v, steps[-1])
    assert ph.lid_angle(0) > lid_pose.OPEN_RAD
    assert np.linalg.norm(ph.obj_pos(0)[:2] - before) < 0.025  # opening did not drag it away (measured <= 2.2 cm)
    v, steps, rig = physical(ph, CYCLE, "open", [0], {})  # the same from the start, then closed again
    assert v.error is None, (v, steps[-1])
    assert ph.lid_angle(0) < lid_pose.CLOSED_RAD


def test_preconditions_mirror_the_engine():
    ph = new(scene("pot1", extra=[("mug1", 1, 0.5, 0.25)]), "procedural")
    assert physical(ph, "move::0 open", "open", [0], {})[0].error == "arm_up"
    assert physical(ph, "move::1 move::down open", "open", [1], {})[0].error == "no_lid"
    assert physical(ph, "move::0 move::down close", "open", [0], {})[0].error == "already_closed"
    v, steps, _ = physical(ph, "move::0 move::down open open", "open", [0], {})
    assert v.error == "already_open" and v.step == 3
    v, _, _ = physical(ph, "move::1 move::down grasp::soft move::up move::0 move::down open", "open", [0], {})
    assert v.error == "gripper_full"


def test_open_rollout_is_deterministic():
    rec = scene("kettle1", yaw=0.4)
    a, b = new(rec, "procedural"), new(rec, "procedural")
    physical(a, "move::0 move::down open", "open", [0], {})
    physical(b, "move::0 move::down open", "open", [0], {})
    assert np.max(np.abs(a.snapshot() - b.snapshot())) < 1e-9
    physical(a, "move::0 move::down open", "open", [0], {})  # the same twin again, after a reset
    assert np.max(np.abs(a.snapshot() - b.snapshot())) < 1e-9


def test_lid_parts_touch_only_the_arm_and_stop_past_vertical():
    ph = new(scene("pot1"), "procedural")
    m = ph.model
    for tag in ("l", "r"):
        g = m.geom(f"obj0_lid_lever_{tag}_collision")
        assert (int(g.contype[0]), int(g.conaffinity[0])) == (0, 2)  # meets the arm's contype 2 only
    hinge = m.joint("obj0_lid_hinge")
    assert hinge.range[1] == pytest.approx(objects.LID_OPEN_RAD) and math.pi / 2 < hinge.range[1] < 2.1
    assert hinge.damping[0] > 0



def _obj(key, size, material, x, y, qw, qz):
    """A scene record as the medium dataset has it (its exact yaw quaternion)."""
    variant = next(v for v in CAT.instances[key]["variants"] if v["size"] == size and v["material"] == material)
    o = make_object(CAT, key, variant, random.Random(0), x, y, 2.0 * math.atan2(qz, qw))
    o["orientation"] = [qw, 0.0, 0.0, qz]
    return o


# Layouts of medium test instructions whose ground-truth `open` touched a neighbour: the lever end
# nearer the robot is blocked, so the far one is pressed, where the wrist (8.8 cm off the flange axis
# towards the robot) met the 20 cm pot lid rising past 1.3 rad (it stalled; the pot turned under the
# rod and the hand swept into the blender), and the 20 cm hand along the food box met the pot's lever.
BLOCKED_NEAR_END = {
    "pot1-far-end": ([("pot1", "medium-sized", "metal", 0.4383, 0.1463, -0.353336, 0.935496),
                      ("pot1", "large", "metal", 0.4918, -0.0552, -0.53936, 0.842075),
                      ("blender1", "large", "plastic", 0.5752, -0.2315, -0.866888, 0.498502)],
                     "move::1 avoid::0 avoid::2 move::down open"),
    "food_box1-beside-pot": ([("soda_can", "medium-sized", "metal", 0.5249, -0.2643, -0.508322, 0.861167),
                              ("food_box1", "medium-sized", "plastic", 0.6132, 0.2008, 0.961233, 0.275736),
                              ("pot1", "medium-sized", "metal", 0.4628, 0.0531, -0.47044, 0.882432),
                              ("toaster1", "large", "metal", 0.4174, -0.1403, -0.476626, 0.879106)],
                             "move::1 move::down open"),
    # the lever end near the robot out of reach; at the far one the 20 cm hand along the pot met the
    # toaster's top edge 10 cm behind the rod: pitched 0.15 rad along its fingers that end rises over it
    "pot1-beside-toaster": ([("glass3", "small", "plastic", 0.5736, -0.1749, -0.998877, 0.047377),
                             ("pot1", "medium-sized", "metal", 0.3249, -0.0366, -0.762142, 0.64741),
                             ("mug1", "medium-sized", "ceramic", 0.3205, -0.3165, -0.005792, 0.999983),
                             ("pot1", "large", "metal", 0.544, 0.0316, 0.663288, 0.748364),
                             ("toaster1", "large", "metal", 0.331, 0.225, -0.686886, 0.726765),
                             ("wine_glass1", "medium-sized", "glass", 0.5354, 0.3236, -0.601953, 0.798532)],
                            "move::1 move::down open"),
}


# With procedural meshes the pitched pose that checks clear of the toaster met its top edge (the hand's
# underside at the box's 11.2 cm top) while pressing the lever to 1.78 rad; since the lid's stop is at
# 1.70 rad (pressed to 1.66) the shorter arc passes (an xfail that now passes: none is known).
PROCEDURAL_TOUCHES: set = set()


def _blocked_cases():
    for name in sorted(BLOCKED_NEAR_END):
        for mode in MODES:
            marks = [pytest.mark.xfail(strict=True, reason="the procedural toaster's top edge is met")] \
                if mode == "procedural" and name in PROCEDURAL_TOUCHES else []
            yield pytest.param(name, mode, marks=marks, id=f"{name}-{mode}")


@pytest.mark.slow
@pytest.mark.parametrize("name,mode", list(_blocked_cases()))
def test_open_with_the_near_lever_end_blocked(name, mode):
    """The press arc is checked with the lid turning (the arm must stay off it, not only off the other
    objects), and the hand may lean about its fingers (the wrist beside the lid) or pitch along them."""
    objs, plan = BLOCKED_NEAR_END[name]
    ph = new({"objects": [_obj(*o) for o in objs]}, mode)
    v, steps, _ = physical(ph, plan, "open", [1], {})
    assert v.success, (v, steps[-1])
    assert ph.lid_angle(1) > lid_pose.OPEN_RAD


def _lid_contacts(ph, d, lid) -> int:
    """Contacts between an arm geom and a geom of the lid body ``lid`` in ``d``."""
    mujoco.mj_fwdPosition(ph.model, d)
    gb, arm = ph.model.geom_bodyid, ph.arm_geom
    return sum(1 for a, b in d.contact.geom[:d.ncon].tolist() if (gb[a] == lid and arm[b]) or (gb[b] == lid and arm[a]))


def test_open_lid_margin_counts_a_near_miss():
    """Within open_lid_margin an arm geom 5 mm off a standing lid counts as a contact, outside it not
    (MuJoCo prunes geom pairs by the bodies' margins first: raising the geoms' alone counted nothing)."""
    ph = new(scene("kettle1"), "procedural")
    m = ph.model
    ph.data.qpos[ph.lid_qadr[0]] = objects.LID_OPEN_RAD
    mujoco.mj_forward(m, ph.data)
    lid = m.jnt_bodyid[m.joint(ph.twin.objects[0].lid_hinge).id]
    pad, plate = m.geom("left_pad").id, m.geom(f"{ph.twin.objects[0].body}_lid_collision").id
    d = mujoco.MjData(m)
    d.qpos[:] = ph.data.qpos
    mujoco.mj_fwdPosition(m, d)
    ft = np.zeros(6)
    dist = mujoco.mj_geomDistance(m, d, pad, plate, 2.0, ft)
    u = (ft[:3] - ft[3:]) / np.linalg.norm(ft[:3] - ft[3:])  # from the lid towards the pad (fromto: pad, lid)
    d.qpos[ph.free_qadr[0]:ph.free_qadr[0] + 3] += u * (dist - 0.005)  # the kettle 5 mm off the pad
    mujoco.mj_fwdPosition(m, d)
    assert mujoco.mj_geomDistance(m, d, pad, plate, 2.0, ft) == pytest.approx(0.005, abs=1e-4)
    margins = m.geom_margin.copy(), m.body_margin.copy()
    assert _lid_contacts(ph, d, lid) == 0
    with lid_pose.open_lid_margin(ph, 0.008):
        assert _lid_contacts(ph, d, lid) > 0
    with lid_pose.open_lid_margin(ph, 0.003):
        assert _lid_contacts(ph, d, lid) == 0
    assert _lid_contacts(ph, d, lid) == 0
    assert np.array_equal(m.geom_margin, margins[0]) and np.array_equal(m.body_margin, margins[1])


@pytest.mark.slow
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("x,y,yaw", [(0.421, 0.209, 5.66), (0.45, -0.15, 0.6), (0.5, 0.0, 1.0)])
def test_fill_after_open_keeps_off_the_standing_lid(mode, x, y, yaw):
    """fill comes down over the cavity along a way that keeps the hand off the object's own open lid: the
    lid stays on its stop, the kettle upright and filled (coming straight down at the hand's yaw pushed the
    lid at the first two placements and tipped the kettle over)."""
    ph = new(scene("kettle1", 0, x, y, yaw), mode)
    v, steps, _ = physical(ph, "move::0 move::down open fill", "fill", [0], {})
    assert v.success, (v, steps[-1])
    assert ph.lid_angle(0) > objects.LID_OPEN_RAD - 0.05 and ph.obj_up(0) > 0.99 and ph.liquid_mass(0) > 0


@pytest.mark.parametrize("angle", [1.45, 1.2])
def test_close_finishes_a_lid_already_falling_shut(monkeypatch, angle):
    """A lid knocked off its stop past the vertical (a part lowered in rocked the pot) falls shut while
    close's hand comes round: close waits for it, never pushes the shut lid's tab the opening way
    (which ran past the 6 s limit), and ends with it closed."""
    from v2a_sim.control import registry
    close = registry.CONTROLLERS["close"]

    def knocked(rig, arg=None):
        ph = rig.ph
        ph.data.qpos[ph.lid_qadr[0]] = angle
        mujoco.mj_forward(ph.model, ph.data)
        return close(rig, arg)
    monkeypatch.setitem(registry.CONTROLLERS, "close", knocked)
    ph = new(scene("pot1", yaw=0.3), "procedural")
    v, steps, _ = physical(ph, CYCLE, "open", [0], {})
    assert v.error is None, (v, steps[-1])
    assert ph.lid_angle(0) < lid_pose.CLOSED_RAD
    assert steps[-1]["sim_s"] < 4.0


def _yaw(w, z):
    return 2.0 * math.atan2(z, w)


def test_open_with_the_far_lever_in_a_neighbour_and_the_near_one_by_the_base():
    """A pot whose far lever stands in the wine glass beside it (the levers meet only the arm) and whose
    near lever is 23 cm from the robot base: only the hand turned 60 degrees over the near lever tip
    and pitched along its fingers presses it clear of the glass, in reach, off the rising lid."""
    rec = scene("pot1", 1, 0.354, -0.0417, _yaw(0.849019, 0.528362), extra=[("wine_glass1", 0, 0.4081, -0.1514)])
    v, steps, _ = physical(new(rec, "procedural"), "move::0 avoid::1 move::down open", "open", [0], {})
    assert v.success, (v, steps[-1])


def test_open_rises_off_a_lever_by_the_base_where_straight_up_is_out_of_reach():
    """Pitched over a food box's lever 24 cm from the robot base, the hand cannot rise straight up (a
    waypoint 12 mm out of reach): it first moves across, a way checked clear of the standing lid."""
    rec = scene("food_box1", 0, 0.3337, 0.0853, _yaw(-0.831757, 0.55514))
    toaster = CAT.instances["toaster1"]["variants"][0]  # its neighbour turns move::down's yaw to -0.52
    rec["objects"].append(make_object(CAT, "toaster1", toaster, random.Random(0), 0.4925, 0.1643, 1.885))
    v, steps, _ = physical(new(rec, "procedural"), "move::0 move::down open", "open", [0], {})
    assert v.success, (v, steps[-1])
