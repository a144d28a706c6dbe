"""Grasps and appliance parts that the twin's geometry allows: exposed buttons, side handles, yaw."""
from __future__ import annotations

import math
import random

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from v2a_sim.control.twin.physics import new
from v2a_sim.control.verdict.rollout import rollout
from v2a_sim.sim import meshes, objects, surface
from v2a_sim.sim.sampler import variant_object

SCALE = {"large": 0.6, "small": 0.45}
needs_pack = pytest.mark.skipif(meshes.pack_dir() is None or meshes.mode() == "procedural",
                                reason="needs the SHOP-VRB pack's meshes")


def scene(*placed, seed: int = 0) -> dict:
    """A scene record of (instance, x, y, yaw[, scale label]) objects."""
    rng = random.Random(seed)
    objs = []
    for inst, x, y, yaw, *scale in placed:
        for _ in range(100):
            o = variant_object(rng, inst)
            if not scale or abs(o["scale_factor"] - SCALE[scale[0]]) < 1e-9:
                break
        o["3d_coords"] = [x, y, 0.0]
        o["orientation"] = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
        objs.append(o)
    return {"objects": objs}


@needs_pack
def test_stand_mixer_button_is_on_its_top_surface():
    """The pack's blender1 is a stand mixer: its column stands under the motor head, so the
    button goes onto the top surface, where nothing stands above it."""
    rec = scene(("blender1", 0.45, 0.0, 0.0))
    ph = new(rec)
    o = ph.scene.objects[0]
    ms = meshes.for_object(o)
    spot = surface.button_pos(o, ms)
    assert spot != [0.0, 0.38 * o.bbox[1], 0.3 * o.bbox[2]]
    ring = [(spot[0] + 0.02 * math.cos(a), spot[1] + 0.02 * math.sin(a)) for a in np.linspace(0, 6, 8)]
    assert surface.top_heights(ms.hulls, [spot[:2], *ring]).max() <= spot[2] + 0.005


@needs_pack
def test_turn_on_the_pack_blender_from_above():
    r = rollout(scene(("blender1", 0.45, 0.05, 0.3)), "turn_on", [0], {}, "move::0 move::down press_button")
    assert r["physical"]["success"], r["physical"]


@pytest.mark.parametrize("key", ("blender1", "blender2"))
@pytest.mark.parametrize("yaw", (0.0, 1.6, 3.2, 4.8))
def test_turn_on_a_procedural_blender(key, yaw, monkeypatch):
    """The procedural blender's jar stands at its base's -y end, the button at the other: the
    fingertip reaches the button beside the jar (centred, the jar stood 2.1 cm from the button and
    every press met it), and the cavity, liquid and rattle follow the jar."""
    monkeypatch.setenv("V2A_MESHES", "procedural")
    from v2a_sim.control.twin import geometry as geo
    rec = scene((key, 0.45, 0.0, yaw))
    ph = new(rec)
    o = ph.scene.objects[0]
    c = geo.cavity(ph, 0)[0]
    assert float(np.hypot(*(c - ph.obj_pos(0)[:2]))) > 0.02  # off centre, towards -y
    r = rollout(ph, "turn_on", [0], {}, "move::0 move::down press_button")
    assert r["physical"]["success"], r["physical"]
    assert surface.button_pos(o)[1] - objects.cavity_offset(o)[1] > 0.05


def test_top_heights_of_a_box():
    from v2a_sim.sim import procedural
    v, f = procedural.box(-0.05, 0.05, -0.02, 0.02, 0.0, 0.1)
    hz = surface.top_heights([meshes.Part(v, f)], [(0, 0), (0.049, 0.019), (0.06, 0), (0, 0.03)])
    assert np.allclose(hz, [0.1, 0.1, -1, -1])


def _plan(rec, task, targets, params=None):
    from engine import planner
    from engine.scene import from_record
    from engine.world import World
    r = planner.solve(World(from_record(rec)), task, targets, params or {})
    assert r.plan, r.reason
    return r.plan


def run_plan(rec, task, targets, params=None, plan=None):
    plan = plan or _plan(rec, task, targets, params)
    r = rollout(rec, task, targets, params or {}, plan)
    assert r["symbolic"]["success"], r["symbolic"]
    return r


def test_roughness_slide_follows_a_plate_and_reads_its_friction():
    """The slide is force-guided: on a plate's dish it keeps contact; the ratio is the material's mu."""
    rec = scene(("plate1", 0.5, 0.0, 0.0))
    r = run_plan(rec, "measure_roughness", [0])
    assert r["physical"]["success"], r["physical"]
    got = [s["roughness"] for s in r["steps"] if "roughness" in s]
    assert got and abs(got[0] - new(rec).scene.objects[0].aff.roughness) < 0.05


