"""The arm's hands: friction grasps, suction, and the wrist force-torque sensor.

Each test puts an object exactly where the gripper (or the extended suction
cup) is at home, with gravity off while the hand closes, then turns gravity on
and checks that contacts alone hold it (no weld), and that the wrist sensor
reads its weight.
"""
from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from test_sim_model import MODES, single

from v2a_sim.sim import scene as sc
from v2a_sim.sim import suction

G = 9.81


def _hand_pose(key, suction):
    twin = sc.build(single(key), "procedural")
    d = sc.home_data(twin)
    if suction:
        d.qpos[twin.model.joint("suction_slide").qposadr[0]] = 0.06
        d.actuator("suction_extend").ctrl = 0.06
    sc.step(twin.model, d, 250)  # settle: the sensor reads the empty hand at rest
    site = "suction_site" if suction else "tcp"
    return d.site(site).xpos.copy(), float(np.linalg.norm(d.sensor("wrist_force").data))


def _held(key, mode, suction=False, force=70.0):
    """Object placed in the hand; returns (twin, data, empty-hand wrist force)."""
    tip, f_empty = _hand_pose(key, suction)
    rec = single(key, x=float(tip[0]), y=float(tip[1]))
    obj = sc.load_scene(rec).objects[0]
    rec["objects"][0]["3d_coords"][2] = float(tip[2] - obj.bbox[2] - 0.001 if suction else tip[2] - obj.bbox[2] / 2)
    twin = sc.build(rec, mode)
    m, d = twin.model, sc.home_data(twin)
    for name in ("finger_left", "finger_right"):
        m.actuator(name).forcerange[:] = [-force, force]
    m.opt.gravity[:] = 0
    if suction:
        d.qpos[m.joint("suction_slide").qposadr[0]] = 0.06
        mujoco.mj_forward(m, d)
        gap = _ray_down(m, d, d.site("suction_site").xpos)  # pack plates are dished: find the surface
        d.qpos[m.joint("obj0_free").qposadr[0] + 2] += gap - 0.001
        mujoco.mj_forward(m, d)
        d.actuator("suction_extend").ctrl = 0.06
    else:
        d.actuator("finger_left").ctrl = d.actuator("finger_right").ctrl = 0.0
    _run(twin, d, 250, suction)
    m.opt.gravity[:] = [0, 0, -G]
    return twin, d, f_empty


def _ray_down(m, d, start):
    gid = np.array([-1], dtype=np.int32)
    groups = np.array([0, 0, 0, 1, 0, 0], dtype=np.uint8)  # collision geoms
    dist = mujoco.mj_ray(m, d, start, np.array([0.0, 0.0, -1.0]), groups, 0, m.body("suction_cup").id, gid)
    assert dist > 0 and m.body(m.geom_bodyid[gid[0]]).name == "obj0"
    return dist


def _run(twin, d, steps, suction_on=False):
    for _ in range(steps):
        if suction_on:
            suction.apply(twin.model, d, True)
        sc.step(twin.model, d)


def _slip(twin, d, seconds, suction_on=False):
    rel0 = d.body("obj0").xpos - d.site("tcp").xpos
    _run(twin, d, int(seconds / twin.model.opt.timestep), suction_on)
    return float(np.linalg.norm(d.body("obj0").xpos - d.site("tcp").xpos - rel0))


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("key,force", [("soda_can", 70.0), ("glass2", 15.0), ("mug2", 20.0)])
def test_friction_grasp_holds_and_wrist_reads_weight(key, force, mode):
    twin, d, f_empty = _held(key, mode, force=force)
    assert _slip(twin, d, 2.0) < 0.002
    assert d.joint("finger_joint1").qpos[0] > 0.005  # the fingers rest on the object, not closed
    mass = twin.scene.objects[0].aff.mass_g / 1000.0
    f = float(np.linalg.norm(d.sensor("wrist_force").data))
    assert f - f_empty == pytest.approx(mass * G, rel=0.05)


def test_open_gripper_drops_the_object():
    twin, d, _ = _held("soda_can", "procedural")
    d.actuator("finger_left").ctrl = d.actuator("finger_right").ctrl = 0.04
    z0 = d.body("obj0").xpos[2]
    sc.step(twin.model, d, 250)
    assert d.body("obj0").xpos[2] < z0 - 0.05


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("key", ("plate1", "knife1"))
def test_suction_holds_while_on_and_releases(key, mode):
    twin, d, f_empty = _held(key, mode, suction=True)
    assert _slip(twin, d, 1.0, suction_on=True) < 0.003
    assert suction.apply(twin.model, d, True).body == twin.model.body("obj0").id
    mass = twin.scene.objects[0].aff.mass_g / 1000.0
    f = float(np.linalg.norm(d.sensor("wrist_force").data))
    assert f - f_empty == pytest.approx(mass * G, rel=0.05)
    suction.apply(twin.model, d, False)
    z0 = d.body("obj0").xpos[2]
    sc.step(twin.model, d, 250)
    assert d.body("obj0").xpos[2] < z0 - 0.05


def test_suction_needs_contact():
    twin = sc.build(single("plate1"), "procedural")  # plate on the table, far below the cup
    d = sc.home_data(twin)
    d.actuator("suction_extend").ctrl = 0.06
    _run(twin, d, 200, suction_on=True)
    assert suction.apply(twin.model, d, True) == suction.Hold(-1, 0.0)
    assert not d.xfrc_applied.any()
