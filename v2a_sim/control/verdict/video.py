"""Rollout videos: frames from the scene camera at a fixed simulated frame rate, written as mp4.

The writer is imageio with its ffmpeg plugin (``imageio-ffmpeg``, a declared
dependency: H.264 mp4 that browsers play); without it :func:`write` raises a
V2AError that says so.  Rendering uses :mod:`v2a_sim.sim.render` (EGL here).
"""
from __future__ import annotations

import os

import numpy as np

from engine.errors import V2AError
from v2a_sim.files import atomic_path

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
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)  # `v2a compare --videos DIR` relies on it
    with atomic_path(path, ".mp4") as tmp:
        return _imageio(frames, tmp, fps)


def _imageio(frames, path, fps) -> str:
    try:
        import imageio.v2 as imageio
        import imageio_ffmpeg  # noqa: F401  (imageio's mp4 plugin; fail here, not mid-write)
    except ImportError:
        raise V2AError("cannot write mp4: install imageio-ffmpeg") from None
    imageio.mimwrite(path, [np.asarray(f) for f in frames], fps=fps, macro_block_size=1)
    return "imageio"
