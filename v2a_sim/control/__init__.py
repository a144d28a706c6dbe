"""Physical controllers for the V2A primitives and physical verdicts (issue 6).

Import is light; MuJoCo is imported by the submodules.
- :mod:`.physics`   the simulated twin with named read-outs
- :mod:`.ik`        damped-least-squares IK of the tcp site
- :mod:`.rig`       motion with contact monitoring and per-primitive time limits
- :mod:`.moves`, :mod:`.push`, :mod:`.hands`, :mod:`.held`, :mod:`.appliances`, :mod:`.measure`,
  :mod:`.lids`  one controller per primitive (docs/control.md lists their helper modules)
- :mod:`.registry`  ``CONTROLLERS`` keyed by the engine's op names
- :mod:`.facts`     the 22 tasks' "done" read from the simulated state
- :mod:`.rollout`   a plan rolled out beside the symbolic verdict
"""
from __future__ import annotations

import sys
import types


def rollout(*a, **kw):
    from .rollout import rollout as _rollout
    return _rollout(*a, **kw)


# The names the rest of the package uses (evaluation, backends, commands): thin and lazy, so that
# importing the package stays light and the modules behind them can move.
def new_physics(scene):
    """A :class:`.physics.Physics` of a scene record (or file, or twin)."""
    from .physics import new
    return new(scene)


def Recorder(*a, **kw):  # noqa: N802 (a class behind a lazy name)
    from .video import Recorder as _Recorder
    return _Recorder(*a, **kw)


def write_video(frames, path, fps=None):
    from .video import FPS, write
    return write(frames, path, FPS if fps is None else fps)


def load_split(data, split):
    from .compare import load_split as _f
    return _f(data, split)


def corruptions(plan, key, k):
    from .compare import corruptions as _f
    return _f(plan, key, k)


def jobs(*a, **kw):
    from .compare import jobs as _f
    return _f(*a, **kw)


def run_job(args):
    from .compare import run_job as _f
    return _f(args)


def sweep(*a, **kw):
    from .compare import sweep as _f
    return _f(*a, **kw)


def report(*a, **kw):
    from .compare import report as _f
    return _f(*a, **kw)


def markdown(*a, **kw):
    from .compare import markdown as _f
    return _f(*a, **kw)


class _Package(types.ModuleType):
    """Keeps the function ``rollout`` when the submodule of that name is imported (the import
    system sets ``control.rollout`` to the module, and ``control.rollout(...)`` stopped working)."""

    def __setattr__(self, name, value):
        if name == "rollout" and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package

__all__ = ["rollout", "new_physics", "Recorder", "write_video", "load_split", "corruptions", "jobs", "run_job",
           "sweep", "report", "markdown"]
