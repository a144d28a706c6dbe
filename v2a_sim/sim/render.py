"""Off-screen rendering of a twin: RGB, depth (metres) and instance segmentation.

Segmentation labels (uint8 per pixel): the object index 0..n-1 for every geom
of an object (its lid, button, liquid and loose part included), SEG_ARM 253
for the arm, SEG_TABLE 254 for the table, SEG_BACKGROUND 255 for floor and
sky.  Shadows, reflections and multisampling are off (the renderer is
software Mesa here).  The default camera is ``scene_cam`` at 480x320.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import glbackend

glbackend.select()
import mujoco  # noqa: E402  (after the GL back-end is chosen: mujoco reads MUJOCO_GL on import)

from .scene import SEG_BACKGROUND  # noqa: E402

WIDTH, HEIGHT = 480, 320
_GL = {}


class Frames(NamedTuple):
    rgb: np.ndarray | None  # (H, W, 3) uint8
    depth: np.ndarray | None  # (H, W) float32, metres along the view axis
    seg: np.ndarray | None  # (H, W) uint8 labels


def _gl_context():
    """One process-wide GL context; MuJoCo draws into its own offscreen buffer."""
    if "ctx" not in _GL:
        try:
            ctx = glbackend.context_class()(64, 64)
            ctx.make_current()
        except Exception as exc:  # backend-specific errors; report in one line
            raise glbackend.context_error(exc) from None
        _GL["ctx"] = ctx
    _GL["ctx"].make_current()
    return _GL["ctx"]


class Renderer:
    """Render one compiled twin (``scene.Twin``) from a named camera."""

    def __init__(self, twin, width: int = WIDTH, height: int = HEIGHT, camera: str = "scene_cam"):
        from engine.errors import V2AError
        m = twin.model
        if not (0 < width <= m.vis.global_.offwidth and 0 < height <= m.vis.global_.offheight):
            raise V2AError(f"image size {width}x{height} must be within 1x1..{m.vis.global_.offwidth}x"
                           f"{m.vis.global_.offheight}")
        if mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, camera) < 0:
            raise V2AError(f"unknown camera {camera!r}")
        _gl_context()
        self.model, self.width, self.height = m, width, height
        self._labels = np.asarray(twin.labels, dtype=np.uint8)
        try:
            self._con = mujoco.MjrContext(m, mujoco.mjtFontScale.mjFONTSCALE_50)
        except mujoco.FatalError as exc:
            raise glbackend.context_error(exc) from None
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)
        self._scn = mujoco.MjvScene(m, maxgeom=max(1000, 2 * m.ngeom))
        for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION,
                     mujoco.mjtRndFlag.mjRND_SKYBOX):
            self._scn.flags[flag] = 0
        self._opt, self._pert = mujoco.MjvOption(), mujoco.MjvPerturb()
        self._cam = mujoco.MjvCamera()
        self._cam.type = mujoco.mjtCamera.mjCAMERA_FIXED
        self._cam.fixedcamid = m.camera(camera).id
        self._rect = mujoco.MjrRect(0, 0, width, height)
        self._lut_cache = None
        self._rgb = np.empty((height, width, 3), np.uint8)
        self._depth = np.empty((height, width), np.float32)
        near, far = m.vis.map.znear * m.stat.extent, m.vis.map.zfar * m.stat.extent
        self._near, self._far = float(near), float(far)

    def _metric_depth(self, z):
        """OpenGL window depth (0..1, standard perspective) to metres along the view axis."""
        n, f = self._near, self._far
        ndc = 2.0 * z.astype(np.float64) - 1.0
        return (2.0 * f * n / ((f + n) - ndc * (f - n))).astype(np.float32)

    def _lut(self) -> np.ndarray:
        """segment id (scene geom index + 1; 0 = nothing drawn) -> label.

        mjv_updateScene lists the same geoms in the same order for one model and
        camera, so the table is rebuilt only when the number of geoms changes.
        """
        ngeom = self._scn.ngeom
        if self._lut_cache is None or len(self._lut_cache) != ngeom + 1:
            lut = np.full(ngeom + 1, SEG_BACKGROUND, np.uint8)
            for i in range(ngeom):
                g = self._scn.geoms[i]
                if g.objtype == mujoco.mjtObj.mjOBJ_GEOM and g.segid >= 0:
                    lut[g.segid + 1] = self._labels[g.objid]
            self._lut_cache = lut
        return self._lut_cache

    def _segment(self) -> np.ndarray:
        lut = self._lut()
        img = self._rgb[::-1]
        if len(lut) <= 256:  # ids fit the red byte
            return np.take(lut, img[..., 0])
        ids = img[..., 0].astype(np.uint32) | (img[..., 1].astype(np.uint32) << 8) | \
            (img[..., 2].astype(np.uint32) << 16)
        return np.take(lut, np.minimum(ids, len(lut) - 1))

    def render(self, data, rgb: bool = True, depth: bool = True, seg: bool = True) -> Frames:
        """Update the scene from ``data`` and draw the requested images."""
        _gl_context()
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self._con)  # this renderer's, not the last made
        mujoco.mjv_updateScene(self.model, data, self._opt, self._pert, self._cam,
                               mujoco.mjtCatBit.mjCAT_ALL, self._scn)
        out_rgb = out_depth = out_seg = None
        if rgb or depth:
            mujoco.mjr_render(self._rect, self._scn, self._con)
            mujoco.mjr_readPixels(self._rgb if rgb else None, self._depth if depth else None,
                                  self._rect, self._con)
            out_rgb = self._rgb[::-1].copy() if rgb else None
            if depth:
                out_depth = self._metric_depth(self._depth[::-1])
        if seg:
            self._scn.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = 1
            self._scn.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = 1
            try:
                mujoco.mjr_render(self._rect, self._scn, self._con)
                mujoco.mjr_readPixels(self._rgb, None, self._rect, self._con)
                out_seg = self._segment()
            finally:
                self._scn.flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = 0
                self._scn.flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = 0
        return Frames(out_rgb, out_depth, out_seg)

    def close(self) -> None:
        if self._con is not None:
            _gl_context()
            self._con.free()
            self._con = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


FILES = ("rgb.png", "depth.npy", "seg.png")


def _png(img) -> bytes:
    import cv2
    ok, buf = cv2.imencode(".png", img, [cv2.IMWRITE_PNG_COMPRESSION, 3])
    if not ok:
        raise RuntimeError("PNG encoding failed")
    return buf.tobytes()


def _npy(arr) -> bytes:
    import io
    bio = io.BytesIO()
    np.save(bio, arr, allow_pickle=False)
    return bio.getvalue()


def output_paths(out_dir, prefix: str = "") -> dict:
    """{kind: path} of the three files of one rendered scene."""
    from pathlib import Path
    return {f.split(".")[0]: Path(out_dir) / f"{prefix}{f}" for f in FILES}


def write_frames(frames: Frames, out_dir, prefix: str = "") -> dict:
    """Write rgb.png, depth.npy (float32 metres) and seg.png (uint8 labels) atomically."""
    from v2a_sim.files import atomic_write
    paths = output_paths(out_dir, prefix)
    paths["rgb"].parent.mkdir(parents=True, exist_ok=True)  # out_dir is this function's output
    atomic_write(paths["rgb"], _png(np.ascontiguousarray(frames.rgb[..., ::-1])))
    atomic_write(paths["depth"], _npy(frames.depth))
    atomic_write(paths["seg"], _png(frames.seg))
    return paths


def render_twin(twin, width: int = WIDTH, height: int = HEIGHT, camera: str = "scene_cam") -> Frames:
    """All three images of a twin at its home keyframe."""
    from .scene import home_data
    with Renderer(twin, width, height, camera) as r:
        return r.render(home_data(twin))


def render_scene(src, out_dir, width: int = WIDTH, height: int = HEIGHT, camera: str = "scene_cam",
                 mesh_mode: str | None = None, prefix: str = "") -> dict:
    """Build a scene (record, Scene or path), render it at home and write its files.

    Returns ``{"rgb": Path, "depth": Path, "seg": Path}``.
    """
    from .scene import build
    return write_frames(render_twin(build(src, mesh_mode), width, height, camera), out_dir, prefix)
