"""Touch measurements on open containers: the fingertip reaches the inner floor.

The reading there is not yet the material's friction (a curved floor and the hand body on the rim
bias the force ratio: 0.01-0.30 for a true 0.25), so these tests assert contact and a finite
reading only; docs/control.md lists it among the known limitations."""
from __future__ import annotations

import pytest

pytest.importorskip("mujoco")

from control_cases import recorded_scene
from test_control_grasp import run_plan, scene

from v2a_sim.control.twin.physics import new
from v2a_sim.sim import meshes



PROCEDURAL = meshes.mode() == "procedural" or meshes.pack_dir() is None
CASES = [(inst, x, y, yaw) for inst in ("bowl1", "bowl2", "glass5") for x, y, yaw in ((0.35, -0.12, 0.0), (0.55, 0.15,
                                                                                                           1.3))]
CASES[0] = pytest.param(*CASES[0], marks=pytest.mark.xfail(PROCEDURAL, strict=True, reason=(
    "procedural bowl1: the closing pad meets the inner wall first and the slide loses it")))


@pytest.mark.slow
@pytest.mark.parametrize("inst,x,y,yaw", CASES)
def test_roughness_inside_an_open_container_reads_its_friction(inst, x, y, yaw):
    """A bowl's top is a thin rim: the closed fingertip goes down the centre to the floor (pack
    bowl1's is 2.5 mm above the table, under the old 4 cm probing limit), then slides there."""
    rec = scene((inst, x, y, yaw, "large"))
    r = run_plan(rec, "measure_roughness", [0])
    assert r["physical"]["success"], r["physical"]
    got = [s["roughness"] for s in r["steps"] if "roughness" in s]
    assert got and 0.0 <= got[0] < 2.0


def _material_scene(inst: str, material: str) -> dict:
    import random
    from engine import catalogue
    from v2a_sim.sim.sampler import variant_object
    v = next(v for v in catalogue.load().instances[inst]["variants"] if v["material"] == material)
    o = variant_object(random.Random(0), inst)
    ext = catalogue.load().instances[inst]["extents"]
    o.update(material=material, colour="red" if v["colour"] == "palette" else v["colour"], scale_factor=0.6,
             bbox=[round(e * 0.6, 5) for e in ext], **{"3d_coords": [0.5, 0.0, 0.0], "orientation": [1, 0, 0, 0]})
    return {"objects": [o]}


@pytest.mark.slow
@pytest.mark.parametrize("inst,soft,hard", [("glass3", "plastic", "glass"), ("thermos2", "plastic", "metal")])
def test_stiffness_reads_the_stiffer_material_higher(inst, soft, hard):
    """The same part in two materials: the squeeze's slope is positive and the stiffer material's is
    higher (a two-sample slope read noise of either sign, -9e4 to 8e3 N/mm)."""
    got = []
    for material in (soft, hard):
        r = run_plan(_material_scene(inst, material), "measure_stiffness", [0])
        assert r["physical"]["success"], r["physical"]
        got.append(next(s["stiffness"] for s in r["steps"] if "stiffness" in s))
    assert 0 < got[0] < got[1], got


TEST_SCENE_371 = recorded_scene("test_control_measure.TEST_SCENE_371")
    # the paper preset's test scene 371 (catalogue v4)


@pytest.mark.slow
def test_weight_is_read_over_every_physics_step():
    """The rim pinch on the glass bowl1 rings at the 2 ms step's Nyquist rate, in phase with the
    8 ms control tick: the wrist force read at tick ends weighed it 302 g for 280 g (7.9 %,
    test-0003532); averaged over every physics step of the hold it reads within 1 %.  The probe
    that samples the steps leaves the motion as it was: the same seed gives the same state."""
    import numpy as np

    from v2a_sim.control.verdict.rollout import rollout
    plan = "move::3 move::down grasp::soft move::up measure::weight"
    out = rollout(new(TEST_SCENE_371), "measure_weight", [3], {}, plan)
    assert out["physical"]["success"], out["physical"]
    got = out["steps"][-1]
    assert abs(got["grams"] - got["true_grams"]) < 0.01 * got["true_grams"], got
    a, b = new(TEST_SCENE_371), new(TEST_SCENE_371)
    seen = []
    b.probe = lambda: seen.append(b.sim_time)
    a.step(25)
    b.step(25)
    assert len(seen) == 25 * 4
    assert np.array_equal(a.snapshot(), b.snapshot())