def test_pushing_a_tall_glass_slides_it_upright():
    """A glass taller than the hand's clearance is pushed with the hand pitched, fingertips forward,
    so the hand body does not shove its upper part over."""
    r = run_plan(scene(("glass2", 0.42, 0.1, 0.0)), "push_dir", [0], {"direction": "front"})
    assert r["physical"]["success"], r["physical"]


MODES = ["procedural"] + (["pack"] if meshes.pack_dir() is not None else [])


@pytest.mark.parametrize("mode", MODES)
def test_a_rim_held_bowl_is_stacked_centred_on_a_smaller_one(mode, monkeypatch):
    monkeypatch.setenv("V2A_MESHES", mode)
    rec = scene(("bowl2", 0.45, 0.15, 0.0, "large"), ("bowl2", 0.45, -0.15, 0.0, "small"))
    r = run_plan(rec, "stack", [0, 1])
    assert r["physical"]["success"], r["physical"]


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("inst", ["bowl1", "bowl2", "bowl3"])
def test_every_bowl_is_lifted_by_its_rim_unbroken(inst, mode, monkeypatch):
    """The rim grip's depth suits both mesh sources: deeper, the inner pad rode a procedural
    bowl's curving inner wall and crushed it; shallower, the pack bowl1 slipped out."""
    monkeypatch.setenv("V2A_MESHES", mode)
    for x, y in ((0.45, 0.15), (0.4, 0.0)):
        r = run_plan(scene((inst, x, y, 0.0, "large"), ("mug2", 0.45, -0.25, 0.0)), "pick_up", [0])
        assert r["physical"]["success"], (x, y, r["physical"])


def test_a_mug_is_set_down_on_a_board_not_dropped():
    """The guarded descent finds the board by a force step, not by the reading's drift while moving."""
    rec = scene(("mug2", 0.35, -0.25, 0.5), ("chopping_board1", 0.4, 0.05, 0.0, "large"))
    r = run_plan(rec, "stack", [0, 1])
    assert r["physical"]["success"], r["physical"]
    assert ["shattered", 0] not in r["facts"]["events"]


def test_lowering_next_to_a_tall_appliance_keeps_the_wrist_off_it():
    """The approach yaw is checked kinematically, every link: the wrist clears a coffee maker."""
    rec = scene(("knife1", 0.599, 0.143, 0.0), ("coffee_maker1", 0.4015, 0.1996, 1.2))
    r = run_plan(rec, "measure_weight", [0])
    assert r["physical"]["success"], r["physical"]


def test_tilted_push_is_deterministic():
    from v2a_sim.control.verdict.rollout import physical
    rec = scene(("glass2", 0.42, 0.1, 0.0), ("soda_can", 0.6, 0.2, 0.0))
    plan = _plan(rec, "push_dir", [0], {"direction": "front"})
    finals = []
    for warm in (False, False, True):
        if warm:  # a twin that ran another rollout first: the caches kept across rollouts change nothing
            ph = new(rec)
            physical(ph, _plan(rec, "pick_up", [1]), "pick_up", [1], {})
            ph.reset()
        else:
            ph = new(rec)
        v, _, _ = physical(ph, plan, "push_dir", [0], {"direction": "front"})
        assert v.success, v
        finals.append(ph.data.qpos.copy())
    assert np.max(np.abs(finals[0] - finals[1])) < 1e-9
    assert np.max(np.abs(finals[0] - finals[2])) < 1e-9


def test_suction_bookkeeping_restarts_when_the_clock_goes_back():
    """The bodies the cup pulled are remembered per MjData (weakly) with its time: after a reset
    nothing stale is released (an id(data) key had let a new data inherit a dead one's body ids,
    an IndexError on a smaller model)."""
    from v2a_sim.sim import suction
    ph = new(scene(("plate1", 0.5, 0.0, 0.0)))
    m, d = ph.model, ph.data
    cup = suction.cup_ids(m)[1]
    mujoco.mj_step(m, d)
    suction.release_pulls(d, cup).add(m.nbody + 5)  # a body id this model does not have
    mujoco.mj_resetData(m, d)
    suction.release_pulls(d, cup)  # must not index the stale id
    mujoco.mj_step(m, d)
    assert not suction.release_pulls(d, cup)
