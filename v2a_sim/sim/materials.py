"""Per-material contact physics and per-colour looks of the twin's objects.

The catalogue's hidden values become MuJoCo contact parameters, so the
measuring primitives read physical quantities:
- roughness  -> sliding friction coefficient mu (object geoms have priority 1,
  so contacts with the table, fingers and suction cup use the object's mu);
- stiffness  -> contact stiffness, log-linear from 2e3 (rubber, 4) to 1e5
  (metal, 1500), realised through the solref time constant; MuJoCo's contact
  stiffness is per unit effective mass, so a soft part lighter than M_REF_KG
  gets k x M_REF_KG / mass (the give in N per mm of a 1 kg part of its
  material), its time constant no shorter than TC_SOFT;
- elasticity -> damping ratio 1 - 0.7 * elasticity (rubber bounces, glass not).
"""
from __future__ import annotations

import math
from typing import NamedTuple

STIFF_LO, STIFF_HI = 4.0, 1500.0
K_SOFT, K_HARD = 2.0e3, 1.0e5  # MuJoCo contact stiffness (per unit effective mass)
TC_MIN = 0.004  # twice the 2 ms step: MuJoCo's stable minimum time constant
# MuJoCo's solref stiffness is an acceleration per metre (per unit effective mass): under the same
# squeeze a 180 g plastic wine glass sank 1-2 mm into a pad (and pivoted out of the pads' edges in a
# flip) where a 1.5 kg plastic toaster sinks 0.08 mm.  The catalogue's stiffness is the material's,
# so soft parts (time constant above TC_SOFT) lighter than M_REF_KG get k x M_REF_KG / mass (the N/mm
# of a 1 kg part of their material), the time constant no shorter than TC_SOFT: glass, ceramic and metal
# sit at TC_MIN and wood at 0.0066 already: scaled rubber and plastic stay the softest (ordering kept).
# Heavier parts keep k (not softened: their grips, pushes and lids were tuned on it).
M_REF_KG = 1.0
TC_SOFT = 0.008  # 2 x TC_MIN, above wood (0.0066): only rubber and plastic parts are scaled
SOLIMP = (0.9, 0.95, 0.001, 0.5, 2.0)
NAMED_RGB = {"black": (25, 25, 28), "white": (235, 235, 232), "gray": (128, 128, 132),
             "metallic": (185, 188, 195), "transparent": (205, 225, 240)}
MATERIAL_LOOK = {  # specular, shininess, reflectance, alpha
    "glass": (0.9, 0.9, 0.0, 0.35), "metal": (0.8, 0.7, 0.0, 1.0), "ceramic": (0.5, 0.6, 0.0, 1.0),
    "plastic": (0.3, 0.4, 0.0, 1.0), "rubber": (0.05, 0.1, 0.0, 1.0), "wooden": (0.1, 0.2, 0.0, 1.0)}


class Contact(NamedTuple):
    friction: tuple
    solref: tuple
    solimp: tuple


def contact(aff) -> Contact:
    """MuJoCo contact parameters of an object from its Affordances.

    Stiffness maps log-linearly to the contact stiffness k (2e3 for rubber to
    1e5 for metal); elasticity to the damping ratio; the time constant is
    chosen so that MuJoCo's k = 1 / (dmax^2 tc^2 dr^2) is that k whatever the
    damping ratio (clamped at TC_MIN), so a softer material always yields more
    under the same squeeze; a soft part below M_REF_KG gets k x M_REF_KG / mass (see M_REF_KG).
    """
    s = math.log(max(aff.stiffness, STIFF_LO) / STIFF_LO) / math.log(STIFF_HI / STIFF_LO)
    k = K_SOFT * (K_HARD / K_SOFT) ** min(max(s, 0.0), 1.0)
    dr = 1.0 - 0.7 * min(max(aff.elasticity, 0.0), 1.0)
    tc = max(1.0 / (SOLIMP[1] * dr * math.sqrt(k)), TC_MIN)
    if tc > TC_SOFT:  # k x M_REF_KG / mass: the time constant x sqrt(mass / M_REF_KG)
        tc = max(tc * math.sqrt(min(1.0, max(aff.mass_g, 1.0) / 1000.0 / M_REF_KG)), TC_SOFT)
    return Contact((float(aff.roughness), 0.005, 0.0001), (round(tc, 6), round(dr, 6)), SOLIMP)


def rgba(colour: str, material: str, palette: dict) -> tuple:
    rgb = palette.get(colour) or NAMED_RGB.get(colour) or (150, 150, 150)
    alpha = MATERIAL_LOOK.get(material, MATERIAL_LOOK["plastic"])[3]
    return tuple(round(c / 255.0, 4) for c in rgb) + (alpha,)


def add_material(spec, colour: str, material: str, palette: dict) -> str:
    """Add (once) and name the MuJoCo material of a colour/material pair."""
    name = f"mat_{material}_{colour}".replace(" ", "_")
    if spec.material(name) is None:
        spec_, shin, refl, _ = MATERIAL_LOOK.get(material, MATERIAL_LOOK["plastic"])
        spec.add_material(name=name, rgba=list(rgba(colour, material, palette)),
                          specular=spec_, shininess=shin, reflectance=refl)
    return name
