"""The MuJoCo twin of V2A scenes: meshes, scene builder, Panda-style arm, renderer.

Import is light; MuJoCo is imported by the functions that need it.
"""
from __future__ import annotations


def build(src, mesh_mode=None):
    """Compile the twin of a scene record, Scene or scene file (see scene.build)."""
    from .scene import build as _build
    return _build(src, mesh_mode)


def render_scene(src, out_dir, **kw):
    """Render a scene to ``out_dir`` (rgb.png, depth.npy, seg.png); returns the paths."""
    from .render import render_scene as _render_scene
    return _render_scene(src, out_dir, **kw)


__all__ = ["build", "render_scene"]
