"""The MuJoCo twin: model hygiene, masses, contacts, working parts, rest stability."""
from __future__ import annotations

import math
import random

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from engine import catalogue
from engine.errors import V2AError
from v2a_sim.sim import arm, meshes, objects, procedural, sampler
from v2a_sim.sim import scene as sc

CAT = catalogue.load()
HAVE_PACK = meshes.pack_dir() is not None
MODES = ["procedural", pytest.param("pack", marks=pytest.mark.skipif(not HAVE_PACK, reason="no SHOP-VRB pack"))]
QUICK = ("bowl1", "mug1", "pot1", "toaster1", "knife1", "food_box1", "soda_can2")


def single(key, x=0.45, y=0.0, yaw=0.0, scale=0.6, **kw):
    inst = CAT.instances[key]
    v = inst["variants"][0]
    d = {"file": key, "name": inst["name"], "shape": inst["shape"], "size": v["size"],
         "material": v["material"], "colour": "red" if v["colour"] == "palette" else v["colour"],
         "3d_coords": [x, y, 0.0], "orientation": [math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)],
         "scale_factor": scale}
    d.update(kw)
    return {"objects": [d]}


def settle(twin, seconds=2.0):
    """Step at home for ``seconds``; return (data, max drift m, min contact dist m, warnings)."""
    m = twin.model
    d = sc.home_data(twin)
    p0 = np.array([d.body(i.body).xpos.copy() for i in twin.objects])
    for _ in range(int(round(seconds / m.opt.timestep))):
        mujoco.mj_step(m, d)
    p1 = np.array([d.body(i.body).xpos for i in twin.objects])
    dist = min([float(c.dist) for c in d.contact[:d.ncon]] or [0.0])
    return d, float(np.linalg.norm(p1 - p0, axis=1).max()), dist, int(sum(w.number for w in d.warning))


def assert_at_rest(twin, seconds=2.0):
    d, drift, dist, warnings = settle(twin, seconds)
    assert warnings == 0, [(k, w.number) for k, w in enumerate(d.warning) if w.number]
    assert np.isfinite(d.qpos).all()
    assert dist >= -0.002, f"penetration {-dist * 1000:.2f} mm"
    assert drift <= 0.002, f"drift {drift * 1000:.2f} mm"


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("key", QUICK)
def test_object_alone_rests(key, mode):
    assert_at_rest(sc.build(single(key, yaw=0.7), mode))


@pytest.mark.slow
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("key", sorted(CAT.instances))
def test_every_catalogue_object_rests(key, mode):
    for scale in (0.6, 0.45):
        assert_at_rest(sc.build(single(key, yaw=1.1, scale=scale), mode))


@pytest.mark.parametrize("mode", MODES)
def test_small_scenes_rest(mode):
    rng = random.Random(5)
    for _ in range(2):
        rec = sampler.random_scene(rng)
        assert 3 <= len(rec["objects"]) <= 6
        assert_at_rest(sc.build(rec, mode))


@pytest.mark.slow
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("seed", range(20))
def test_generated_scenes_rest(seed, mode):
    assert_at_rest(sc.build(sampler.random_scene(random.Random(100 + seed)), mode))


def names(model, objtype, count):
    return [mujoco.mj_id2name(model, objtype, i) for i in range(count)]


def test_every_element_named_and_classed():
    twin = sc.build(single("kettle1"), "procedural")
    m, T = twin.model, mujoco.mjtObj
    for objtype, count in ((T.mjOBJ_BODY, m.nbody), (T.mjOBJ_GEOM, m.ngeom), (T.mjOBJ_JOINT, m.njnt),
                           (T.mjOBJ_SITE, m.nsite), (T.mjOBJ_ACTUATOR, m.nu),
                           (T.mjOBJ_SENSOR, m.nsensordata and m.nsensor),
                           (T.mjOBJ_CAMERA, m.ncam), (T.mjOBJ_LIGHT, m.nlight), (T.mjOBJ_MESH, m.nmesh)):
        got = names(m, objtype, count)
        start = 1 if objtype == T.mjOBJ_BODY else 0  # the world body is "world"
        assert all(got[start:]), (objtype, got)
        assert len(set(got)) == len(got)
    spec, _ = sc.build_spec(twin.scene, "procedural")
    assert spec.find_default("visual") is not None and spec.find_default("collision") is not None
    classes = {g.classname.name for g in spec.geoms}
    assert classes <= {"visual", "collision", "arm_collision", "finger_pad"}, classes
    assert m.key("home").id == 0


