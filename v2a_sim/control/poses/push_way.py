"""The push's kinematic check of a way in (``first_hit``, with the arm's margins raised for real),
the height the hand turns and crosses at over tall neighbours (``travel_z``), the side leans of a
hand with its fingers along the push (``side_leans``) and the rise of a hand lowered leaning."""
from __future__ import annotations

import math

import numpy as np

from ..twin import geometry as geo
from ..twin import ik as ik_mod
from ..twin.kinematics import raised_margins, scratch_data
from .tipping import BODY_DZ, TIP_DZ, Z_LOW

TRAVEL_CLEAR = 0.03  # the hand turns and crosses this far above the tops of the tall neighbours under its way
# (a kettle's lid lever 17 cm up, beside a 12 cm wine glass, met the fingers turning 5 cm over the glass)
SIDE_LEANS = (math.radians(20), math.radians(30))  # fingers along the push: the hand leans this far sideways
# about them (the wrist 16 cm up moves 5.5-8 cm aside: beside glass4 pushed behind, link 7 met the lid lever
# of a thermos 5.6 cm off the push line 15 cm up, at every upright yaw)
PAD_HALF, BODY_HALF = 0.01, 0.025  # the closed pads' half length across the finger axis; the hand body's half width
PAD_CLEAR = Z_LOW - TIP_DZ  # the pads' lowest corner stays this far above the table (1.5 mm, as Z_LOW has it)
PASS_OVER, MID_OVER = 0.005, 0.005  # a leaning hand's body passes this far over the pushed object's top, its
# tcp at most this far over the object's middle


def first_hit(rig, poses, fingers: float = 0.0, margin: float = 0.0) -> int:
    """Index of the first of ``poses`` ((tcp point, orientation, allowed)) at which the arm would
    touch an object outside that pose's allowed set (a kinematic check on a scratch copy of the
    state, the joint path between IK solutions sampled every 0.25 rad as the rig interpolates it);
    len(poses) when the path is clear, -1 when a pose is out of reach.  ``margin``: near misses
    closer than this count as touches (the arm's collision margins raised for the check only)."""
    if margin > 0.0:
        with raised_margins(rig.ph, margin, bodies=True):
            return first_hit(rig, poses, fingers)
    import mujoco
    ph = rig.ph
    d = scratch_data(ph)
    q = np.asarray(rig.q, float)
    d.qpos[:] = ph.data.qpos
    d.qpos[ph.finger_qadr] = fingers
    for k, (p, mat, ok) in enumerate(poses):
        r = rig.ik.solve(p, mat, q)
        if not r.ok:
            r = rig.ik.solve(p, mat, ik_mod.REST)
            if not r.ok:
                return -1
        n = max(1, int(math.ceil(float(np.max(np.abs(r.q - q))) / 0.25)))
        for t in np.arange(1, n + 1) / n:
            d.qpos[ph.arm_qadr] = q + (r.q - q) * t
            mujoco.mj_fwdPosition(ph.model, d)
            if any(o not in ok for o in ph.arm_touches(d)):
                return k
        q = np.asarray(r.q, float)
    return len(poses)


def object_top(ph, k: int) -> float:
    """The highest point (world z) of object k's colliding geoms, its lid and levers included."""
    m, d, top = ph.model, ph.data, 0.0
    for g in np.nonzero((ph.owner == k) & (m.geom_contype != 0))[0]:
        r = d.geom_xmat[g].reshape(3, 3)
        top = max(top, float(d.geom_xpos[g, 2] + r[2] @ m.geom_aabb[g, :3] + np.abs(r[2]) @ m.geom_aabb[g, 3:]))
    return top


def travel_z(ph, i: int, p0, c, zt: float, ride, back: float = 0.09) -> float:
    """The height for the turn and the crossing to above the drop point: zt, or TRAVEL_CLEAR over the
    top of any other object within the hand's half length of the way from where the hand is to
    object i, or of the drops (up to ``back`` behind its outline)."""
    reach = geo.HAND_HALF_LEN + geo.radius_towards(ph, i, p0) + back + 0.02
    z = zt
    for k in range(ph.n):
        if k == i or k in ride:
            continue
        pk = ph.obj_pos(k)[:2]
        seg = c - p0
        t = float(np.clip(np.dot(pk - p0, seg) / max(float(seg @ seg), 1e-9), 0.0, 1.0))
        near = min(geo.footprint_gap_point(ph, k, p0 + seg * t) - geo.HAND_HALF_LEN,
                   geo.footprint_gap_point(ph, k, c) - reach)
        if near < 0.0:
            z = max(z, object_top(ph, k) + TRAVEL_CLEAR)
    return z


def along_yaws(yaws, u) -> list:
    """The yaws of ``yaws`` whose finger axis lies along the push u (in their order)."""
    return [y for y in yaws if abs(math.cos(y) * u[0] + math.sin(y) * u[1]) > 0.999]


def side_leans(ph, i: int, u, z: float, zmax: float) -> list:
    """Side leans (about the finger axis, which lies along the push) to try at push height z, those
    whose pads' lowest corner stays PAD_CLEAR above the table and whose contact would not tip object
    i: the pushing face's normal stays along the push (the lean turns the face in its own plane). Only
    where the hand body's lowered edge passes PASS_OVER over the object's top: the body, laid along the
    push, reaches 10 cm ahead of the tcp, over the object (into a thermos 14.7 cm tall, which the
    leaning body then shoved 3.2 cm aside); the contact height is the middle of the face's span on the
    object, from the pads' lowest corner up to its top. Not above the object's middle (MID_OVER): mug2
    pushed leaning at 6.4 of its 7.2 cm tipped over in 4 of 8 free-table pushes, which the tip rule's
    bounding box passed (its foot reaches less far ahead than the box)."""
    h, out = ph.height[i], []
    if z > h / 2.0 + MID_OVER:
        return out
    for r in SIDE_LEANS:
        s, c = math.sin(r), math.cos(r)
        low, body = z - TIP_DZ * c - PAD_HALF * s, z + BODY_DZ * c - BODY_HALF * s
        if low >= PAD_CLEAR and h <= body - PASS_OVER and (low + h) / 2.0 <= zmax:
            out += [r, -r]
    return out

