"""The scene builder: a V2A scene record (or SHOP-VRB / MuBlE file) as a MuJoCo model.

Frame (spec section 1): robot base at the origin, x across the table, z up,
table top at z = 0, table centre at x = 0.45.  The model is the arm of
``assets/panda.xml`` plus the table, the floor, lights, the scene camera and
one body per object (see :mod:`v2a_sim.sim.objects`).  Every element is named;
geoms use the ``visual`` (group 2, no contacts) and ``collision`` (group 3)
classes; the ``home`` keyframe holds the arm at home and the objects where the
scene puts them.
"""
from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from . import arm, meshes, objects

TABLE_CENTRE = (0.45, 0.0)
TABLE_HALF = (0.60, 0.60, 0.02)  # x from -0.15 to 1.05, y +-0.6, 4 cm thick
TABLE_HEIGHT = 0.75  # floor at z = -0.75
# SHOP-VRB-like scene camera: across the table, facing the robot, looking down.
CAMERA_POS = (1.12, 0.0, 0.78)
CAMERA_TARGET = (0.47, 0.0, 0.0)
CAMERA_FOVY = 45.0
SEG_ARM, SEG_TABLE, SEG_BACKGROUND = 253, 254, 255


class Twin(NamedTuple):
    model: object  # mujoco.MjModel
    scene: object  # engine.scene.Scene
    objects: tuple  # ObjectInfo per scene object
    labels: np.ndarray  # geom id -> segmentation label (uint8)
    mesh_source: tuple  # "pack" | "procedural" per object


def load_scene(src):
    """An engine Scene from a Scene, a record dict, or a path to a scene JSON."""
    from engine import scene as scene_mod
    if isinstance(src, scene_mod.Scene):
        return src
    if isinstance(src, dict):
        return scene_mod.from_record(src)
    return scene_mod.load(Path(src))


def _look_at_quat(pos, target):
    import mujoco
    f = np.asarray(target, float) - np.asarray(pos, float)
    f /= np.linalg.norm(f)
    x = np.cross(f, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(-f, x)
    mat = np.stack([x, y, -f], 1)  # columns: camera x, y, z (looks along -z)
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, mat.ravel())
    return q


def _add_world(spec):
    import mujoco
    spec.visual.quality.shadowsize = 0
    spec.visual.quality.offsamples = 0
    spec.visual.quality.numslices, spec.visual.quality.numstacks = 12, 6  # ~20% faster on Mesa
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 1280, 960
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.45, 0.45, 0.45]
    spec.visual.headlight.specular = [0.1, 0.1, 0.1]
    spec.stat.extent, spec.stat.center = 2.0, [0.45, 0.0, 0.1]
    spec.add_material(name="table_wood", rgba=[0.62, 0.5, 0.38, 1], specular=0.1)
    spec.add_material(name="floor_grey", rgba=[0.42, 0.43, 0.45, 1], specular=0.0)
    spec.add_material(name="backdrop_grey", rgba=[0.72, 0.74, 0.77, 1], specular=0.0)
    vis, col = spec.find_default("visual"), spec.find_default("collision")
    wb = spec.worldbody
    # Floor and backdrop are thin boxes, not planes: Mesa draws a plane as a grid,
    # which cost a quarter of each render pass.
    wb.add_geom(default=col, name="floor", type=mujoco.mjtGeom.mjGEOM_BOX, size=[3, 3, 0.01],
                pos=[0.45, 0, -TABLE_HEIGHT - 0.01], material="floor_grey", group=0, condim=3)  # seen and solid
    wb.add_geom(default=vis, name="backdrop", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.01, 3, 2],
                pos=[-0.9, 0, 0.5], material="backdrop_grey")
    table = wb.add_body(name="table", pos=[*TABLE_CENTRE, 0.0])
    hx, hy, hz = TABLE_HALF
    table.add_geom(default=vis, name="table_top_visual", type=mujoco.mjtGeom.mjGEOM_BOX,
                   size=[hx, hy, hz], pos=[0, 0, -hz], material="table_wood")
    # Collision: a plane at z = 0 (plane-hull contacts cost a fraction of box-hull
    # ones; planes are infinite for contacts, so an object pushed past the table
    # edge would not fall - the workspace keeps objects 0.2 m inside the edges).
    table.add_geom(default=col, name="table_top_collision", type=mujoco.mjtGeom.mjGEOM_PLANE,
                   size=[hx, hy, 0.01], friction=[0.5, 0.005, 0.0001])
    for k, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
        table.add_geom(default=vis, name=f"table_leg{k}", type=mujoco.mjtGeom.mjGEOM_BOX,
                       size=[0.03, 0.03, (TABLE_HEIGHT - 2 * hz) / 2], material="table_wood",
                       pos=[sx * (hx - 0.05), sy * (hy - 0.05), -(TABLE_HEIGHT + 2 * hz) / 2])
    wb.add_light(name="key_light", pos=[0.9, 0.4, 2.2], dir=[-0.2, -0.1, -1.0], castshadow=False,
                 diffuse=[0.55, 0.55, 0.55], specular=[0.2, 0.2, 0.2], type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL)
    wb.add_camera(name="scene_cam", pos=list(CAMERA_POS), quat=list(_look_at_quat(CAMERA_POS, CAMERA_TARGET)),
                  fovy=CAMERA_FOVY)
    wb.add_camera(name="top_cam", pos=[0.45, 0.0, 1.6], quat=[0.7071068, 0, 0, 0.7071068], fovy=45.0)


