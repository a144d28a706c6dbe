"""Grasps and appliance parts that the twin's geometry allows: exposed buttons, side handles, yaw."""
from __future__ import annotations

import math
import random

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from v2a_sim.control.physics import new  # noqa: E402
from v2a_sim.control.rollout import rollout  # noqa: E402
from v2a_sim.sim import meshes, objects  # noqa: E402
from v2a_sim.sim.sampler import variant_object  # noqa: E402

SCALE = {"large": 0.6, "small": 0.45}
needs_pack = pytest.mark.skipif(meshes.pack_dir() is None, reason="needs the SHOP-VRB pack")


def scene(*placed, seed: int = 0) -> dict:
    """A scene record of (instance, x, y, yaw[, scale label]) objects."""
    rng = random.Random(seed)
    objs = []
    for inst, x, y, yaw, *scale in placed:
        for _ in range(100):
            o = variant_object(rng, inst)
            if not scale or abs(o["scale_factor"] - SCALE[scale[0]]) < 1e-9:
                break
        o["3d_coords"] = [x, y, 0.0]
        o["orientation"] = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
        objs.append(o)
    return {"objects": objs}


@needs_pack
def test_stand_mixer_button_is_on_its_top_surface():
    """The pack's blender1 is a stand mixer: its column stands under the motor head, so the
    button goes onto the top surface, where nothing stands above it."""
    rec = scene(("blender1", 0.45, 0.0, 0.0))
    ph = new(rec)
    o = ph.scene.objects[0]
    ms = meshes.for_object(o)
    spot = objects.button_pos(o, ms)
    assert spot != [0.0, 0.38 * o.bbox[1], 0.3 * o.bbox[2]]
    ring = [(spot[0] + 0.02 * math.cos(a), spot[1] + 0.02 * math.sin(a)) for a in np.linspace(0, 6, 8)]
    assert objects.top_heights(ms.hulls, [spot[:2], *ring]).max() <= spot[2] + 0.005


@needs_pack
def test_turn_on_the_pack_blender_from_above():
    r = rollout(scene(("blender1", 0.45, 0.05, 0.3)), "turn_on", [0], {}, "move::0 move::down press_button")
    assert r["physical"]["success"], r["physical"]


def test_top_heights_of_a_box():
    from v2a_sim.sim import procedural
    v, f = procedural.box(-0.05, 0.05, -0.02, 0.02, 0.0, 0.1)
    hz = objects.top_heights([meshes.Part(v, f)], [(0, 0), (0.049, 0.019), (0.06, 0), (0, 0.03)])
    assert np.allclose(hz, [0.1, 0.1, -1, -1])
