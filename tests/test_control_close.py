"""Closing a lid over a part that was carried past the standing open lid.

hide_in's plan opens a pot, carries a part over it, puts it in and closes the lid.
The open lid of a 20 cm pot stands about 27 cm high at its hinge; a soda can carried
at the usual travel height (its bottom 25 cm up) swept into it and knocked it shut
before the can went in, so `close` then failed `already_closed` (paper preset test
scene 120, hide_in soda_can into pot1).  The held part now passes 3 cm over every
standing open lid.  The verdict is read from the simulated state (facts.done).
"""
from __future__ import annotations

import pytest

pytest.importorskip("mujoco")

from engine import planner
from engine.scene import from_record
from engine.world import World
from v2a_sim.control.verdict.rollout import rollout

POT = {"file": "pot1", "name": "pot", "category": "pot", "shape": "cylindrical", "size": "large",
       "material": "metal", "colour": "metallic", "3d_coords": [0.4124, -0.1732, 0.0],
       "orientation": [-0.61497, 0.0, 0.0, 0.788551], "bbox": [0.20418, 0.16488, 0.11076],
       "scale_factor": 0.6, "weight_gt": 1100, "weight": "heavy", "movability": "portable",
       "stackable": False, "stack_base": False, "pickupable": False}
CAN = {"file": "soda_can", "name": "soda can", "category": "soda_can", "shape": "cylindrical",
       "size": "medium-sized", "material": "metal", "colour": "brown", "3d_coords": [0.4849, 0.2809, 0.0],
       "orientation": [0.484898, 0.0, 0.0, 0.874571], "bbox": [0.04752, 0.0474, 0.08298],
       "scale_factor": 0.6, "weight_gt": 200, "weight": "light", "movability": "portable",
       "stackable": True, "stack_base": False, "pickupable": True}


@pytest.mark.slow
def test_hide_in_pot_carries_the_part_over_the_open_lid():
    rec = {"objects": [dict(POT), dict(CAN)]}
    w = World(from_record(rec))
    plan = planner.solve(w, "hide_in", [1, 0], {}).plan
    assert plan and plan[-1] == "close", plan
    out = rollout(rec, "hide_in", [1, 0], {}, plan)
    p = out["physical"]
    assert p["success"], p
    assert out["facts"]["lids_rad"][0] < 0.15  # shut over the can
    carry = [s for s in out["steps"] if s["token"] == "move::0"][-1]
    assert carry["tcp"][2] > 0.32  # the carry passed above the standing lid, not at the 0.30 m travel height


GLASS = {"file": "wine_glass2", "name": "wine glass", "category": "wine_glass", "shape": "irregularly shaped",
         "size": "medium-sized", "material": "glass", "colour": "transparent", "3d_coords": [0.577, -0.3126, 0.0],
         "orientation": [0.643184, 0.0, 0.0, 0.765712], "bbox": [0.02892, 0.02892, 0.13002], "scale_factor": 0.6,
         "weight_gt": 180, "weight": "light", "movability": "portable", "stackable": False, "stack_base": False,
         "pickupable": True}
MUG = {"file": "mug2", "name": "mug", "category": "mug", "shape": "cylindrical", "size": "medium-sized",
       "material": "ceramic", "colour": "black", "3d_coords": [0.4358, -0.2883, 0.0],
       "orientation": [0.136377, 0.0, 0.0, 0.990657], "bbox": [0.08094, 0.05622, 0.07188], "scale_factor": 0.6,
       "weight_gt": 160, "weight": "medium-weight", "movability": "portable", "stackable": True,
       "stack_base": False, "pickupable": True}


@pytest.mark.parametrize("inst", ["mug1", "mug2", "mug3", "pan1", "pan2"])
def test_cavity_centre_is_over_the_floor(inst):
    """geometry.cavity's centre lies over the cavity's floor, not on the wall or the handle: the pack's
    mugs and pans have their handle at -x, the procedural ones at +x (with the procedural rule on pack
    mug2 the centre fell on the wall top, 7.2 cm up, and a wine glass put in met the rim and fell out)."""
    from test_control_grasp import scene
    from v2a_sim.control.twin import geometry as geo
    from v2a_sim.control.twin.physics import new
    for yaw in (0.0, 2.87):
        ph = new(scene((inst, 0.45, 0.0, yaw)))
        c, r, floor, rim = geo.cavity(ph, 0)
        for dx, dy in ((0, 0), (0.5 * r, 0), (-0.5 * r, 0), (0, 0.5 * r), (0, -0.5 * r)):
            k, z = geo.ray_down(ph, (c[0] + dx, c[1] + dy), top=rim + 0.05)
            assert k == 0 and z < floor + 0.5 * (rim - floor), (inst, yaw, dx, dy, z, floor, rim)


@pytest.mark.slow
def test_put_a_wine_glass_in_a_mug():
    """The paper preset's test-0001296: a 13 cm wine glass put into pack mug2 stands on its floor."""
    rec = {"objects": [dict(GLASS), dict(MUG)]}
    plan = ["move::0", "move::down", "grasp::soft", "move::up", "move::1", "move::down", "release"]
    out = rollout(rec, "put_in", [0, 1], {}, plan)
    assert out["physical"]["success"], out["physical"]
