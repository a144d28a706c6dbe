"""Physical controllers for the V2A primitives and physical verdicts (docs/control.md).

Layers, each importing only those before it: ``errors``, ``constants``, ``registry`` ->
``twin`` (MuJoCo read-outs, IK, kinematic checks) -> ``motion`` (the rig) -> ``poses`` (pose
searches, never moving the arm) -> ``primitives`` (one controller per engine primitive) ->
``verdict`` (task facts, rollout, compare sweep, video).

Import is light: the names below are loaded on first use (MuJoCo comes with them).
"""
from __future__ import annotations

import importlib

_EXPORTS = {
    "rollout": ("verdict.rollout", "rollout"),
    "physical": ("verdict.rollout", "physical"),
    "new_physics": ("twin.physics", "new"),
    "reused_physics": ("twin.physics", "reused"),
    "Physics": ("twin.physics", "Physics"),
    "Recorder": ("verdict.video", "Recorder"),
    "write_video": ("verdict.video", "write"),
    "sweep": ("verdict.compare", "sweep"),
    "report": ("verdict.compare", "report"),
    "markdown": ("verdict.compare", "markdown"),
    "load_split": ("verdict.compare", "load_split"),
    "corruptions": ("verdict.compare", "corruptions"),
    "jobs": ("verdict.compare", "jobs"),
    "run_job": ("verdict.compare", "run_job"),
    "CONTROLLERS": ("primitives", "CONTROLLERS"),
    "DONE": ("verdict.facts", "DONE"),
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    mod, attr = _EXPORTS[name]
    value = getattr(importlib.import_module(f"{__name__}.{mod}"), attr)
    globals()[name] = value
    return value
