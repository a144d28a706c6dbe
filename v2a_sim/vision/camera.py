"""The scene camera as a pinhole model: pixels plus depth to table coordinates.

The renderer's ``scene_cam`` (read from the compiled twin, or from a
``camera.json`` written beside the images) is a MuJoCo camera: it looks along its
-z axis with +y up, the vertical field of view is ``fovy``, the principal
point is the image centre and square pixels, so ``f = (H / 2) / tan(fovy / 2)``.
Depth images hold metres along the view axis (not along the ray), so a pixel
(u, v) with depth d is, in the camera frame, ``d * ((u + .5 - W/2) / f,
-(v + .5 - H/2) / f, -1)``.

Object position from a mask (docs/vision.md): the visible surface points of
an object are its top and the side that faces the camera; the midpoint of
their x range and the median of their y give the bottom-centre estimate, and
the attribute network may add a learnt residual.
"""
from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path
from typing import NamedTuple

import numpy as np


class Camera(NamedTuple):
    pos: tuple  # (3,) world position
    rot: tuple  # 3x3 row-major, columns are the camera x, y, z axes in world frame
    fovy: float  # degrees


@lru_cache(maxsize=8)
def scene_camera(sidecar: str | None = None) -> Camera:
    """The scene camera: from a ``camera.json`` beside the images when there is one
    ({"pos": [3], "rot": 3x3 world-from-camera, "fovy": degrees}), else read from
    the compiled twin (``scene_cam`` of v2a_sim.sim.scene) as the code stands now."""
    if sidecar and Path(sidecar).is_file():
        d = json.loads(Path(sidecar).read_text())
        return Camera(tuple(d["pos"]), tuple(map(tuple, d["rot"])), float(d["fovy"]))
    import mujoco

    from v2a_sim.sim import scene as sim_scene
    twin = sim_scene.build({"objects": [{"file": "mug1", "3d_coords": [0.45, 0.0, 0.0], "size": "medium-sized",
                                         "material": "ceramic", "colour": "red"}]}, "procedural")
    data = mujoco.MjData(twin.model)
    mujoco.mj_forward(twin.model, data)
    cid = twin.model.camera("scene_cam").id
    rot = data.cam_xmat[cid].reshape(3, 3)
    return Camera(tuple(map(float, data.cam_xpos[cid])), tuple(tuple(map(float, r)) for r in rot),
                  float(twin.model.cam_fovy[cid]))


def focal(cam: Camera, height: int) -> float:
    return (height / 2.0) / np.tan(np.radians(cam.fovy) / 2.0)


def backproject(cam: Camera, us, vs, depth_values, width: int, height: int) -> np.ndarray:
    """World points (N, 3) of pixel columns ``us``, rows ``vs`` at the given view depths."""
    f = focal(cam, height)
    d = np.asarray(depth_values, float)
    pc = np.stack([(np.asarray(us) + 0.5 - width / 2.0) / f * d,
                   -(np.asarray(vs) + 0.5 - height / 2.0) / f * d, -d], 1)
    return pc @ np.asarray(cam.rot).T + np.asarray(cam.pos)


def project(cam: Camera, points, width: int, height: int) -> np.ndarray:
    """Pixel (u, v) of world points (N, 3) (inverse of :func:`backproject`)."""
    f = focal(cam, height)
    pc = (np.asarray(points, float) - np.asarray(cam.pos)) @ np.asarray(cam.rot)
    d = -pc[:, 2]
    return np.stack([pc[:, 0] / d * f + width / 2.0 - 0.5, -pc[:, 1] / d * f + height / 2.0 - 0.5], 1)


def height_map(cam: Camera, depth: np.ndarray) -> np.ndarray:
    """World z (metres above the table top) of every pixel of one or more depth images."""
    h, w = depth.shape[-2:]
    f = focal(cam, h)
    u = (np.arange(w) + 0.5 - w / 2.0) / f
    v = -(np.arange(h) + 0.5 - h / 2.0) / f
    r = np.asarray(cam.rot)[2]  # world z row of world-from-camera
    ray_z = r[0] * u[None, :] + r[1] * v[:, None] - r[2]
    return (cam.pos[2] + depth * ray_z).astype(np.float32)


def mask_points(cam: Camera, mask: np.ndarray, depth: np.ndarray) -> np.ndarray:
    vs, us = np.nonzero(mask)
    h, w = mask.shape
    return backproject(cam, us, vs, depth[vs, us], w, h)


def position(cam: Camera, mask: np.ndarray, depth: np.ndarray) -> tuple:
    """(x, y) bottom-centre estimate of the object under ``mask``; (nan, nan) if empty."""
    if not mask.any():
        return (float("nan"), float("nan"))
    p = mask_points(cam, mask, depth)
    p = p[p[:, 2] > 0.003]  # drop table pixels bleeding into the mask edge
    if len(p) == 0:
        p = mask_points(cam, mask, depth)
    lo, hi = np.percentile(p[:, 0], [2, 98])
    return (float((lo + hi) / 2.0), float(np.median(p[:, 1])))
