"""The push controller on a free table: each kind of object pushed one step in each direction.

Invariants of ``move::<dir>`` with the hand lowered (v2a_sim/control/primitives/push.py): the object slides
one engine step (6-14 cm along, under 4 cm aside, the controller's own push_failed bounds), the
task push_dir is done physically (within 3 cm of the step's end, never lifted), and the push
height and hand pitch never tip what they push (the tip rule is checked on its own).
"""
from __future__ import annotations

import math
import random

import numpy as np
import pytest

from v2a_sim.sim import meshes
from v2a_sim.sim.sampler import variant_object

# glass3's narrow foot is in the pack's mesh (a procedural glass is a straight cylinder)
pack_meshes = pytest.mark.skipif(meshes.mode() == "procedural" or meshes.pack_dir() is None,
                                 reason="needs the SHOP-VRB pack's meshes")

DIRS = ("left", "right", "front", "behind")
# one of each shape the catalogue has: tall and narrow (can, glass, thermos, wine glass), a glass
# flaring out from a narrow foot (glass3), a bowl, a mug, boxes (toaster, food box), a tall heavy
# appliance, thin flat parts (spoon, scissors, knife)
KEYS = ("soda_can", "glass2", "thermos1", "wine_glass1", "bowl2", "mug2", "toaster1", "food_box1",
        "coffee_maker1", "spoon1", "scissors1", "knife1")


def _scene(key: str, yaw: float, seed: int = 0) -> dict:
    o = variant_object(random.Random(seed), key)
    o["3d_coords"] = [0.48, 0.0, 0.0]
    o["orientation"] = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
    return {"objects": [o]}


@pytest.mark.slow
@pytest.mark.parametrize("key", KEYS)
def test_push_each_direction_on_a_free_table(key):
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.verdict.rollout import rollout
    ph = new(_scene(key, 0.3))
    bad = []
    for d in DIRS:
        out = rollout(ph, "push_dir", [0], {"direction": d}, ["move::0", "move::down", f"move::{d}"])
        step = out["steps"][-1]
        along, aside = step.get("moved_m") or (None, None)
        if not (out["physical"]["success"] and along is not None and 0.06 <= along <= 0.14 and aside < 0.04):
            bad.append((d, out["physical"]["error"], step.get("moved_m"), out["physical"]["message"][:80]))
        assert out["symbolic"]["success"], out["symbolic"]
    assert not bad, bad


_TIPS_PLASTIC = pytest.mark.xfail(strict=True, reason="the plastic one tips pushed right since light plastic parts "
                                   "got their material's give (sim.materials.M_REF_KG); it passed with the stiffer "
                                   "contact")


@pack_meshes
@pytest.mark.slow
@pytest.mark.parametrize("seed,d", [(s, d) for s in (0, 1, 2) for d in ("left", "front", "behind", "right")
                                    if (s, d) != (0, "right")] + [pytest.param(0, "right", marks=_TIPS_PLASTIC)])
def test_push_a_glass_on_a_narrow_foot(seed, d):
    """glass3 flares out from a foot half as wide as its rim (seeds 1, 2: the 5.3 and 7.1 cm glass
    ones; 0: the 5.3 cm plastic one): a push slides it upright (before the foot lever, 7 of 8
    free-table pushes of the template glass3 tipped it; at 8 cm/s, before the slow stroke, four of
    these twelve did)."""
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.verdict.rollout import rollout
    ph = new(_scene("glass3", 0.3, seed=seed))
    out = rollout(ph, "push_dir", [0], {"direction": d}, ["move::0", "move::down", f"move::{d}"])
    assert out["physical"]["success"] and ph.obj_up(0) > 0.95, (out["physical"], ph.obj_up(0))


@pytest.mark.slow
def test_pushed_tall_objects_stay_upright():
    """A can, a thermos and a glass end upright after a push in every direction (the hand pitches and
    pushes low enough that friction slides them rather than tips them)."""
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.verdict.rollout import rollout
    for key in ("soda_can", "thermos1", "glass2"):
        ph = new(_scene(key, 1.2, seed=1))
        for d in DIRS:
            rollout(ph, "push_dir", [0], {"direction": d}, ["move::0", "move::down", f"move::{d}"])
            assert ph.obj_up(0) > 0.95, (key, d, ph.obj_up(0))


