"""The lowering keeps off what the engine says it must not touch (v2a_sim/control/primitives/lower.py).

The engine's rule: a neighbour farther than the 4 cm clearance from the object
the hand lowers at is never touched, whatever the plan lists in ``avoid``.  The
twin's objects carry parts the engine's footprints do not know (a lid's thumb
levers 2-5 cm beyond its side, a lid standing open above the hinge, a mug's
handle), so over randomised layouts where the engine lowers at a target
without any ``avoid`` (every neighbour beyond the clearance), the physical
lowering (and the grasp's closing fingers) must not touch a neighbour; and
the same after a lidded neighbour was opened first.  The layouts keep one
close neighbour (4-8 cm) and one farther off: with neighbours close on either
side of a part that can only be straddled one way, no yaw of a 20 cm hand
pointing down is clear, whatever the controller does.  Where the opening
itself fails (a lever end next to a neighbour, or out of reach) the lowering
after it is not tested (skipped, with the reason).
"""
from __future__ import annotations

import math
import random

import pytest

mujoco = pytest.importorskip("mujoco")

from engine import catalogue, checker
from engine.scene import from_record
from engine.world import World
from v2a_sim.control.twin.physics import new
from v2a_sim.control.verdict.rollout import physical
from v2a_sim.dataset.scenes import make_object

CAT = catalogue.load()
TARGETS = ["mug1", "mug2", "soda_can", "thermos1", "glass2", "wine_glass1"]
LIDDED = ["pot1", "kettle1", "food_box1", "thermos1"]
TALL = ["coffee_maker1", "thermos1", "kettle1"]


def _layout(seed: int, lidded_first: bool):
    """(scene record, plan): a target (index 0), a lidded neighbour (1) 4-8 cm from it and a tall or
    lidded one (2) more than 12 cm away (the 20 cm hand can always turn away from one close
    neighbour; two on either side can leave no yaw at all), all beyond the engine's clearance
    from each other and where the arm reaches a lid's lever; None when 400 draws found none."""
    rng = random.Random(seed)
    keys = [rng.choice(TARGETS), rng.choice(LIDDED), rng.choice(TALL + LIDDED)]
    for _ in range(400):
        objs, x, y = [], 0.5 + rng.uniform(-0.06, 0.06), rng.uniform(-0.15, 0.15)
        for k, key in enumerate(keys):
            inst = CAT.instances[key]
            v = inst["variants"][rng.randrange(len(inst["variants"]))]
            half = max(inst["extents"][:2]) * CAT.scale(v["scale"]) / 2  # centre distances near the wanted gaps
            reach = half + max(CAT.instances[keys[0]]["extents"][:2]) * 0.3
            d = (0.0, reach + rng.uniform(0.05, 0.08), reach + rng.uniform(0.13, 0.2))[k]
            a = rng.uniform(0, 2 * math.pi)
            yaw = rng.uniform(0, 2 * math.pi)
            objs.append(make_object(CAT, key, v, rng, x + d * math.cos(a), y + d * math.sin(a), yaw))
        rec = {"objects": objs}
        sc = from_record(rec)
        w = World(sc)
        plan = ("move::1 move::down open move::up " if lidded_first else "") + \
            f"move::0 move::down grasp::{sc.objects[0].aff.grip}"
        ops = [(op, arg) for op, arg, _ in checker.parse_tokens(plan.split(), w.n)]
        near = 0.38 <= objs[1]["3d_coords"][0] <= 0.65 and abs(objs[1]["3d_coords"][1]) < 0.28
        if near and checker.run(w, ops)[2] is None and _spread(w, 0.04) and _gap(w, 0, 1) < 0.08 \
                and _gap(w, 0, 2) > 0.12:
            return rec, plan  # the engine takes it without any avoid: every neighbour is beyond the clearance
    return None


def _gap(w, i: int, j: int) -> float:
    s = w.initial
    return w.gap(("fp", i), w.fp(i, s.pos[i], s.yaw[i]), j, s)


def _spread(w, gap: float) -> bool:
    """Every pair of objects at least ``gap`` apart (engine footprints), and all in the workspace."""
    s = w.initial
    for i in range(w.n):
        if not w.in_reach(s.pos[i]):
            return False
        fp = w.fp(i, s.pos[i], s.yaw[i])
        if any(w.gap(("fp", i), fp, j, s) < gap for j in range(w.n) if j != i):
            return False
    return True


def _touched(rec, plan):
    """(error, step token) of the rollout's first failure, None when it ran through."""
    v, _, _ = physical(new(rec), plan, "pick_up", [0], {})
    return (v.error, v.token) if v.error else None


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(16))
def test_lowering_touches_no_neighbour_beyond_the_clearance(seed):
    made = _layout(seed, lidded_first=False)
    assert made is not None, "no layout drawn"
    rec, plan = made
    out = _touched(rec, plan)
    assert out is None or out[0] != "touched", (out, [o["file"] for o in rec["objects"]])


@pytest.mark.slow
@pytest.mark.parametrize("seed", range(100, 112))
def test_lowering_next_to_an_opened_lid_touches_nothing(seed):
    made = _layout(seed, lidded_first=True)
    assert made is not None, "no layout drawn"
    rec, plan = made
    out = _touched(rec, plan)
    if out is not None and out[1] == "open":
        pytest.skip(f"the neighbour's lid did not open here ({out[0]})")
    assert out is None or out[0] != "touched", (out, [o["file"] for o in rec["objects"]])
