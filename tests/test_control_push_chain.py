"""Push mechanisms found on failed pushes of the paper test split: where a stroke off the centre line
starts, a pitched hand's rise before a chained push, and the back-off from a flat part.

Invariants: an off-centre stroke starts behind the farthest point of the part within the fingers'
width at its offset (not on a corner); a soda can pushed front, then left past a plate (the second push leans the hand,
the first pitched it) stays upright; flat parts are the ones the hand backs off from while leaning.
"""
from __future__ import annotations

import math
import random

import numpy as np
import pytest

from v2a_sim.sim.sampler import variant_object

# test-0003216's can and plate (the v4 paper dataset, test scene 338): pushed front, the can stood
# 5 cm ahead of a 30-degree pitched hand; the next push's rise levelled it on the way up, swung the
# fingertips 2.3 cm forward and knocked the can over
CAN = {"file": "soda_can", "name": "soda can", "category": "soda_can", "shape": "cylindrical",
       "size": "medium-sized", "material": "metal", "colour": "blue", "3d_coords": [0.6396, 0.0359, 0.0],
       "orientation": [-0.65102, 0.0, 0.0, 0.759061], "bbox": [0.04752, 0.0474, 0.08298], "scale_factor": 0.6,
       "weight_gt": 200, "weight": "light", "movability": "portable", "stackable": True, "stack_base": False,
       "pickupable": True}
PLATE = {"file": "plate1", "name": "plate", "category": "plate", "shape": "flat", "size": "medium-sized",
         "material": "ceramic", "colour": "white", "3d_coords": [0.6017, -0.1547, 0.0],
         "orientation": [-0.136157, 0.0, 0.0, 0.990687], "bbox": [0.14664, 0.14676, 0.01446],
         "scale_factor": 0.6, "weight_gt": 480, "weight": "medium-weight", "movability": "portable",
         "stackable": False, "stack_base": True, "pickupable": False}


def _one(key: str, yaw: float) -> dict:
    o = variant_object(random.Random(0), key)
    o["3d_coords"] = [0.48, 0.0, 0.0]
    o["orientation"] = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
    return {"objects": [o]}


def test_off_centre_strokes_start_behind_the_outline_there():
    """A part slanted to the push reaches farther back within the fingers' 34 mm than on the push
    line (a knife 16 degrees off: about 3.3 cm on its line, 7 cm within the face's width), and a
    stroke off the centre line starts PUSH_GAP behind the outline at its own offset: at the
    centre line's depth the pads came down on a turned baking tray's corner. Square to the knife's
    length ``trailing`` is half its width and never less than the ray on the line."""
    from v2a_sim.control.twin import geometry as geo
    from v2a_sim.control.poses import push_pose
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.poses.tipping import trailing
    ph = new(_one("knife1", math.radians(16)))
    c = ph.obj_pos(0)[:2]
    ex, ey = ph.scene.objects[0].bbox[:2]
    long_half, half_w = max(ex, ey) / 2, min(ex, ey) / 2
    for u in (np.array([0.0, -1.0]), np.array([0.0, 1.0])):  # along its length (local y)
        ray = geo.radius_towards(ph, 0, c - u)
        t = trailing(ph, 0, c, u)
        assert ray < 0.6 * long_half and t > 0.85 * long_half * math.cos(math.radians(16)), (ray, t)
        start = c - u * (ray + push_pose.PUSH_GAP)
        n = np.array([-u[1], u[0]])
        for o in (0.02, -0.02):
            s = start + n * o - u * push_pose.deeper_start(ph, 0, c, start, u, o)
            assert float((c - s) @ u) >= trailing(ph, 0, c, u, o) + push_pose.PUSH_GAP - 1e-9
    ph = new(_one("knife1", 0.0))
    c = ph.obj_pos(0)[:2]
    for u in (np.array([1.0, 0.0]), np.array([-1.0, 0.0])):
        assert trailing(ph, 0, c, u) == pytest.approx(half_w, abs=0.004)
        assert trailing(ph, 0, c, u) >= geo.radius_towards(ph, 0, c - u) - 1e-9


@pytest.mark.slow
def test_a_chained_push_after_a_pitched_one_keeps_the_can_upright():
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.verdict.rollout import rollout
    ph = new({"objects": [dict(CAN), dict(PLATE)]})
    out = rollout(ph, "push_dir", [0], {"direction": "left"}, ["move::0", "move::down", "move::front", "move::left"])
    steps = out["steps"][2:]
    assert steps[0]["ok"] and steps[0]["push"][0] != 0, steps[0]  # the first push pitched the hand
    assert all(s["ok"] for s in steps), steps
    assert ph.obj_up(0) > 0.95, ph.obj_up(0)


def test_flat_parts_are_the_ones_backed_off_from():
    """A fork or a tray leaning on the fingers drops back flat when they leave; a mug would fall over."""
    from v2a_sim.control.twin.physics import new
    from v2a_sim.control.poses.tipping import flat
    assert flat(new(_one("fork1", 0.0)), 0) and flat(new(_one("baking_tray1", 0.0)), 0)
    assert not flat(new(_one("mug2", 0.0)), 0) and not flat(new(_one("soda_can", 0.0)), 0)
