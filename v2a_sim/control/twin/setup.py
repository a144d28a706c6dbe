"""Building a :class:`~.physics.Physics`: the run-time settings of the compiled model and the ids
resolved once.

:func:`tune` applies the few settings the controllers need to the model built by
:mod:`v2a_sim.sim.scene` (whose file stays as it is); :func:`resolve_ids` looks up, once per twin,
the joint, actuator, site, sensor, body and geom ids (and the geom -> object tables) that the
read-outs of :mod:`.physics` and :mod:`.contacts` index by.
"""
from __future__ import annotations

import numpy as np

from v2a_sim.sim import arm as arm_mod

FINGER_CLOSE = -0.015  # finger target that squeezes (past the joint's closed limit)


def tune(model) -> None:
    """Run-time settings of the compiled model (the builder's file stays as it is).

    (The suction pull is applied by :mod:`.vacuum`, whose seal test tolerates
    the contact equilibrium at the cup's margin.)
    """
    model.opt.timestep = 0.002
    model.opt.noslip_iterations = 0
    # Finger targets may go 15 mm past closed, so the servo (kp 2000) can squeeze a thin wall
    # up to the force limit instead of kp x (remaining gap) (7 N on a 7 mm bowl rim).
    for name in arm_mod.FINGER_ACTUATORS:
        model.actuator_ctrlrange[model.actuator(name).id, 0] = FINGER_CLOSE


def resolve_ids(ph, m) -> None:
    """The model ids a Physics reads by, resolved once (arm joints and actuators, fingers, suction,
    sites, sensors, each object's body, joints and geoms) and set as attributes of ``ph``."""
    jid = lambda n: m.joint(n).id  # noqa: E731
    ph.arm_qadr = np.array([m.jnt_qposadr[jid(n)] for n in arm_mod.JOINTS])
    ph.arm_dadr = np.array([m.jnt_dofadr[jid(n)] for n in arm_mod.JOINTS])
    ph.arm_act = np.array([m.actuator(n).id for n in arm_mod.ACTUATORS])
    a0 = int(ph.arm_act[0])  # a slice when the arm's actuators are consecutive (they are): cheaper
    consecutive = np.array_equal(ph.arm_act, np.arange(a0, a0 + len(ph.arm_act)))
    ph._arm_ctrl = slice(a0, a0 + len(ph.arm_act)) if consecutive else ph.arm_act
    ph.finger_act = np.array([m.actuator(n).id for n in arm_mod.FINGER_ACTUATORS])
    ph.finger_qadr = np.array([m.jnt_qposadr[jid(n)] for n in arm_mod.FINGER_JOINTS])
    ph.suction_ext = m.actuator(arm_mod.SUCTION_EXTEND).id
    ph.suction_qadr = m.jnt_qposadr[jid(arm_mod.SUCTION_JOINT)]
    ph.tcp = m.site("tcp").id
    ph.suction_site = m.site("suction_site").id
    ph.finger_force0 = m.actuator_forcerange[ph.finger_act].copy()
    ph.arm_gain0 = m.actuator_gainprm[ph.arm_act, 0].copy()
    ph.arm_bias0 = m.actuator_biasprm[ph.arm_act, :3].copy()
    sid = m.sensor("wrist_force").id
    ph.force_adr = m.sensor_adr[sid]
    arm_bodies = {m.body(n).id for n in arm_mod.ARM_BODIES}
    ph.arm_geom = np.isin(m.geom_bodyid, list(arm_bodies))
    # each finger's geoms (pad and finger body): a grip holds wherever a finger touches
    ph.finger_geoms = ({m.geom("left_pad").id, m.geom("left_finger_collision").id},
                         {m.geom("right_pad").id, m.geom("right_finger_collision").id})
    ph.cup_geom = m.geom("suction_cup_collision").id
    ph.body_of = [m.body(o.body).id for o in ph.twin.objects]
    # geom -> object index (-1 for arm, table, floor)
    owner = np.full(m.ngeom, -1, dtype=np.int64)
    for k, info in enumerate(ph.twin.objects):
        root = m.body(info.body).id
        owner[np.isin(m.geom_bodyid, np.nonzero(m.body_rootid == root)[0])] = k
    ph.owner = owner
    # (geom, geom) -> the object an arm geom touches through that pair, -1 for none: one lookup a tick
    ph.arm_pair = np.where(ph.arm_geom[:, None], owner[None, :],
                             np.where(ph.arm_geom[None, :], owner[:, None], -1)).astype(np.int16)
    ph.arm_pair_l = ph.arm_pair.tolist()
    ph.finger_side = np.zeros(m.ngeom, dtype=np.int8)  # 1 left finger, 2 right finger, 0 other
    for k, geoms in enumerate(ph.finger_geoms):
        ph.finger_side[list(geoms)] = k + 1
    ph.ft_site = m.site("ft_site").id
    ph._finger_side_l, ph.owner_l = ph.finger_side.tolist(), owner.tolist()
    ph.free_qadr = [m.jnt_qposadr[jid(f"{o.body}_free")] for o in ph.twin.objects]
    ph.free_dadr = [int(m.jnt_dofadr[jid(f"{o.body}_free")]) for o in ph.twin.objects]
    ph.lid_qadr = [m.jnt_qposadr[jid(o.lid_hinge)] if o.lid_hinge else -1 for o in ph.twin.objects]
    ph.button_qadr = [m.jnt_qposadr[jid(o.button_slide)] if o.button_slide else -1
                        for o in ph.twin.objects]
    ph.liquid_body = [m.body(o.liquid).id if o.liquid else -1 for o in ph.twin.objects]
    ph._lq_body = [m.body(o.liquid).id for o in ph.twin.objects if o.liquid]
    ph._lq_geom = [m.geom(o.liquid).id for o in ph.twin.objects if o.liquid]
    ph.table_geom = m.geom("table_top_collision").id
    ph.height = [float(o.bbox[2]) for o in ph.scene.objects]
