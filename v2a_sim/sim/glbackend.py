"""Choose the off-screen OpenGL backend before MuJoCo is imported.

``MUJOCO_GL`` defaults to ``egl``.  When the EGL library cannot be loaded the
backend falls back to OSMesa (software, slower) and says so once on stderr;
when neither loads, rendering stops with one line naming what is missing.
Import this module before ``mujoco`` in any module that renders.
"""
from __future__ import annotations

import ctypes
import ctypes.util
import os
import sys

_LIBS = {"egl": ("EGL", "libEGL.so.1"), "osmesa": ("OSMesa", "libOSMesa.so.8")}
_chosen: str | None = None


def _loadable(backend: str) -> bool:
    name, soname = _LIBS[backend]
    for cand in (ctypes.util.find_library(name), soname):
        if cand:
            try:
                ctypes.CDLL(cand)
                return True
            except OSError:
                continue
    return False


def choose(want: str, loadable=None) -> tuple:
    """(backend, note) for a wanted headless backend; note is '' unless it fell back.

    Raises V2AError (one line) when neither EGL nor OSMesa can be loaded.
    """
    loadable = loadable or _loadable
    for backend in [want] + [b for b in _LIBS if b != want]:
        if loadable(backend):
            slower = " (slower)" if backend == "osmesa" else ""
            note = "" if backend == want else \
                f"v2a: {want} is not available; falling back to MUJOCO_GL={backend}{slower}"
            return backend, note
    from engine.errors import V2AError
    raise V2AError("off-screen rendering needs EGL or OSMesa (libEGL / libOSMesa not found); "
                   "install libegl1 or libosmesa6, or set MUJOCO_GL")


def select() -> str:
    """Set MUJOCO_GL/PYOPENGL_PLATFORM for a working backend and return its name.

    Works even when MuJoCo was imported first (it then bound the default GLFW
    backend, which needs a display): :func:`context_class` takes the chosen
    headless backend's context class directly.
    """
    global _chosen
    if _chosen:
        return _chosen
    want = os.environ.get("MUJOCO_GL", "egl").lower() or "egl"
    if want not in _LIBS:
        _chosen = want  # a windowed backend chosen on purpose (glfw, glx)
        return _chosen
    backend, note = choose(want)
    if note:
        print(note, file=sys.stderr)
    if "OpenGL" not in sys.modules:
        os.environ["PYOPENGL_PLATFORM"] = backend
    os.environ["MUJOCO_GL"] = backend
    _chosen = backend
    return backend


def context_class():
    """The GLContext class of the selected backend."""
    import importlib
    backend = select()
    if backend in _LIBS:
        return importlib.import_module(f"mujoco.{backend}").GLContext
    import mujoco
    return mujoco.GLContext


def context_error(exc: BaseException) -> Exception:
    """A one-line V2AError for a GL context that could not be created."""
    from engine.errors import V2AError
    first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
    return V2AError(f"cannot create an off-screen OpenGL context with MUJOCO_GL="
                    f"{os.environ.get('MUJOCO_GL', '')}: {first}; try MUJOCO_GL=egl or osmesa")