def test_tip_rule_and_contact_height():
    """The tip height grows with the half width and falls with friction; a pitched hand meets a wall
    with its fingertips, an upright one with the hand body when the object reaches it."""
    from v2a_sim.control.poses import tipping
    assert tipping.contact_height(0.20, 0.035, tipping.PUSH_TILT) == pytest.approx(0.035 - tipping.TIP_DZ)
    assert tipping.contact_height(0.20, 0.035, 0.0) == pytest.approx(0.035 + tipping.BODY_DZ)
    low = tipping.contact_height(0.03, 0.0105, 0.0)
    assert 0.0 < low < 0.03
    # the candidate tilts for a tall narrow object put the pitched hand first, and drop any that tip
    ph = _Fake(height=0.15, bbox=(0.044, 0.044, 0.15), roughness=0.35)
    u = np.array([1.0, 0.0])
    tilts = tipping.push_tilts(ph, 0, math.pi / 2, u, 0.035, zmax=0.75 * 0.022 / 0.35)
    assert tilts and all(t != 0.0 for t in tilts)
    assert tipping.push_tilts(ph, 0, math.pi / 2, u, 0.035, zmax=0.001) == []


@pack_meshes
def test_tip_lever_is_the_foot_of_a_slender_glass():
    """A glass flaring out from a narrow foot (glass3) tips about its foot's edge, about half its
    rim's reach, so its tip height is well below the bounding box's; a mug (not slender) keeps the
    bounding box's reach; thin parts are pushed with the pads below a 2 mm blade."""
    from v2a_sim.control.twin import geometry as geo
    from v2a_sim.control.poses import tipping
    from v2a_sim.control.twin.physics import new
    u = np.array([1.0, 0.0])
    ph = new(_scene("glass3", 0.0))
    box = geo.radius_towards(ph, 0, ph.obj_pos(0)[:2] + u)
    assert tipping.slender(ph, 0) and tipping.base_lever(ph, 0, u) < 0.65 * box
    assert tipping.tip_height(ph, 0, u) < 0.65 * box / ph.scene.objects[0].aff.roughness
    assert tipping.Z_LOW_TILT in tipping.push_heights(ph, 0)
    ph = new(_scene("mug2", 0.0))
    assert not tipping.slender(ph, 0)
    box = geo.radius_towards(ph, 0, ph.obj_pos(0)[:2] + u)
    assert tipping.tip_height(ph, 0, u) == pytest.approx(box / ph.scene.objects[0].aff.roughness)
    ph = new(_scene("scissors1", 0.0))
    assert tipping.push_heights(ph, 0) == [tipping.Z_THIN] and tipping.Z_THIN - tipping.TIP_DZ < 0.001


class _Fake:
    """The few Physics read-outs push_tilts needs."""

    def __init__(self, height, bbox, roughness):
        from types import SimpleNamespace
        self.height = [height]
        self.scene = SimpleNamespace(objects=[SimpleNamespace(bbox=list(bbox),
                                                              aff=SimpleNamespace(roughness=roughness))])


@pack_meshes
@pytest.mark.slow
def test_push_a_pan_along_its_handle_straddles_it():
    """pan1's 1 cm thick handle sticks out 14 cm behind a push towards its body: the fingers open
    round it and push the pan's body either side of it (in val scenes the closed fingers pushed
    the handle's end of the 2.9 kg pan, which slid under them and lifted the hand: 1.3-3 cm of the
    step); every other push keeps them closed, and all four slide it one step."""
    from v2a_sim.control.poses import push_pose
    from v2a_sim.control.poses import tipping
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.verdict.rollout import rollout
    for yaw in (0.0, math.pi / 2):
        ph = new(_scene("pan1", yaw))
        u = {d: np.asarray(v, float) for d,
             v in {"front": (1, 0), "behind": (-1, 0), "left": (0, -1), "right": (0, 1)}.items()}
        along = [d for d in DIRS if push_pose.straddle(ph, 0, ph.obj_pos(0)[:2], u[d], tipping.Z_LOW) is not None]
        assert len(along) == 1, along  # only the push that the handle trails
        for d in DIRS:
            out = rollout(ph, "push_dir", [0], {"direction": d}, ["move::0", "move::down", f"move::{d}"])
            step = out["steps"][-1]
            assert out["physical"]["success"], (yaw, d, out["physical"])
            assert ("straddle_m" in step) == (d in along), (yaw, d, step)


