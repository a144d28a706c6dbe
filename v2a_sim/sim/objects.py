"""One catalogue object as a MuJoCo body with its working parts.

Body ``obj<i>`` (free joint ``obj<i>_free``) at the object's bottom centre and
yaw, with a visual mesh geom ``obj<i>_visual`` and convex collision hulls
``obj<i>_collision<k>``; its total mass is the object's mass (``aff.mass_g``),
split over the root and its parts, never a uniform density.  Parts, by
category affordance (children, so they never collide with their own object):
- lid    ``obj<i>_lid`` on hinge ``obj<i>_lid_hinge`` (axis -y at the -x rim,
  0 = closed, up to LID_OPEN_RAD open) with a knob, a tab on its free edge and two thumb levers;
- button ``obj<i>_button`` on slide ``obj<i>_button_slide`` (spring, 10 mm
  travel, switched on past BUTTON_ON_M);
- liquid ``obj<i>_liquid`` (visual cylinder, empty: zero height and mass; see
  :func:`set_fill`);
- rattle ``obj<i>_rattle`` on three slides inside the cavity: a loose mass whose
  knocks on the joint limits show in the wrist force when shaken.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from engine import catalogue

from . import materials, procedural, surface

LID_FRACTION, RATTLE_FRACTION, BUTTON_KG = 0.10, 0.05, 0.005
# The lid's working parts for a fingertip (a pointing-down hand can only press down or sideways):
# a tab standing on the free edge (thickness, width, height), pushed back over the vertical to close
# it; and a thumb lever beside each end of the hinge, rising at LEVER_RAD behind it: pressing its tip
# down turns the lid open.  A lever is at most LEVER_M long (less on a low object, so its tip stays
# above the table when the lid is open) and stands LEVER_GAP_M beyond the lid's side, where the
# wrist clears a tall lid standing at the hinge (LEVER_GAP_LOW_M for a lid short enough that the hand
# passes above it).  The levers only meet the arm (contype 0, conaffinity 2), so they never push a
# neighbour the footprint allows.
TAB_T, TAB_W, TAB_H = 0.004, 0.024, 0.012
# The open lid's stop, 7 degrees past the vertical (at 1.85 a food box lid leaned 3.3 cm back over the part beside it).
LID_OPEN_RAD = 1.70
LID_DAMPING_S = 0.25  # hinge damping over the lid's weight torque (s): a lid falls at most ~4 rad/s
LEVER_M, LEVER_RAD, LEVER_W = 0.05, math.pi / 6, 0.016
LEVER_GAP_M, LEVER_GAP_LOW_M, LOW_LID_M = 0.046, 0.020, 0.065
# a short lid's levers stand only 2 cm off its side, where a hand lowered at a neighbour as tall passes
# over them: 3.5 cm long, their tips rise 1.75 cm over the hinge, below the hand's underside there
# (5 cm tips rose into it: two thermoses side by side could not be grasped)
LEVER_LOW_M = 0.035
LEVER_RGBA = (0.12, 0.12, 0.12, 1.0)
BUTTON_TRAVEL_M, BUTTON_ON_M = 0.010, 0.006
LIQUID_RGBA = (0.25, 0.45, 0.95, 0.7)
WATER_KG_M3 = 1000.0


class ObjectInfo(NamedTuple):
    index: int
    body: str
    lid_hinge: str | None
    button_slide: str | None
    liquid: str | None  # body and geom name
    rattle: str | None
    liquid_radius: float
    liquid_floor: float
    liquid_max: float
    mesh_source: str


def _inertia(m, ex, ey, ez):
    return [m * (ey * ey + ez * ez) / 12, m * (ex * ex + ez * ez) / 12, m * (ex * ex + ey * ey) / 12]


def _set_mass(body, mass, ex, ey, ez, com_z):
    body.explicitinertial = True
    body.mass = float(mass)
    body.ipos = [0.0, 0.0, float(com_z)]
    body.inertia = [max(v, 1e-8) for v in _inertia(mass, ex, ey, ez)]


def _cavity_x(obj, source: str = "procedural") -> float:
    """x of a mug's or pan's cavity axis in its body frame (the handle's side is the other end).

    The procedural mugs and pans have the handle at +x; every pack one (mug1-3, pan1-2) has it at -x
    (pack mug2's cavity spans -1.1 .. +3.9 cm in x at scale 0.6), so there the cavity is at +x."""
    ex, ey, _ = obj.bbox
    if obj.category not in ("mug", "pan"):
        return 0.0
    off = ex / 2 - min(ex, ey) / 2
    return off if source == "pack" else -off


def cavity_offset(obj, source: str = "procedural") -> tuple:
    """(x, y) of the cavity axis in the body frame: a mug's or pan's away from its handle
    (:func:`_cavity_x`), a procedural blender's jar at its base's -y end (procedural.blender_jar)."""
    if obj.category == "blender" and source != "pack":
        return 0.0, procedural.blender_jar(obj.bbox[0], obj.bbox[1])[0]
    return _cavity_x(obj, source), 0.0


def _geom(body, cls, **kw):
    import mujoco
    kw.setdefault("type", mujoco.mjtGeom.mjGEOM_BOX)
    return body.add_geom(default=cls, **kw)


def _collision_kw(obj):
    c = materials.contact(obj.aff)
    return dict(friction=list(c.friction), solref=list(c.solref), solimp=list(c.solimp), priority=1)


def top_radius(obj, meshes) -> float:
    """Radius of the opening a round lid covers: the body's radius near its top.

    Procedural walls reach min(ex, ey) / 2; a pack mesh (a kettle narrowing to
    its lid) is measured: the 75th percentile of the distance from the cavity
    axis of the visual vertices in the top 8 % of the height.
    """
    ex, ey, ez = obj.bbox
    r = min(ex, ey) / 2
    if meshes.source != "pack":
        return r
    v = meshes.visual.vert
    top = v[v[:, 2] > 0.92 * v[:, 2].max()]
    if len(top) < 8:
        return r
    rad = np.hypot(top[:, 0] - _cavity_x(obj), top[:, 1])
    return float(np.clip(np.percentile(rad, 75), 0.3 * r, r))


def _add_lid(spec, body, obj, name, mat, mass, meshes):
    ex, ey, ez = obj.bbox
    t = procedural.lid_thickness(ez)
    boxy = obj.category == "food_box" and obj.shape != "cylindrical"
    hx, hy = (ex / 2, ey / 2) if boxy else (top_radius(obj, meshes),) * 2
    b = body.add_body(name=f"{name}_lid", pos=[-hx, 0, ez - t])
    b.add_joint(name=f"{name}_lid_hinge", type=_jt("HINGE"), axis=[0, -1, 0], range=[0, LID_OPEN_RAD],
                damping=max(LID_DAMPING_S * mass * 9.81 * hx, 0.002), armature=0.0005)
    shape = dict(size=[hx, hy, t / 2]) if boxy else dict(type=_gt("CYLINDER"), size=[hx, t / 2, 0])
    for cls, suffix, extra in ((spec.find_default("visual"), "visual", dict(material=mat)),
                               (spec.find_default("collision"), "collision", _collision_kw(obj))):
        _geom(b, cls, name=f"{name}_lid_{suffix}", pos=[hx, 0, t / 2], **shape, **extra)
        _geom(b, cls, name=f"{name}_lid_knob_{suffix}", size=[0.008, 0.008, 0.006],
              pos=[hx, 0, t + 0.006], **extra)
        _geom(b, cls, name=f"{name}_lid_tab_{suffix}", size=[TAB_T / 2, TAB_W / 2, TAB_H / 2],
              pos=[2 * hx - TAB_T / 2, 0, t + TAB_H / 2], **extra)
    _add_levers(spec, b, name, hx, hy, ez - t, _collision_kw(obj))
    _set_mass(b, mass, 2 * hx, 2 * hy, t, t / 2)
    b.ipos = [hx, 0, t / 2]
    return f"{name}_lid_hinge"


def lever_size(hx: float, hy: float, hinge_z: float) -> tuple:
    """(length, distance from the hinge's middle) of the thumb levers of a lid (half sizes hx, hy)."""
    low = 2 * hx < LOW_LID_M
    gap = LEVER_GAP_LOW_M if low else LEVER_GAP_M
    return float(np.clip(0.8 * hinge_z, 0.02, LEVER_LOW_M if low else LEVER_M)), hy + gap


def _add_levers(spec, b, name, hx, hy, hinge_z, contact) -> None:
    c, s = math.cos(LEVER_RAD), math.sin(LEVER_RAD)
    phi = math.pi + LEVER_RAD  # the box's x axis along (-cos, 0, sin): back from the hinge and up
    quat = [math.cos(phi / 2), 0.0, math.sin(phi / 2), 0.0]
    length, y = lever_size(hx, hy, hinge_z)
    _geom(b, spec.find_default("visual"), name=f"{name}_lid_axle_visual", size=[0.0025, y, 0.0025],
          rgba=LEVER_RGBA)
    for side, tag in ((1.0, "l"), (-1.0, "r")):
        pos = [-c * length / 2, side * y, s * length / 2]
        for cls, suffix in ((spec.find_default("visual"), "visual"), (spec.find_default("collision"), "collision")):
            kw = dict(rgba=LEVER_RGBA) if suffix == "visual" else dict(contact, contype=0, conaffinity=2, priority=2)
            _geom(b, cls, name=f"{name}_lid_lever_{tag}_{suffix}", size=[length / 2, LEVER_W / 2, 0.002],
                  pos=pos, quat=quat, **kw)


def _add_button(spec, body, obj, name, meshes=None):
    b = body.add_body(name=f"{name}_button", pos=surface.button_pos(obj, meshes))
    b.add_joint(name=f"{name}_button_slide", type=_jt("SLIDE"), axis=[0, 0, 1],
                range=[-BUTTON_TRAVEL_M, 0], stiffness=300, springref=0, damping=2, armature=0.001)
    kw = _collision_kw(obj)
    _geom(b, spec.find_default("visual"), name=f"{name}_button_visual", size=[0.012, 0.012, 0.005],
          pos=[0, 0, 0.005], rgba=[0.85, 0.1, 0.1, 1])
    _geom(b, spec.find_default("collision"), name=f"{name}_button_collision", size=[0.012, 0.012, 0.005],
          pos=[0, 0, 0.005], **kw)
    _set_mass(b, BUTTON_KG, 0.024, 0.024, 0.01, 0.005)
    return f"{name}_button_slide"


def liquid_geometry(obj, source: str = "procedural"):
    """(centre x, radius, floor z, max level) of the liquid column of a fillable object (its
    centre on the cavity axis of the ``source`` meshes: a pack mug's handle is at -x)."""
    ex, ey, ez = obj.bbox
    a = obj.aff
    if obj.category == "coffee_maker":
        return (0.2 * ex, 0.0), 0.25 * min(ex, ey), 0.1 * ez, 0.5 * ez
    frac = catalogue.load().categories[obj.category]["opening"]  # the bowl's own opening (an instance's
    # opening from above may be 0: a stand mixer's head covers its bowl, yet the bowl holds liquid)
    r = 0.45 * frac * min(ex, ey) if frac > 0 else 0.3 * min(ex, ey)
    floor = 0.32 * ez if obj.category == "blender" else max(ez - a.depth, 0.06 * ez) + 0.001
    return cavity_offset(obj, source), r, floor, max(0.8 * (ez - floor), 0.002)


def _add_liquid(spec, body, obj, name, source: str):
    (cx, cy), r, floor, _ = liquid_geometry(obj, source)
    b = body.add_body(name=f"{name}_liquid", pos=[cx, cy, floor])
    _geom(b, spec.find_default("visual"), name=f"{name}_liquid", type=_gt("CYLINDER"),
          size=[r, 1e-4], pos=[0, 0, 1e-4], rgba=[*LIQUID_RGBA[:3], 0.0])
    return f"{name}_liquid"


def _add_rattle(spec, body, obj, name, mass, source: str):
    ex, ey, ez = obj.bbox
    rr = max(0.0015, 0.1 * min(ex, ey, 2 * ez))
    b = body.add_body(name=f"{name}_rattle", pos=[*cavity_offset(obj, source), ez / 2])
    for ax, half in (("x", 0.25 * min(ex, ey) - rr), ("y", 0.25 * min(ex, ey) - rr), ("z", 0.35 * ez - rr)):
        h = max(half, 1e-4)
        b.add_joint(name=f"{name}_rattle_{ax}", type=_jt("SLIDE"), axis=[float(ax == c) for c in "xyz"],
                    range=[-h, h], frictionloss=0.002, damping=0.01)
    _geom(b, spec.find_default("visual"), name=f"{name}_rattle", type=_gt("SPHERE"), size=[rr, 0, 0],
          rgba=[0.5, 0.5, 0.5, 1])
    _set_mass(b, mass, 2 * rr, 2 * rr, 2 * rr, 0.0)
    return f"{name}_rattle"


def _jt(kind):
    import mujoco
    return getattr(mujoco.mjtJoint, f"mjJNT_{kind}")


def _gt(kind):
    import mujoco
    return getattr(mujoco.mjtGeom, f"mjGEOM_{kind}")


def _mesh(spec, name, part):
    spec.add_mesh(name=name, uservert=part.vert.ravel().tolist(), userface=part.face.ravel().tolist())


def open_container(obj, meshes):
    """``meshes``, with the procedural open container's hulls when a lidded pack object's hulls close
    its opening (the food boxes' and kettles' V-HACD hulls are solid up to the lid plane, so nothing
    could be put in them): the lid then covers the procedural walls, the visual mesh stays the pack's."""
    if not obj.aff.lid or meshes.source != "pack":
        return meshes
    ex, ey, ez = obj.bbox
    c = np.array([[_cavity_x(obj), 0.0]])
    if surface.top_heights(meshes.hulls, c)[0] < ez - 0.5 * obj.aff.depth:
        return meshes  # open: a part reaches half the inner depth (the pots)
    from . import meshes as meshes_mod
    proc = meshes_mod.for_object(obj, "procedural")
    return proc._replace(visual=meshes.visual)


def add(spec, obj, meshes, palette) -> ObjectInfo:
    """Add scene object ``obj`` (engine SceneObject) with mesh set ``meshes``."""
    name = f"obj{obj.index}"
    ex, ey, ez = obj.bbox
    body = spec.worldbody.add_body(name=name, pos=[obj.x, obj.y, obj.z],
                                   quat=[math.cos(obj.yaw / 2), 0, 0, math.sin(obj.yaw / 2)])
    body.add_freejoint(name=f"{name}_free")
    mat = materials.add_material(spec, obj.colour, obj.material, palette)
    _mesh(spec, f"{name}_visual", meshes.visual)
    _geom(body, spec.find_default("visual"), name=f"{name}_visual", type=_gt("MESH"),
          meshname=f"{name}_visual", material=mat)
    kw = _collision_kw(obj)
    source = meshes.source  # where the visual mesh comes from
    meshes = open_container(obj, meshes)
    for k, hull in enumerate(meshes.hulls):
        _mesh(spec, f"{name}_hull{k}", hull)
        _geom(body, spec.find_default("collision"), name=f"{name}_collision{k}", type=_gt("MESH"),
              meshname=f"{name}_hull{k}", **kw)
    total, a = obj.aff.mass_g / 1000.0, obj.aff
    lid = _add_lid(spec, body, obj, name, mat, LID_FRACTION * total, meshes) if a.lid else None
    button = _add_button(spec, body, obj, name, meshes) if a.powered else None
    if lid and button:  # a powered kettle's button stands where its lid swings: they pass each other
        spec.add_exclude(bodyname1=f"{name}_lid", bodyname2=f"{name}_button")
    liquid = _add_liquid(spec, body, obj, name, source) if a.fillable else None
    rattle = _add_rattle(spec, body, obj, name, RATTLE_FRACTION * total, source) if a.moving_parts else None
    parts = LID_FRACTION * total * bool(lid) + BUTTON_KG * bool(button) + RATTLE_FRACTION * total * bool(rattle)
    _set_mass(body, max(total - parts, 0.2 * total), ex, ey, ez, 0.4 * ez)
    _, r, floor, level = liquid_geometry(obj) if liquid else (0, 0.0, 0.0, 0.0)
    return ObjectInfo(obj.index, name, lid, button, liquid, rattle, r, floor, level, source)


def set_fill(model, info: ObjectInfo, fraction: float) -> float:
    """Fill a fillable object's liquid column to ``fraction`` of its max level.

    Changes the visible level (geom size, position, alpha) and the liquid body's
    mass (water); call ``mujoco.mj_setConst(model, data)`` afterwards.  Returns
    the liquid mass in kg.
    """
    if info.liquid is None:
        raise ValueError(f"object {info.index} is not fillable")
    f = float(np.clip(fraction, 0.0, 1.0))
    h = max(f * info.liquid_max, 1e-4)
    g, b = model.geom(info.liquid), model.body(info.liquid)
    g.size[1], g.pos[2] = h / 2, h / 2
    g.rgba[3] = LIQUID_RGBA[3] if f > 0 else 0.0
    m = WATER_KG_M3 * math.pi * info.liquid_radius ** 2 * h if f > 0 else 0.0
    b.mass[0] = m
    b.ipos[:] = [0, 0, h / 2]
    b.inertia[:] = _inertia(m, 2 * info.liquid_radius, 2 * info.liquid_radius, h)
    return m
