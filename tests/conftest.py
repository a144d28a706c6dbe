import os
import random
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))
os.environ.setdefault("MUJOCO_GL", "egl")

from scenes import random_scene

from engine import scene as scene_mod
from engine.world import World


def obj(file, x, y, yaw_q=(1.0, 0.0, 0.0, 0.0), **kw):
    """A scene object by instance key at (x, y); the engine fills bbox from the catalogue."""
    from engine import catalogue
    inst = catalogue.load().instances[file]
    v = inst["variants"][0]
    d = {"file": file, "name": inst["name"], "shape": inst["shape"], "size": v["size"],
         "material": v["material"], "colour": "red" if v["colour"] == "palette" else v["colour"],
         "3d_coords": [x, y, 0.0], "orientation": list(yaw_q), "scale_factor": 0.6}
    d.update(kw)
    return d


def make_world(*objects) -> World:
    return World(scene_mod.from_record({"objects": list(objects)}))


@pytest.fixture
def kitchen() -> World:
    """0 mug (fragile, soft grip), 1 pot (lid), 2 metallic kettle (powered heater),
    3 spoon (attach), 4 plate (stack base, attach), far enough apart to need no avoids."""
    return make_world(obj("mug1", 0.30, -0.25), obj("pot1", 0.55, -0.20), obj("kettle2", 0.35, 0.20),
                      obj("spoon1", 0.66, 0.20), obj("plate1", 0.52, 0.00))


@pytest.fixture
def kitchen_tall() -> World:
    """The kitchen with a thermos (hard grip, liftable) where the pot stands: the pot is wider
    than the fingers close and has a lid over its rim, so it cannot be lifted."""
    return make_world(obj("mug1", 0.30, -0.25), obj("thermos1", 0.55, -0.20), obj("kettle2", 0.35, 0.20),
                      obj("spoon1", 0.66, 0.20), obj("plate1", 0.52, 0.00))


@pytest.fixture
def random_worlds():
    rng = random.Random(1234)
    return [World(scene_mod.from_record(random_scene(rng, tight=k % 2 == 0))) for k in range(40)]
