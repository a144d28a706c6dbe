"""Regenerate ``assets/catalogue.json`` from the SHOP-VRB pack.

The catalogue is the project's own file: the category affordance table and
the material rules are written here by hand (see ``docs/engine.md`` for the
physical reason of each), the per-instance attributes, weights and nominal
mesh extents are read from the pack once and stored, so that the project runs
without the pack. Run: ``python tools/make_catalogue.py [PACK_DIR]``.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from engine.assets import asset
from v2a_sim.files import atomic_write

# Per material: whether it breaks when dropped, and the hidden measurable
# values. stiffness in N/mm (squeeze force per finger travel), roughness as
# the Coulomb friction coefficient, elasticity as the coefficient of
# restitution of a short press.
MATERIALS = {
    "glass":   {"fragile": True,  "stiffness": 900.0, "roughness": 0.25, "elasticity": 0.05, "density_hint": 2500},
    "ceramic": {"fragile": True,  "stiffness": 700.0, "roughness": 0.45, "elasticity": 0.08, "density_hint": 2300},
    "metal":   {"fragile": False, "stiffness": 1500.0, "roughness": 0.35, "elasticity": 0.30, "density_hint": 7800},
    "plastic": {"fragile": False, "stiffness": 40.0,  "roughness": 0.50, "elasticity": 0.45, "density_hint": 1100},
    "rubber":  {"fragile": False, "stiffness": 4.0,   "roughness": 0.90, "elasticity": 0.75, "density_hint": 1200},
    "wooden":  {"fragile": False, "stiffness": 300.0, "roughness": 0.60, "elasticity": 0.20, "density_hint": 700},
}

# container: something can be put inside; lid: a lid on a hinge;
# opening/depth: the inner opening as a share of the smaller horizontal
# extent and the inner depth as a share of the height (the fit rule).
_C = dict(container=False, lid=False, fillable=False, powered=False, heater=False,
          moving_parts=False, opening=0.0, depth=0.0)
CATEGORIES = {
    "baking_tray":    dict(_C),
    "blender":        dict(_C, container=True, fillable=True, powered=True, moving_parts=True, opening=0.8, depth=0.9),
    "bowl":           dict(_C, container=True, fillable=True, opening=0.8, depth=0.85),
    "chopping_board": dict(_C),
    "coffee_maker":   dict(_C, fillable=True, powered=True, heater=True),
    "food_box":       dict(_C, container=True, lid=True, moving_parts=True, opening=0.9, depth=0.9),
    "fork":           dict(_C),
    "glass":          dict(_C, container=True, fillable=True, opening=0.85, depth=0.9),
    "kettle":         dict(_C, container=True, lid=True, fillable=True, opening=0.5, depth=0.8),
    "knife":          dict(_C),
    "mug":            dict(_C, container=True, fillable=True, opening=0.6, depth=0.9),
    "pan":            dict(_C),
    "plate":          dict(_C),
    "pot":            dict(_C, container=True, lid=True, fillable=True, opening=0.9, depth=0.9),
    "scissors":       dict(_C, moving_parts=True),
    "soda_can":       dict(_C, moving_parts=True),
    "spoon":          dict(_C),
    "thermos":        dict(_C, container=True, lid=True, fillable=True, opening=0.7, depth=0.95),
    "toaster":        dict(_C, powered=True, heater=True),
    "wine_glass":     dict(_C, container=True, fillable=True, opening=0.7, depth=0.4),
}

# Attribute-variant rules, applied in order after the category and material
# values: the metallic kettle is the electric one (SHOP-VRB textual table).
RULES = [
    {"when": {"category": "kettle", "colour": "metallic"}, "set": {"powered": True, "heater": True}},
]

# Instance facts the category does not carry: the opening a held object passes, as a fraction
# of the narrow side (pack blender1 is a stand mixer: its head covers the bowl from above).
OPENING_FRACTION = {"blender1": 0.0}

# The benchmark split uses instances never seen elsewhere: the last pack
# instance of each category with two or more, plus procedural instances.
BENCHMARK = {"baking_tray2", "blender2", "bowl3", "chopping_board3", "coffee_maker2", "food_box2",
             "fork2", "glass5", "kettle2", "knife2", "mug3", "pan2", "plate2", "pot2",
             "scissors2", "spoon2", "thermos2", "toaster2", "wine_glass3"}

# Instances the pack lacks, built only procedurally (the benchmark's soda can).
PROCEDURAL_ONLY = {
    "soda_can2": {"base": "soda_can", "extents": [0.066, 0.066, 0.190], "weight_g": 250,
                  "colour1": "all plastic", "change_colour1": True},
}

CONSTANTS = {
    "scale_large": 0.6,
    "scale_small": 0.45,
    "gripper_clearance_m": 0.04,
    "gripper_max_opening_m": 0.08,
    "gripper_grasp_width_m": 0.075,
    "squeeze_min_height_m": 0.015,
    "push_step_m": 0.10,
    "push_gain_m": 0.02,
    "finger_thickness_m": 0.017,
    "fragile_impact_mps": 1.2,
    "fit_margin": 1.0,
    "workspace_x_m": [0.20, 0.75],
    "workspace_y_m": [-0.40, 0.40],
    "mass_scaling_exponent": 2,
}


def _instance(key: str, props: dict, weights: dict, extents: list[float]) -> dict:
    w = weights[key]
    return {
        "category": key.rstrip("0123456789") or key,
        "name": props["name"],
        "shape": props["shape"],
        "movability": props["movability"],
        "weight_class": props["weight"],
        "weight_g": w["weight_gt_mean"],
        "stackable": w["stackable"],
        "stack_base": w["stack_base"],
        "pickupable": w["pickupable"],
        "variants": _variants(props),
        "extents": [round(v, 4) for v in extents],
        "split": "benchmark" if key in BENCHMARK else "train",
        "mesh": "pack",
    }


def _variants(p: dict) -> list[dict]:
    """Each allowed (material, colour, size) variant of an instance."""
    out = []
    mats = [("1", p["material1"], p["color1"], p["change_color1"])]
    if p["change_material"]:
        mats.append(("2", p["material2"], p["color2"], p["change_color2"]))
    sizes = [(p["size1"], "large")]
    if p["change_size"]:
        sizes.append((p["size2"], "small"))
    for _, mat, col, change in mats:
        for size, scale in sizes:
            out.append({"material": mat, "colour": "palette" if change else col,
                        "size": size, "scale": scale})
    return out


def main(pack: Path) -> None:
    import trimesh  # only the regeneration script needs it

    props = json.loads((pack / "object_properties.json").read_text())
    weights = json.loads((pack / "object_properties_with_weights.json").read_text())
    render = json.loads((pack / "render_properties.json").read_text())
    instances = {}
    for key in sorted(props):
        mesh = trimesh.load(pack / "meshes" / key / "simple_mesh.stl")
        instances[key] = _instance(key, props[key], weights, list(mesh.extents))
        if key in OPENING_FRACTION:
            instances[key]["opening_fraction"] = OPENING_FRACTION[key]
    for key, spec in PROCEDURAL_ONLY.items():
        base = dict(instances[spec["base"]])
        base.update(extents=spec["extents"], weight_g=spec["weight_g"], split="benchmark",
                    mesh="procedural")
        instances[key] = base
    doc = {
        "version": 4,
        "about": "V2A-Sim object catalogue: the one source of every affordance. "
                 "Regenerate with tools/make_catalogue.py; rules explained in docs/engine.md.",
        "constants": CONSTANTS,
        "palette": render["colors"],
        "materials": MATERIALS,
        "categories": CATEGORIES,
        "rules": RULES,
        "instances": instances,
    }
    out = asset("catalogue.json")
    atomic_write(out, json.dumps(doc, indent=1, sort_keys=False) + "\n")
    print(f"wrote {out} with {len(instances)} instances")


if __name__ == "__main__":
    main(Path(sys.argv[1] if len(sys.argv) > 1 else ROOT.parent / "shared" / "shop_vrb"))