def test_home_keyframe_matches_scene_poses():
    rec = sampler.random_scene(random.Random(3), n=5)
    twin = sc.build(rec, "procedural")
    m, d = twin.model, sc.home_data(twin)
    np.testing.assert_allclose(m.key_qpos[0][7 + 3:], m.qpos0[7 + 3:], atol=1e-6)
    for obj in twin.scene.objects:
        np.testing.assert_allclose(d.body(f"obj{obj.index}").xpos, [obj.x, obj.y, obj.z], atol=1e-9)
    for j, q in zip(arm.JOINTS, arm.HOME_ARM):
        assert d.joint(j).qpos[0] == pytest.approx(q)


def test_arm_kinematics_limits_and_sensors():
    twin = sc.build(single("plate1"), "procedural")
    m, d = twin.model, sc.home_data(twin)
    np.testing.assert_allclose(d.site("tcp").xpos, [0.5545, 0.0, 0.5211], atol=2e-3)
    np.testing.assert_allclose(d.site("tcp").xmat.reshape(3, 3)[:, 2], [0, 0, -1], atol=1e-6)
    for j, (lo, hi) in zip(arm.JOINTS, arm.JOINT_LIMITS):
        np.testing.assert_allclose(m.joint(j).range, [lo, hi])
    for name in arm.ACTUATORS + arm.FINGER_ACTUATORS + (arm.SUCTION_EXTEND,):
        assert m.actuator(name).id >= 0
    for _ in range(200):
        mujoco.mj_step(m, d)
    hand = sum(m.body_mass[m.body(b).id] for b in ("hand", "left_finger", "right_finger", "suction_cup"))
    assert np.linalg.norm(d.sensor("wrist_force").data) == pytest.approx(hand * 9.81, rel=0.02)


def test_gripper_closes_and_suction_extends():
    twin = sc.build(single("plate1"), "procedural")
    m, d = twin.model, sc.home_data(twin)
    d.actuator("finger_left").ctrl = d.actuator("finger_right").ctrl = 0.0
    d.actuator("suction_extend").ctrl = 0.06
    for _ in range(500):
        mujoco.mj_step(m, d)
    assert d.joint("finger_joint1").qpos[0] < 0.002 and d.joint("finger_joint2").qpos[0] < 0.002
    assert d.joint("suction_slide").qpos[0] > 0.055
    pad_z = min(d.geom("left_pad").xpos[2], d.geom("right_pad").xpos[2]) - 0.01
    assert d.site("suction_site").xpos[2] < pad_z  # the cup reaches past the fingertips


@pytest.mark.parametrize("mode", MODES)
def test_mass_is_the_objects_weight(mode):
    for key in ("pot1", "blender1", "glass1", "scissors1"):
        twin = sc.build(single(key, scale=0.45), mode)
        m, obj = twin.model, twin.scene.objects[0]
        root = m.body("obj0").id
        assert m.body_subtreemass[root] == pytest.approx(obj.aff.mass_g / 1000.0, rel=1e-6)


def test_contact_parameters_follow_material():
    rough = {}
    for key, material in (("glass1", "glass"), ("mug1", "ceramic"), ("soda_can", "metal")):
        twin = sc.build(single(key), "procedural")
        g = twin.model.geom("obj0_collision0")
        assert g.friction[0] == pytest.approx(CAT.materials[material]["roughness"])
        assert g.priority[0] == 1
        rough[material] = (float(g.solref[0]), float(g.solref[1]))
    assert rough["metal"][0] < rough["ceramic"][0]  # stiffer -> shorter time constant
    assert rough["metal"][1] < rough["glass"][1]  # more elastic -> less damping


