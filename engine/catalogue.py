"""The object catalogue: the one place that decides an affordance.

``assets/catalogue.json`` holds, per SHOP-VRB category, what the object is
(container, lid, fillable, powered, heater, moving parts, inner opening),
per material whether it is fragile and its hidden measurable values, and per
instance the visible attributes, the weight and the nominal mesh extents.
:func:`derive` turns one object's attributes into its :class:`Affordances`.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from .assets import asset
from .errors import CatalogueError, choices

FLAT_SHAPES = frozenset({"flat", "long and thin shaped"})


@dataclass(frozen=True)
class Affordances:
    """What the arm can do with one object, and its hidden measurable values."""

    liftable: bool
    grip: str  # "soft" | "hard" | "attach"
    fragile: bool
    container: bool
    lid: bool
    fillable: bool
    powered: bool
    heater: bool
    stackable: bool
    stack_base: bool
    squeezable: bool
    moving_parts: bool
    opening: float  # inner opening, metres (0 when not a container)
    depth: float  # inner depth, metres
    mass_g: float
    stiffness: float
    roughness: float
    elasticity: float


@dataclass(frozen=True, eq=False)  # hashed by identity: one per process
class Catalogue:
    constants: dict
    palette: dict
    materials: dict
    categories: dict
    rules: tuple
    instances: dict
    version: int = 1  # the catalogue file's version: datasets record it (see dataset.pipeline.config)

    def instance(self, key: str) -> dict:
        try:
            return self.instances[key]
        except KeyError:
            raise CatalogueError(
                f"unknown object file {key!r}; valid: {choices(sorted(self.instances))}") from None

    def scale(self, label: str) -> float:
        return self.constants["scale_large" if label == "large" else "scale_small"]

    def attribute_values(self, name_field: str = "name") -> dict:
        """attribute -> sorted tuple of every value an instance variant can show.

        ``name_field`` picks what names an object: the display ``name`` or the
        ``category`` key. Colour ``palette`` stands for the palette's colours.
        """
        vals = {a: set() for a in ("name", "shape", "size", "material", "colour", "weight", "movability")}
        for inst in self.instances.values():
            vals["name"].add(inst[name_field])
            vals["shape"].add(inst["shape"])
            vals["movability"].add(inst["movability"])
            vals["weight"].add(inst["weight_class"])
            for v in inst["variants"]:
                vals["material"].add(v["material"])
                vals["size"].add(v["size"])
                vals["colour"].update(self.palette if v["colour"] == "palette" else [v["colour"]])
        return {a: tuple(sorted(v)) for a, v in vals.items()}


@cache
def load(path: str | None = None) -> Catalogue:
    """Read the catalogue (cached; the file is read once per process)."""
    p = Path(path) if path else asset("catalogue.json")
    try:
        doc = json.loads(p.read_text())
    except (OSError, ValueError) as exc:
        raise CatalogueError(f"cannot read catalogue {p}: {exc}") from None
    return Catalogue(doc["constants"], doc["palette"], doc["materials"], doc["categories"],
                     tuple(doc["rules"]), doc["instances"], int(doc.get("version", 1)))


def derive(cat: Catalogue, *, category: str, shape: str, material: str, colour: str, extents,
           movability: str, stackable: bool, stack_base: bool, weight_g: float,
           scale: float, opening_fraction: float | None = None) -> Affordances:
    """Affordances of one object from its attributes and scaled extents (metres).

    Lifting needs a portable object the hand can hold: suction (``attach``), or fingers that
    close across it (its narrow side at most ``gripper_grasp_width_m``), or an open rim the
    fingers straddle (a lidless container). ``opening_fraction`` is an instance's own opening
    (a stand mixer whose head covers its bowl from above has 0), else the category's.
    """
    if category not in cat.categories:
        raise CatalogueError(f"unknown category {category!r}; valid: {choices(sorted(cat.categories))}")
    if material not in cat.materials:
        raise CatalogueError(f"unknown material {material!r}; valid: {choices(sorted(cat.materials))}")
    c = dict(cat.categories[category])
    for rule in cat.rules:
        when = rule["when"]
        if when.get("category", category) == category and when.get("colour", colour) == colour \
                and when.get("material", material) == material:
            c.update(rule["set"])
    m = cat.materials[material]
    k = cat.constants
    ex, ey, ez = (float(v) for v in extents)
    thin = ez < k["squeeze_min_height_m"]
    fragile = bool(m["fragile"])
    grip = "attach" if (thin or shape in FLAT_SHAPES) else ("soft" if fragile else "hard")
    mass = weight_g * (scale / k["scale_large"]) ** k["mass_scaling_exponent"]
    holdable = grip == "attach" or min(ex, ey) <= k["gripper_grasp_width_m"] or (c["container"] and not c["lid"])
    frac = c["opening"] if opening_fraction is None else float(opening_fraction)
    return Affordances(
        liftable=movability == "portable" and holdable, grip=grip, fragile=fragile,
        container=c["container"], lid=c["lid"], fillable=c["fillable"], powered=c["powered"],
        heater=c["heater"], stackable=bool(stackable), stack_base=bool(stack_base),
        squeezable=(min(ex, ey) <= k["gripper_max_opening_m"] and not thin),
        moving_parts=c["moving_parts"], opening=frac * min(ex, ey),
        depth=c["depth"] * ez, mass_g=round(mass, 3), stiffness=m["stiffness"],
        roughness=m["roughness"], elasticity=m["elasticity"])

