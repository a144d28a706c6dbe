"""What a result was made with: catalogue, code, packages and machine."""
from __future__ import annotations

import hashlib
import os
import platform
from importlib import metadata
from pathlib import Path

PACKAGES = ("v2a-sim", "numpy", "mujoco", "dm-control", "dm-env", "trimesh", "torch", "opencv-python-headless", "scipy",
            "imageio", "imageio-ffmpeg", "ray")
SUFFIXES = (".py", ".json", ".xml")


def source_root() -> Path:
    """The folder holding ``engine/``, ``v2a_sim/``, ``models/`` (and ``assets/`` in a checkout)."""
    import v2a_sim
    return Path(v2a_sim.__file__).resolve().parent.parent


def catalogue_version() -> int:
    from engine import catalogue
    return catalogue.load().version


def code_digest(root: Path, folders) -> str:
    """Hash of the bytes of every source file under ``folders`` (relative to ``root``), by path."""
    from engine.assets import assets_dir
    h = hashlib.sha256()
    for folder in folders:
        base = assets_dir() if folder == "assets" else root / folder  # an installed wheel: v2a_sim/assets
        files = sorted(p for p in base.rglob("*") if p.is_file() and p.suffix in SUFFIXES
                       and "__pycache__" not in p.parts) if base.is_dir() else []
        for f in files:
            h.update(str(Path(folder) / f.relative_to(base)).encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def packages() -> dict:
    out = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def run_meta() -> dict:
    return {"catalogue": catalogue_version(), "packages": packages(), "python": platform.python_version(),
            "machine": {"cores": os.cpu_count(), "cpu": cpu_model(), "system": platform.system()}}
