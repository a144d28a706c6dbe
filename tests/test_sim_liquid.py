"""The liquid column stands on the cavity axis the controllers use, on either mesh source."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from test_control_grasp import scene

from v2a_sim.control.twin import geometry as geo
from v2a_sim.control.twin.physics import new
from v2a_sim.sim import meshes

SOURCES = ["procedural"] + (["pack"] if meshes.pack_dir() is not None else [])


@pytest.mark.parametrize("source", SOURCES)
@pytest.mark.parametrize("inst", ["mug1", "mug2", "mug3", "bowl2", "glass1"])
@pytest.mark.parametrize("yaw", [0.0, 2.0])
def test_liquid_column_is_on_the_cavity_axis(inst, yaw, source):
    """A pack mug's handle is at -x, a procedural one's at +x: the liquid (its mass when filled)
    sits where geometry.cavity puts the opening, not in the handle's side."""
    ph = new(scene((inst, 0.5, 0.0, yaw)), source)
    body = ph.model.body(ph.twin.objects[0].liquid).id
    centre = geo.cavity(ph, 0)[0]
    assert np.linalg.norm(ph.data.xpos[body][:2] - centre) < 0.002
