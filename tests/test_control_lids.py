"""Physical open / close (v2a_sim/control/lids.py) on the twin's hinged lids.

Every lidded catalogue instance is opened and closed again by the arm, on both
mesh sources where the pack is present and with the container's hinge towards
and away from the robot; the engine's preconditions are mirrored; a rollout is
deterministic.
"""
from __future__ import annotations

import math
import random

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from engine import catalogue  # noqa: E402
from v2a_sim.control import lids  # noqa: E402
from v2a_sim.control.physics import new  # noqa: E402
from v2a_sim.control.rollout import physical  # noqa: E402
from v2a_sim.dataset.scenes import make_object  # noqa: E402
from v2a_sim.sim import meshes, objects  # noqa: E402

CAT = catalogue.load()
LIDDED = [(k, v) for k, inst in CAT.instances.items() if CAT.categories[inst["category"]]["lid"]
          for v in range(len(inst["variants"]))]
MODES = ["procedural"] + (["pack"] if meshes.pack_dir() is not None else [])
CYCLE = "move::0 move::down open move::up move::0 move::down close"
# The pack saucepan (pot2) tips over on its own at rest in the twin (up axis 0.89 after 0.4 s with the
# arm at home, before any lid motion), so nothing it does is a test of the lid.
TIPS_AT_REST = {("pot2", "pack")}


def scene(key, vi=0, x=0.5, y=0.0, yaw=0.0, extra=()):
    rng = random.Random(0)
    objs = [make_object(CAT, key, CAT.instances[key]["variants"][vi], rng, x, y, yaw)]
    objs += [make_object(CAT, k, CAT.instances[k]["variants"][v], rng, ox, oy, 0.0) for k, v, ox, oy in extra]
    return {"objects": objs}


def _cases():
    for key, vi in LIDDED:
        for mode in MODES:
            marks = [pytest.mark.xfail(strict=True, reason="the pack pot2 tips over at rest")] \
                if (key, mode) in TIPS_AT_REST else []
            for yaw in (0.0, math.pi):  # hinge towards the robot, and away from it
                yield pytest.param(key, vi, mode, yaw, marks=marks, id=f"{key}-{vi}-{mode}-{yaw:.1f}")


@pytest.mark.slow
@pytest.mark.parametrize("key,vi,mode,yaw", list(_cases()))
def test_open_then_close_turns_the_lid(key, vi, mode, yaw):
    ph = new(scene(key, vi, yaw=yaw + 0.3), mode)
    physical(ph, "move::0 move::down", "open", [0], {})
    before = ph.obj_pos(0)[:2]  # where move::down left it (a narrow one is straddled and may shift)
    v, steps, rig = physical(ph, "move::0 move::down open", "open", [0], {})  # same start: deterministic
    assert v.success, (v, steps[-1])
    assert ph.lid_angle(0) > lids.OPEN_RAD
    assert np.linalg.norm(ph.obj_pos(0)[:2] - before) < 0.025  # opening did not drag it away (measured <= 2.2 cm)
    v, steps, rig = physical(ph, CYCLE, "open", [0], {})  # the same from the start, then closed again
    assert v.error is None, (v, steps[-1])
    assert ph.lid_angle(0) < lids.CLOSED_RAD


def test_preconditions_mirror_the_engine():
    ph = new(scene("pot1", extra=[("mug1", 1, 0.5, 0.25)]), "procedural")
    assert physical(ph, "move::0 open", "open", [0], {})[0].error == "arm_up"
    assert physical(ph, "move::1 move::down open", "open", [1], {})[0].error == "no_lid"
    assert physical(ph, "move::0 move::down close", "open", [0], {})[0].error == "already_closed"
    v, steps, _ = physical(ph, "move::0 move::down open open", "open", [0], {})
    assert v.error == "already_open" and v.step == 3
    v, _, _ = physical(ph, "move::1 move::down grasp::soft move::up move::0 move::down open", "open", [0], {})
    assert v.error == "gripper_full"


def test_open_rollout_is_deterministic():
    rec = scene("kettle1", yaw=0.4)
    a, b = new(rec, "procedural"), new(rec, "procedural")
    physical(a, "move::0 move::down open", "open", [0], {})
    physical(b, "move::0 move::down open", "open", [0], {})
    assert np.max(np.abs(a.snapshot() - b.snapshot())) < 1e-9
    physical(a, "move::0 move::down open", "open", [0], {})  # the same twin again, after a reset
    assert np.max(np.abs(a.snapshot() - b.snapshot())) < 1e-9


def test_lid_parts_touch_only_the_arm_and_stop_past_vertical():
    ph = new(scene("pot1"), "procedural")
    m = ph.model
    for tag in ("l", "r"):
        g = m.geom(f"obj0_lid_lever_{tag}_collision")
        assert (int(g.contype[0]), int(g.conaffinity[0])) == (0, 2)  # meets the arm's contype 2 only
    hinge = m.joint("obj0_lid_hinge")
    assert hinge.range[1] == pytest.approx(objects.LID_OPEN_RAD) and math.pi / 2 < hinge.range[1] < 2.1
    assert hinge.damping[0] > 0
