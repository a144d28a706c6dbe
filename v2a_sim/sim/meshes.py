"""Where an object's meshes come from: the SHOP-VRB pack or procedural shapes.

The pack directory is the env var ``V2A_SHOP_VRB`` when set, else
``../shared/shop_vrb`` beside the checkout when present (an installed wheel has
no checkout, so no default), else there is none and every object is
procedural.  ``V2A_MESHES=procedural`` (or ``mode="procedural"``) forces
procedural meshes even when the pack is there.

Pack meshes are in metres with the origin at the bottom centre, z up, and are
scaled by the object's ``scale_factor``; procedural meshes are built directly
at the object's scaled ``bbox`` so the engine's geometry matches either way.
Nothing is written to disk: vertex arrays go to MuJoCo in memory.
"""
from __future__ import annotations

import os
from functools import cache, lru_cache
from pathlib import Path
from typing import NamedTuple

import numpy as np

from engine.assets import checkout

from . import procedural

MODES = ("auto", "pack", "procedural")


class Part(NamedTuple):
    vert: np.ndarray  # (N, 3) float64, metres
    face: np.ndarray  # (M, 3) int32


class MeshSet(NamedTuple):
    visual: Part
    hulls: tuple  # of Part, each convex
    source: str  # "pack" | "procedural"


def pack_dir() -> Path | None:
    """The SHOP-VRB pack directory, or None when there is none."""
    env = os.environ.get("V2A_SHOP_VRB")
    if env:
        p = Path(env).expanduser()
        return p if (p / "meshes").is_dir() else None
    root = checkout()
    if root is None:
        return None
    p = root.parent / "shared" / "shop_vrb"
    return p if (p / "meshes").is_dir() else None


def mode(requested: str | None = None) -> str:
    """The mesh mode: the argument, else env ``V2A_MESHES``, else ``auto``."""
    m = (requested or os.environ.get("V2A_MESHES") or "auto").lower()
    if m not in MODES:
        from engine.errors import V2AError
        raise V2AError(f"mesh mode must be one of {', '.join(MODES)}, got {m!r}")
    return m


def _read_stl(path: Path) -> Part:
    import trimesh
    mesh = trimesh.load(str(path), force="mesh", process=True)
    return Part(np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int32))


def _hull_key(p: Path) -> int:
    return int(p.stem.rsplit("_", 1)[-1])


@cache
def load_pack(instance: str, root: str) -> MeshSet | None:
    """The pack's visual mesh and convex hulls of one instance (unscaled), or None."""
    d = Path(root) / "meshes" / instance
    if not (d / "simple_mesh.stl").is_file():
        return None
    hull_files = sorted(d.glob(f"{instance}_hull_*.stl"), key=_hull_key)
    hulls = tuple(h for h in (_read_stl(p) for p in hull_files) if len(h.vert) >= 4)
    if not hulls:
        return None
    return MeshSet(_read_stl(d / "simple_mesh.stl"), hulls, "pack")


def _scaled(ms: MeshSet, s: float) -> MeshSet:
    """Scale a pack set and lift it so its lowest collision point is at z = 0."""
    lo = min(float(h.vert[:, 2].min()) for h in ms.hulls) * s

    def sc(p):
        return Part(p.vert * s - [0.0, 0.0, lo], p.face)

    return MeshSet(sc(ms.visual), tuple(sc(h) for h in ms.hulls), ms.source)


@lru_cache(maxsize=256)
def _procedural(category: str, bbox: tuple, shape: str) -> MeshSet:
    parts = procedural.build(category, bbox, shape)
    hulls = tuple(Part(v, f) for v, f in parts)
    return MeshSet(Part(*procedural.concatenate(parts)), hulls, "procedural")


def for_object(obj, requested: str | None = None) -> MeshSet:
    """Meshes of one engine SceneObject, in its body frame at its real size."""
    m = mode(requested)
    root = pack_dir() if m != "procedural" else None
    if m == "pack" and root is None:
        from engine.errors import V2AError
        raise V2AError("mesh mode 'pack' needs the SHOP-VRB pack (set V2A_SHOP_VRB)")
    if root is not None:
        ms = load_pack(obj.file, str(root))
        if ms is not None:
            return _scaled(ms, obj.scale_factor)
    return _procedural(obj.category, tuple(round(float(v), 5) for v in obj.bbox), obj.shape)