def test_procedural_meshes_fill_the_bbox():
    for key, inst in CAT.instances.items():
        ms = meshes.for_object(sc.load_scene(single(key)).objects[0], "procedural")
        pts = np.vstack([h.vert for h in ms.hulls])
        bbox = [e * 0.6 for e in inst["extents"]]
        if inst["category"] in procedural.LIDDED:  # the hinged lid makes up the rest
            bbox[2] -= procedural.lid_thickness(bbox[2])
        np.testing.assert_allclose(pts.max(0) - pts.min(0), bbox, rtol=0.02, atol=1e-4, err_msg=key)
        assert pts[:, 2].min() == pytest.approx(0.0, abs=1e-9)


@pytest.mark.skipif(not HAVE_PACK, reason="no SHOP-VRB pack")
def test_pack_meshes_match_catalogue_extents():
    for key, inst in CAT.instances.items():
        ms = meshes.for_object(sc.load_scene(single(key)).objects[0], "pack")
        if inst["mesh"] != "pack":
            assert ms.source == "procedural"
            continue
        assert ms.source == "pack"
        pts = np.vstack([h.vert for h in ms.hulls])
        np.testing.assert_allclose(pts.max(0) - pts.min(0), [e * 0.6 for e in inst["extents"]],
                                   rtol=0.05, atol=2e-3, err_msg=key)


def test_pack_location_setting(monkeypatch, tmp_path):
    monkeypatch.setenv("V2A_SHOP_VRB", str(tmp_path / "missing"))
    assert meshes.pack_dir() is None
    obj = sc.load_scene(single("bowl1")).objects[0]
    assert meshes.for_object(obj).source == "procedural"
    with pytest.raises(V2AError):
        meshes.for_object(obj, "pack")
    monkeypatch.setenv("V2A_MESHES", "nonsense")
    with pytest.raises(V2AError):
        meshes.mode()


def _drop_sphere(rec, mode, xyz):
    spec, infos = sc.build_spec(sc.load_scene(rec), mode)
    b = spec.worldbody.add_body(name="probe", pos=list(xyz))
    b.add_freejoint(name="probe_free")
    b.add_geom(default=spec.find_default("collision"), name="probe_collision",
               type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.008, 0, 0], mass=0.01)
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_resetData(m, d)
    d.qpos[:10] = arm.home_qpos()
    d.ctrl[:] = arm.home_ctrl()
    for _ in range(750):
        mujoco.mj_step(m, d)
    return d.body("probe").xpos.copy()


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("key", ("bowl1", "mug1", "glass2", "wine_glass1"))
def test_containers_are_open(key, mode):
    rec = single(key)
    obj = sc.load_scene(rec).objects[0]
    cx = 0.45 + objects._cavity_x(obj)
    p = _drop_sphere(rec, mode, (cx, 0.0, obj.bbox[2] + 0.05))
    assert p[2] < obj.bbox[2] - 0.005, f"{key}: probe stayed on top at z={p[2]:.3f}"
    assert abs(p[0] - cx) < obj.bbox[0] / 2 and abs(p[1]) < obj.bbox[1] / 2


def test_lid_hinges_and_falls_closed():
    twin = sc.build(single("pot1"), "procedural")
    m, d = twin.model, sc.home_data(twin)
    hinge = twin.objects[0].lid_hinge
    assert hinge == "obj0_lid_hinge"
    d.joint(hinge).qpos = 1.2
    for _ in range(1000):
        mujoco.mj_step(m, d)
    assert abs(d.joint(hinge).qpos[0]) < 0.02
    assert twin.objects[0].button_slide is None


def test_button_travels_and_springs_back():
    twin = sc.build(single("toaster1"), "procedural")
    m, d = twin.model, sc.home_data(twin)
    slide = twin.objects[0].button_slide
    d.xfrc_applied[m.body("obj0_button").id, 2] = -6.0
    for _ in range(300):
        mujoco.mj_step(m, d)
    assert d.joint(slide).qpos[0] < -objects.BUTTON_ON_M
    d.xfrc_applied[:] = 0
    for _ in range(300):
        mujoco.mj_step(m, d)
    assert d.joint(slide).qpos[0] > -0.001


