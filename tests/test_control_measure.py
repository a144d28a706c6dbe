"""Touch measurements on open containers: the fingertip reaches the inner floor.

The reading there is not yet the material's friction (a curved floor and the hand body on the rim
bias the force ratio: 0.01-0.30 for a true 0.25), so these tests assert contact and a finite
reading only; docs/control.md lists it among the known limitations."""
from __future__ import annotations

import pytest

pytest.importorskip("mujoco")

from test_control_grasp import _run, scene  # noqa: E402



@pytest.mark.slow
@pytest.mark.parametrize("inst", ["bowl1", "bowl2", "glass5"])
@pytest.mark.parametrize("x,y,yaw", [(0.35, -0.12, 0.0), (0.55, 0.15, 1.3)])
def test_roughness_inside_an_open_container_reads_its_friction(inst, x, y, yaw):
    """A bowl's top is a thin rim: the closed fingertip goes down the centre to the floor (pack
    bowl1's is 2.5 mm above the table, under the old 4 cm probing limit), then slides there."""
    rec = scene((inst, x, y, yaw, "large"))
    r = _run(rec, "measure_roughness", [0])
    assert r["physical"]["success"], r["physical"]
    got = [s["roughness"] for s in r["steps"] if "roughness" in s]
    assert got and 0.0 <= got[0] < 2.0