def _home_key(spec, scene, infos):
    """The home keyframe: arm home, objects at their scene poses, parts at rest."""
    for key in list(spec.keys):
        spec.delete(key)
    qpos = [*arm.home_qpos()]
    for obj, info in zip(scene.objects, infos):
        c, s = np.cos(obj.yaw / 2), np.sin(obj.yaw / 2)
        qpos += [obj.x, obj.y, obj.z, c, 0.0, 0.0, s]
        qpos += [0.0] * (bool(info.lid_hinge) + bool(info.button_slide) + 3 * bool(info.rattle))
    spec.add_key(name="home", qpos=qpos, ctrl=list(arm.home_ctrl()))


def build_spec(scene, mesh_mode: str | None = None):
    """(MjSpec, ObjectInfo tuple) of one engine Scene."""
    from engine import catalogue
    spec = arm.load_spec()
    spec.modelname = f"v2a_scene_{scene.name}" if scene.name else "v2a_scene"
    _add_world(spec)
    palette = catalogue.load().palette
    infos = tuple(objects.add(spec, o, meshes.for_object(o, mesh_mode), palette) for o in scene.objects)
    _home_key(spec, scene, infos)
    return spec, infos


def _labels(model, infos) -> np.ndarray:
    lab = np.full(model.ngeom, SEG_TABLE, dtype=np.uint8)
    body_label = np.full(model.nbody, SEG_TABLE, dtype=np.uint8)
    for name in arm.ARM_BODIES:
        body_label[model.body(name).id] = SEG_ARM
    for info in infos:
        root = model.body(info.body).id
        body_label[model.body_rootid == root] = info.index
    lab[:] = body_label[model.geom_bodyid]
    lab[[model.geom("floor").id, model.geom("backdrop").id]] = SEG_BACKGROUND
    return lab


def build(src, mesh_mode: str | None = None) -> Twin:
    """Compile the twin of a scene (Scene, record dict or path)."""
    from engine.errors import SceneError
    scene = load_scene(src)
    spec, infos = build_spec(scene, mesh_mode)
    try:
        model = spec.compile()
    except ValueError as exc:
        raise SceneError(f"MuJoCo cannot build scene {scene.name or ''}: {str(exc).splitlines()[0]}") from None
    return Twin(model, scene, infos, _labels(model, infos), tuple(i.mesh_source for i in infos))


def home_data(twin):
    """A fresh MjData at the home keyframe, forward-computed."""
    import mujoco
    data = mujoco.MjData(twin.model)
    mujoco.mj_resetDataKeyframe(twin.model, data, twin.model.key("home").id)
    mujoco.mj_forward(twin.model, data)
    return data


def step(model, data, n: int = 1) -> None:
    """Advance ``n`` steps; raise SceneError if the simulation diverged.

    MuJoCo resets the data (time back to 0) and warns when qpos, qvel or qacc
    turn NaN / huge, so a clock that did not advance means divergence; this
    check costs two attribute reads, not a scan of the state.
    """
    import mujoco
    t = data.time
    mujoco.mj_step(model, data, n)
    if data.time < t + 0.5 * n * model.opt.timestep:
        from engine.errors import SceneError
        raise SceneError(f"simulation diverged after t={t:.3f} s (MuJoCo reset the state)")