def test_fill_adds_mass_and_level():
    twin = sc.build(single("glass1"), "procedural")
    m, info = twin.model, twin.objects[0]
    before = float(m.body_subtreemass[m.body("obj0").id])
    kg = objects.set_fill(m, info, 1.0)
    d = mujoco.MjData(m)
    mujoco.mj_setConst(m, d)
    assert kg > 0.05 and m.body_subtreemass[m.body("obj0").id] == pytest.approx(before + kg)
    assert m.geom(info.liquid).size[1] * 2 == pytest.approx(info.liquid_max)
    assert m.geom(info.liquid).rgba[3] > 0
    with pytest.raises(ValueError):
        objects.set_fill(sc.build(single("fork1"), "procedural").model,
                         sc.build(single("fork1"), "procedural").objects[0], 1.0)


def test_moving_parts_rattle_when_shaken():
    twin = sc.build(single("soda_can"), "procedural")
    m, d = twin.model, sc.home_data(twin)
    rattle = twin.objects[0].rattle
    jid = m.joint(f"{rattle}_y").id
    assert m.jnt_range[jid][1] > 0.003
    moved = 0.0
    for k in range(400):  # shake the can sideways (kinematically, via its free joint velocity)
        d.qvel[m.jnt_dofadr[m.joint("obj0_free").id] + 1] = 0.6 * math.copysign(1, math.sin(k / 15))
        mujoco.mj_step(m, d)
        moved = max(moved, abs(d.joint(f"{rattle}_y").qpos[0]))
    assert moved > 0.5 * m.jnt_range[jid][1]


def test_step_reports_divergence():
    from engine.errors import SceneError
    twin = sc.build(single("mug1"), "procedural")
    m, d = twin.model, sc.home_data(twin)
    sc.step(m, d, 10)
    assert d.time == pytest.approx(10 * m.opt.timestep)
    d.qvel[-1] = np.nan
    with pytest.raises(SceneError):
        sc.step(m, d)


def test_gl_backend_falls_back_with_one_line():
    from v2a_sim.sim import glbackend
    assert glbackend.choose("egl", lambda b: True) == ("egl", "")
    backend, note = glbackend.choose("egl", lambda b: b == "osmesa")
    assert backend == "osmesa" and "falling back" in note and "\n" not in note
    with pytest.raises(V2AError, match="EGL or OSMesa"):
        glbackend.choose("egl", lambda b: False)


@pytest.mark.slow
def test_generated_dataset_scenes_rest(tmp_path):
    """Scenes of the dataset generator (when it has landed) build and rest."""
    import importlib.util
    import json
    if importlib.util.find_spec("v2a_sim.commands.generate") is None:
        pytest.skip("v2a generate has not landed")
    from v2a_sim.cli import main
    if main(["generate", "--out", str(tmp_path), "--preset", "small", "--seed", "3"]) != 0:
        pytest.fail("v2a generate --preset small failed")
    for split in ("train", "benchmark"):
        lines = (tmp_path / split / "scenes.jsonl").read_text().splitlines()[:8]
        for line in lines:
            assert_at_rest(sc.build(json.loads(line)))


def _press_and_push(material):
    twin = sc.build(single("toaster1", material=material), "procedural")
    m, body = twin.model, twin.model.body("obj0").id
    mass = m.body_subtreemass[body]
    d = sc.home_data(twin)
    sc.step(m, d, 50)
    d.xfrc_applied[body, 2] = -50.0
    sc.step(m, d, 250)
    sink = -min(float(c.dist) for c in d.contact[:d.ncon])
    d = sc.home_data(twin)
    sc.step(m, d, 50)
    x0 = d.body("obj0").xpos[0]
    d.xfrc_applied[body, 0] = 0.5 * mass * 9.81
    sc.step(m, d, 250)
    return sink, float(d.body("obj0").xpos[0] - x0)


def test_materials_are_physical():
    """Softer materials yield more under the same press; mu < 0.5 slides under 0.5 m g."""
    got = {mat: _press_and_push(mat) for mat in ("rubber", "plastic", "wooden", "glass", "metal")}
    sinks = [got[mat][0] for mat in ("rubber", "plastic", "wooden", "glass", "metal")]
    assert sinks == sorted(sinks, reverse=True), got
    for mat, (_, slid) in got.items():
        slides = CAT.materials[mat]["roughness"] < 0.5
        assert (slid > 0.05) if slides else (slid < 0.002), (mat, slid)
