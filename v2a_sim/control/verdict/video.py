"""Rollout videos: frames from the scene camera at a fixed simulated frame rate, written as mp4.

The writer is imageio (with its ffmpeg plugin) when that is installed, else
OpenCV's VideoWriter (``mp4v``); with neither, :func:`write` raises a
V2AError that says so.  Rendering uses :mod:`v2a_sim.sim.render` (EGL here).
"""
from __future__ import annotations

import os
import tempfile

import numpy as np

from engine.errors import V2AError

FPS = 25


class Recorder:
    """Collects an RGB frame every 1/fps simulated seconds (call ``maybe`` each tick)."""

    def __init__(self, twin, width: int = 480, height: int = 320, fps: int = FPS, camera: str = "scene_cam"):
        from v2a_sim.sim import render
        self.renderer = render.Renderer(twin, width, height, camera)
        self.fps, self.frames, self.next_t = fps, [], 0.0

    def maybe(self, ph) -> None:
        if ph.sim_time + 1e-9 >= self.next_t:
            self.frames.append(self.renderer.render(ph.data, rgb=True, depth=False, seg=False).rgb)
            self.next_t += 1.0 / self.fps

    def close(self) -> None:
        self.renderer.close()


def write(frames, path, fps: int = FPS) -> str:
    """Write frames (H, W, 3 uint8 RGB) to ``path`` atomically; returns the writer used."""
    if not frames:
        raise V2AError("no frames were recorded")
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".tmp_", suffix=".mp4", dir=d)
    os.close(fd)
    try:
        used = _imageio(frames, tmp, fps) or _opencv(frames, tmp, fps)
        if not used:
            raise V2AError("cannot write mp4: install imageio[ffmpeg] (or opencv-python with FFmpeg)")
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
        return used
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _imageio(frames, path, fps) -> str | None:
    try:
        import imageio.v2 as imageio
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return None
    imageio.mimwrite(path, [np.asarray(f) for f in frames], fps=fps, macro_block_size=1)
    return "imageio"


def _opencv(frames, path, fps) -> str | None:
    try:
        import cv2
    except ImportError:
        return None
    h, w = frames[0].shape[:2]
    out = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*"mp4v"), fps, (w, h))
    if not out.isOpened():
        return None
    for f in frames:
        out.write(np.ascontiguousarray(f[..., ::-1]))
    out.release()
    return "opencv"
