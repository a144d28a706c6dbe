"""engine.scene builds SceneObjects without the frozen dataclass __init__: the
objects must be exactly what the constructor makes."""
import dataclasses
import random

from scenes import random_scene

from engine import scene


def test_scene_objects_equal_constructed_ones():
    rng = random.Random(7)
    for _ in range(20):
        for o in scene.from_record(random_scene(rng)).objects:
            vals = [getattr(o, f.name) for f in dataclasses.fields(o)]
            ref = scene.SceneObject(*vals)
            assert o == ref and hash(o) == hash(ref) and repr(o) == repr(ref)
            assert vars(o) == vars(ref) and list(vars(o)) == list(vars(ref))