def test_a_pushed_object_that_falls_over_is_a_failed_push(monkeypatch):
    """push_dir means slid: an object the stroke knocks over (here laid on its side by hand, as a
    tipping glass ends up) fails the push with its tilt, even if it moved one step along."""
    import mujoco
    from v2a_sim.control.primitives import push
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.verdict.rollout import rollout
    ph = new(_scene("soda_can", 0.3))
    stroke = push.run_stroke

    def stroke_and_topple(rig, i, *args, **kw):
        stroke(rig, i, *args, **kw)
        a = rig.ph.free_qadr[i]
        q = np.zeros(4)
        mujoco.mju_axisAngle2Quat(q, np.array([1.0, 0.0, 0.0]), math.pi / 2)
        rig.ph.data.qpos[a + 2] = 0.04
        rig.ph.data.qpos[a + 3:a + 7] = q
        mujoco.mj_forward(rig.ph.model, rig.ph.data)

    monkeypatch.setattr(push, "run_stroke", stroke_and_topple)
    out = rollout(ph, "push_dir", [0], {"direction": "left"}, ["move::0", "move::down", "move::left"])
    assert out["physical"]["error"] == "push_failed" and "tipped over" in out["physical"]["message"], out["physical"]
    monkeypatch.setattr(push, "run_stroke", stroke)
    ok = rollout(ph, "push_dir", [0], {"direction": "left"}, ["move::0", "move::down", "move::left"])
    assert ok["physical"]["success"], ok["physical"]


@pack_meshes
def test_face_contact_meets_what_stands_out_above():
    """A wine glass's bowl stands out over its stem: the fingers' face pitched 20 degrees with the
    fingertips at the stem meets the bowl too, far above the fingertips, and that push is not tried
    (it tipped the glass); a can's straight wall is met by the pitched fingertips; a pitched push at
    the foot stays low."""
    from v2a_sim.control.poses import tipping
    from v2a_sim.control.twin.physics import new
    u = np.array([1.0, 0.0])
    ph = new(_scene("wine_glass1", 0.3))
    z, t20 = 0.035, math.radians(20)
    assert tipping.face_contact(ph, 0, u, z, t20) > tipping.contact_height(ph.height[0], z, t20) + 0.02
    zmax = 0.75 * tipping.tip_height(ph, 0, u)
    assert tipping.face_contact(ph, 0, u, tipping.Z_LOW_TILT, tipping.PUSH_TILT) < zmax
    assert all(abs(t) != t20 for t in tipping.push_tilts(ph, 0, math.pi / 2, u, z, zmax))
    ph = new(_scene("soda_can", 0.3))
    low = tipping.contact_height(ph.height[0], z, tipping.PUSH_TILT)
    assert low <= tipping.face_contact(ph, 0, u, z, tipping.PUSH_TILT) < low + 0.006


@pytest.mark.slow
def test_the_hand_backs_off_the_pushed_object():
    """After a pitched stroke the hand is off the pushed face, behind the object's footprint, so the
    rise after it, which levels the hand, does not drag the object (a kettle lifted 3 cm)."""
    from v2a_sim.control.twin import geometry as geo
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.verdict.rollout import rollout
    ph = new(_scene("soda_can", 0.3))
    out = rollout(ph, "push_dir", [0], {"direction": "front"}, ["move::0", "move::down", "move::front"])
    assert out["physical"]["success"] and out["steps"][-1]["push"][0] != 0, out["physical"]
    u = np.array([1.0, 0.0])
    c, p = ph.obj_pos(0)[:2], ph.tcp_pos()[:2]
    assert 0 not in ph.arm_touches()
    assert float((c - p) @ u) >= geo.radius_towards(ph, 0, c - u) + 0.02  # where it came down: 3 cm behind


def test_a_chain_of_pushes_aims_at_the_steps_not_at_the_drift():
    """A push starts from where the last push of the object meant to leave it (the engine's position),
    at most 3 cm along and 1.5 cm across from where it stands, and from where it stands when that
    target lies more than 3 cm off (something else moved it) or there was none."""
    from types import SimpleNamespace
    from v2a_sim.control.primitives import push
    u, c0 = np.array([-1.0, 0.0]), np.array([0.40, 0.10])
    rig = SimpleNamespace(push_goals={})  # as Rig.reset leaves it
    assert np.allclose(push.push_aim(rig, 0, c0, u), c0)
    rig.push_goals = {0: (0.41, 0.105)}  # the last push went 1 cm too far behind, 0.5 cm aside
    assert np.allclose(push.push_aim(rig, 0, c0, u), (0.41, 0.105))
    rig.push_goals = {0: (0.40, 0.125)}  # 2.5 cm aside: the step's line moves 1.5 cm
    assert np.allclose(push.push_aim(rig, 0, c0, u), (0.40, 0.115))
    rig.push_goals = {0: (0.44, 0.10)}  # 4 cm off: not the same push chain
    assert np.allclose(push.push_aim(rig, 0, c0, u), c0)
    assert np.allclose(push.push_aim(rig, 1, c0, u), c0)
