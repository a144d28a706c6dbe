"""Invariants of the catalogue: the one file that decides every affordance."""
import pytest

from engine import catalogue
from engine.catalogue import FLAT_SHAPES

CAT = catalogue.load()


def test_all_categories_and_instances():
    assert len(CAT.categories) == 20
    pack = [k for k, v in CAT.instances.items() if v["mesh"] == "pack"]
    assert len(pack) == 46
    assert {v["category"] for v in CAT.instances.values()} == set(CAT.categories)


def test_benchmark_split_has_every_category_and_no_shared_instance():
    train = {v["category"] for v in CAT.instances.values() if v["split"] == "train"}
    bench = {v["category"] for v in CAT.instances.values() if v["split"] == "benchmark"}
    assert train == bench == set(CAT.categories)


def _all_affordances():
    for key, inst in sorted(CAT.instances.items()):
        for v in inst["variants"]:
            scale = CAT.scale(v["scale"])
            colour = "red" if v["colour"] == "palette" else v["colour"]
            yield key, inst, v, catalogue.derive(
                CAT, category=inst["category"], shape=inst["shape"], material=v["material"],
                colour=colour, extents=[e * scale for e in inst["extents"]],
                movability=inst["movability"], stackable=inst["stackable"],
                stack_base=inst["stack_base"], weight_g=inst["weight_g"], scale=scale,
                opening_fraction=inst.get("opening_fraction"))


@pytest.mark.parametrize("key,inst,variant,aff", list(_all_affordances()))
def test_affordance_rules(key, inst, variant, aff):
    scale = CAT.scale(variant["scale"])
    narrow = min(inst["extents"][:2]) * scale
    holdable = aff.grip == "attach" or narrow <= CAT.constants["gripper_grasp_width_m"] \
        or (aff.container and not aff.lid)
    assert aff.liftable == (inst["movability"] == "portable" and holdable)
    if inst["shape"] in FLAT_SHAPES:
        assert aff.grip == "attach"
    elif aff.fragile:
        assert aff.grip in ("soft", "attach")
    else:
        assert aff.grip in ("hard", "attach")
    assert aff.fragile == (variant["material"] in ("glass", "ceramic"))
    assert aff.heater <= aff.powered or inst["category"] == "kettle"
    assert (aff.opening > 0) == (aff.container and inst.get("opening_fraction", 1.0) > 0)
    assert aff.lid <= aff.container
    assert aff.mass_g > 0 and aff.stiffness > 0 and 0 < aff.elasticity < 1


def test_fingers_lift_only_what_they_close_across_or_a_rim():
    """The size rule: a portable object wider than the fingers close, with no open rim and no
    suction face (pot1, food_box1, pan1), cannot be lifted; one that fits can."""
    affs = {(k, v["scale"]): a for k, i, v, a in _all_affordances()}
    assert not affs[("pot1", "large")].liftable and not affs[("food_box1", "large")].liftable
    assert affs[("bowl2", "large")].liftable  # lidless: the fingers take its rim
    assert affs[("glass3", "large")].liftable and affs[("plate1", "large")].grip == "attach"


def test_the_stand_mixer_takes_nothing_from_above():
    affs = {k: a for k, i, v, a in _all_affordances()}
    assert affs["blender1"].container and affs["blender1"].opening == 0.0
    assert affs["blender2"].opening > 0.05


def test_rubber_variant_is_not_fragile():
    rubber = [a for k, i, v, a in _all_affordances() if v["material"] == "rubber"]
    assert rubber and not any(a.fragile for a in rubber)


def test_only_the_metallic_kettle_is_electric():
    kettles = {k: a for k, i, v, a in _all_affordances() if i["category"] == "kettle"}
    assert kettles["kettle2"].powered and kettles["kettle2"].heater
    assert not kettles["kettle1"].powered


def test_unknown_category_lists_the_choices():
    with pytest.raises(catalogue.CatalogueError, match="valid: baking_tray"):
        catalogue.derive(CAT, category="teapot", shape="", material="metal", colour="red",
                         extents=(0.1, 0.1, 0.1), movability="portable", stackable=False,
                         stack_base=False, weight_g=1, scale=0.6)
