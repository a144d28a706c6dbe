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


def rollout(*a, **kw):
    from .rollout import rollout as _rollout
    return _rollout(*a, **kw)


__all__ = ["rollout"]
