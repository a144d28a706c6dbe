"""The simulated twin with named read-outs: poses, contacts, joints, sensors.

:class:`Physics` owns one ``MjModel`` (built by :mod:`v2a_sim.sim.scene`, never
edited there: the few run-time settings the controllers need are applied to
the compiled model here, see :func:`tune`) and one ``MjData``.  Everything a
physical verdict reads comes through these methods, so the verdicts can be
audited in one place: object poses, which object geoms the arm touches, the
finger pads' contacts and normal forces, the lid hinge angle, the button slide
travel, the wrist force sensor, the liquid mass.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np

from v2a_sim.sim import arm as arm_mod
from v2a_sim.sim import scene as scene_mod
from v2a_sim.sim import suction

from . import vacuum

G = 9.81
SUBSTEPS = 4  # physics steps per control tick (ctrl and contacts read once per tick)
_FRACS = tuple((k + 1) / SUBSTEPS for k in range(SUBSTEPS))


def advance(m, d, arm, prev) -> np.ndarray:
    """One control tick: SUBSTEPS physics steps with the arm servos' targets ramped linearly from
    ``prev`` (the last tick's) to the ones now in ``d.ctrl[arm]``, as a servo drive interpolates
    its set-points; returns the new targets.  Held flat, each tick's target step kicked the hand
    and a held glass crept along the pads until squeezed out.  The rollout benchmark's replay
    calls this too, so it replays the same motion."""
    new = d.ctrl[arm].copy()
    if np.array_equal(new, prev):
        mujoco.mj_step(m, d, nstep=SUBSTEPS)
        return new
    step = new - prev
    for f in _FRACS:
        d.ctrl[arm] = prev + step * f
        mujoco.mj_step(m, d)
    d.ctrl[arm] = new
    return new
FINGER_CLOSE = -0.015  # finger target that squeezes (past the joint's closed limit)
_BADQPOS, _BADQVEL, _BADQACC = (int(mujoco.mjtWarning.mjWARN_BADQPOS), int(mujoco.mjtWarning.mjWARN_BADQVEL),
                                int(mujoco.mjtWarning.mjWARN_BADQACC))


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


class Physics:
    """One twin in simulation: ids resolved once, read-outs by object index."""

    def __init__(self, twin):
        self.twin, self.scene = twin, twin.scene
        self.model = m = twin.model
        tune(m)
        self.data = mujoco.MjData(m)
        self.scratch = mujoco.MjData(m)  # for mj_setConst after a mass change
        self._f6 = np.zeros(6)
        self._warn = self.data.warning.number  # a live view: MuJoCo's warning counters
        self._qvel = self.data.qvel  # live views (MjData's buffers never move): no new array object a tick
        self.xpos_z = self.data.xpos[:, 2]
        self.ctrl_log = None  # a list to record each tick's controls (benchmarks replay them)
        self.n = len(twin.objects)
        self._ids(m)
        self.reset()

    # ------------------------------------------------------------ setup
    def _ids(self, m) -> None:
        jid = lambda n: m.joint(n).id  # noqa: E731
        self.arm_qadr = np.array([m.jnt_qposadr[jid(n)] for n in arm_mod.JOINTS])
        self.arm_dadr = np.array([m.jnt_dofadr[jid(n)] for n in arm_mod.JOINTS])
        self.arm_act = np.array([m.actuator(n).id for n in arm_mod.ACTUATORS])
        a0 = int(self.arm_act[0])  # a slice when the arm's actuators are consecutive (they are): cheaper
        consecutive = np.array_equal(self.arm_act, np.arange(a0, a0 + len(self.arm_act)))
        self._arm_ctrl = slice(a0, a0 + len(self.arm_act)) if consecutive else self.arm_act
        self.finger_act = np.array([m.actuator(n).id for n in arm_mod.FINGER_ACTUATORS])
        self.finger_qadr = np.array([m.jnt_qposadr[jid(n)] for n in arm_mod.FINGER_JOINTS])
        self.suction_ext = m.actuator(arm_mod.SUCTION_EXTEND).id
        self.suction_qadr = m.jnt_qposadr[jid(arm_mod.SUCTION_JOINT)]
        self.tcp = m.site("tcp").id
        self.suction_site = m.site("suction_site").id
        self.finger_force0 = m.actuator_forcerange[self.finger_act].copy()
        self.arm_gain0 = m.actuator_gainprm[self.arm_act, 0].copy()
        self.arm_bias0 = m.actuator_biasprm[self.arm_act, :3].copy()
        sid = m.sensor("wrist_force").id
        self.force_adr = m.sensor_adr[sid]
        arm_bodies = {m.body(n).id for n in arm_mod.ARM_BODIES}
        self.arm_geom = np.isin(m.geom_bodyid, list(arm_bodies))
        # each finger's geoms (pad and finger body): a grip holds wherever a finger touches
        self.finger_geoms = ({m.geom("left_pad").id, m.geom("left_finger_collision").id},
                             {m.geom("right_pad").id, m.geom("right_finger_collision").id})
        self.cup_geom = m.geom("suction_cup_collision").id
        self.body_of = [m.body(o.body).id for o in self.twin.objects]
        # geom -> object index (-1 for arm, table, floor)
        owner = np.full(m.ngeom, -1, dtype=np.int64)
        for k, info in enumerate(self.twin.objects):
            root = m.body(info.body).id
            owner[np.isin(m.geom_bodyid, np.nonzero(m.body_rootid == root)[0])] = k
        self.owner = owner
        # (geom, geom) -> the object an arm geom touches through that pair, -1 for none: one lookup a tick
        self.arm_pair = np.where(self.arm_geom[:, None], owner[None, :],
                                 np.where(self.arm_geom[None, :], owner[:, None], -1)).astype(np.int16)
        self._arm_pair_l = self.arm_pair.tolist()
        self.finger_side = np.zeros(m.ngeom, dtype=np.int8)  # 1 left finger, 2 right finger, 0 other
        for k, geoms in enumerate(self.finger_geoms):
            self.finger_side[list(geoms)] = k + 1
        self.ft_site = m.site("ft_site").id
        self._finger_side_l, self._owner_l = self.finger_side.tolist(), owner.tolist()
        self.free_qadr = [m.jnt_qposadr[jid(f"{o.body}_free")] for o in self.twin.objects]
        self.free_dadr = [int(m.jnt_dofadr[jid(f"{o.body}_free")]) for o in self.twin.objects]
        self.lid_qadr = [m.jnt_qposadr[jid(o.lid_hinge)] if o.lid_hinge else -1 for o in self.twin.objects]
        self.button_qadr = [m.jnt_qposadr[jid(o.button_slide)] if o.button_slide else -1
                            for o in self.twin.objects]
        self.liquid_body = [m.body(o.liquid).id if o.liquid else -1 for o in self.twin.objects]
        self._lq_body = [m.body(o.liquid).id for o in self.twin.objects if o.liquid]
        self._lq_geom = [m.geom(o.liquid).id for o in self.twin.objects if o.liquid]
        self.table_geom = m.geom("table_top_collision").id
        self.height = [float(o.bbox[2]) for o in self.scene.objects]

    def reset(self) -> None:
        """Home keyframe; run-time model edits (finger force, liquid) undone."""
        from v2a_sim.sim import objects as objects_mod
        m, d = self.model, self.data
        m.actuator_forcerange[self.finger_act] = self.finger_force0
        self.set_arm_stiffness(1.0)
        for info in self.twin.objects:
            if info.liquid:
                objects_mod.set_fill(m, info, 0.0)
        mujoco.mj_setConst(m, self.scratch)
        mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
        d.xfrc_applied[:] = 0.0
        self.suction_on, self.suction_force = False, suction.SUCTION_N
        vacuum.forget(d)
        mujoco.mj_forward(m, d)
        self.time_steps = 0
        self._last_edits = None  # what the replay log saw last (see _record)
        self.ctrl_prev = d.ctrl[self._arm_ctrl].copy()  # the servo targets the next tick ramps from

    # ------------------------------------------------------------ stepping
    def step(self, ticks: int = 1) -> bool:
        """Advance ``ticks`` control ticks; False when the state went non-finite.

        While the vacuum is on, the suction pull (v2a_sim.sim.suction) is
        recomputed once per tick and held over the tick's substeps; the arm's
        servo targets ramp over them (:func:`advance`).  MuJoCo
        resets a diverging state itself (and warns), so finiteness is read from
        those warnings as well as from the velocities.
        """
        m, d = self.model, self.data
        for _ in range(ticks):
            if self.suction_on:
                vacuum.apply(m, d, True, self.suction_force)
            if self.ctrl_log is not None:
                self._record()
            self.ctrl_prev = advance(m, d, self._arm_ctrl, self.ctrl_prev)
        self.time_steps += SUBSTEPS * ticks
        return self.finite()

    def finite(self) -> bool:
        """No bad-state warning from MuJoCo (it resets a diverged state) and finite velocities."""
        w, q = self._warn, self._qvel
        return not (w[_BADQPOS] or w[_BADQVEL] or w[_BADQACC]) and math.isfinite(q.dot(q))

    def edits(self) -> tuple:
        """Copies of the model fields the controllers change at run time (grip force, arm gains, liquids)."""
        m, lb, lg = self.model, self._lq_body, self._lq_geom
        return (m.actuator_forcerange.copy(), m.actuator_gainprm.copy(), m.actuator_biasprm.copy(),
                m.body_mass[lb].copy(), m.body_ipos[lb].copy(), m.body_inertia[lb].copy(),
                m.geom_size[lg].copy(), m.geom_pos[lg].copy())

    def apply_edits(self, e) -> None:
        """Put back model fields saved by :meth:`edits` (and recompute the derived constants)."""
        m, lb, lg = self.model, self._lq_body, self._lq_geom
        m.actuator_forcerange[:], m.actuator_gainprm[:], m.actuator_biasprm[:] = e[0], e[1], e[2]
        m.body_mass[lb], m.body_ipos[lb], m.body_inertia[lb], m.geom_size[lg], m.geom_pos[lg] = e[3:]
        mujoco.mj_setConst(m, self.scratch)

    def _record(self) -> None:
        """Log this tick's inputs for an open-loop replay: (ctrl, xfrc_applied or None, model edits or None).

        Only called while ``ctrl_log`` is a list (benchmarks); edits are logged when they change.
        """
        e = self.edits()
        last = self._last_edits
        changed = last is None or any(not np.array_equal(a, b) for a, b in zip(e, last))
        self._last_edits = e
        x = self.data.xfrc_applied
        self.ctrl_log.append((self.data.ctrl.copy(), x.copy() if x.any() else None, e if changed else None))

    @property
    def dt_tick(self) -> float:
        return self.model.opt.timestep * SUBSTEPS

    @property
    def sim_time(self) -> float:
        return float(self.data.time)

    # ------------------------------------------------------------ arm
    def arm_q(self) -> np.ndarray:
        return self.data.qpos[self.arm_qadr].copy()

    def set_arm_ctrl(self, q) -> None:
        self.data.ctrl[self._arm_ctrl] = q

    def set_arm_stiffness(self, scale: float) -> None:
        """Scale the arm servos' kp (and kv by its square root): < 1 for compliant, guided motion."""
        m = self.model
        m.actuator_gainprm[self.arm_act, 0] = self.arm_gain0 * scale
        m.actuator_biasprm[self.arm_act, 1] = self.arm_bias0[:, 1] * scale
        m.actuator_biasprm[self.arm_act, 2] = self.arm_bias0[:, 2] * np.sqrt(scale)

    def set_fingers(self, half_opening: float, force: float | None = None) -> None:
        """Finger position target (m per finger, 0..0.04) with an optional force limit (N)."""
        d, m = self.data, self.model
        d.ctrl[self.finger_act] = float(np.clip(half_opening, FINGER_CLOSE, 0.04))
        if force is None:
            m.actuator_forcerange[self.finger_act] = self.finger_force0
        else:
            m.actuator_forcerange[self.finger_act] = [[-force, force]] * 2

    def set_suction(self, extend: float, on: bool, force: float = suction.SUCTION_N) -> None:
        """Cup extension (m) and vacuum; ``force`` is the regulated pull (N, at most the cup's 36 N)."""
        self.data.ctrl[self.suction_ext] = float(np.clip(extend, 0.0, 0.06))
        self.suction_force = float(min(force, suction.SUCTION_N))
        if self.suction_on and not on:
            vacuum.apply(self.model, self.data, False, 0.0)
        self.suction_on = bool(on)

    def finger_opening(self) -> float:
        return float(self.data.qpos[self.finger_qadr].sum())

    def finger_force(self) -> float:
        """Mean squeeze force of the two finger actuators (N, positive closing)."""
        return float(-self.data.actuator_force[self.finger_act].mean())

    def tcp_pos(self) -> np.ndarray:
        return self.data.site_xpos[self.tcp].copy()

    def tcp_mat(self) -> np.ndarray:
        return self.data.site_xmat[self.tcp].reshape(3, 3).copy()

    def wrist_force(self) -> np.ndarray:
        """Wrist force sensor in world axes (N): the load the hand puts on the flange."""
        f = self.data.sensordata[self.force_adr:self.force_adr + 3]
        return self.data.site_xmat[self.ft_site].reshape(3, 3) @ f

    # ------------------------------------------------------------ objects
    def obj_pos(self, i: int) -> np.ndarray:
        return self.data.xpos[self.body_of[i]].copy()

    def obj_mat(self, i: int) -> np.ndarray:
        return self.data.xmat[self.body_of[i]].reshape(3, 3).copy()

    def obj_yaw(self, i: int) -> float:
        r = self.obj_mat(i)
        return math.atan2(r[1, 0], r[0, 0])

    def obj_up(self, i: int) -> float:
        """z component of the object's up axis (1 upright, -1 upside down)."""
        return float(self.obj_mat(i)[2, 2])

    def obj_mass(self, i: int) -> float:
        """Total mass of object i with its parts and liquid (kg)."""
        return float(self.model.body_subtreemass[self.body_of[i]])

    def obj_vel(self, i: int) -> np.ndarray:
        a = self.free_dadr[i]
        return self.data.qvel[a:a + 3].copy()

    def obj_speed(self, i: int) -> float:
        a = self.free_dadr[i]
        return float(np.linalg.norm(self.data.qvel[a:a + 3]))

    def lid_angle(self, i: int) -> float:
        a = self.lid_qadr[i]
        return float(self.data.qpos[a]) if a >= 0 else 0.0

    def button_travel(self, i: int) -> float:
        a = self.button_qadr[i]
        return float(-self.data.qpos[a]) if a >= 0 else 0.0

    def liquid_mass(self, i: int) -> float:
        b = self.liquid_body[i]
        return float(self.model.body_mass[b]) if b >= 0 else 0.0

    # ------------------------------------------------------------ contacts
    def contacts(self):
        """(geom1, geom2) arrays of the active contacts."""
        n = self.data.ncon
        if n == 0:
            e = np.zeros(0, dtype=np.int64)
            return e, e
        g = self.data.contact.geom[:n]
        return g[:, 0], g[:, 1]

    def arm_touches(self, data=None) -> set:
        """Objects any arm geom is in contact with (one table lookup over the active contacts).

        ``data``: another MjData of this model (a scratch copy for kinematic checks after
        ``mj_fwdPosition``) instead of the simulation's.
        """
        d = self.data if data is None else data
        n = d.ncon
        if n == 0:
            return set()
        pair = self._arm_pair_l  # plain lists: cheaper than numpy on the few contacts right after mj_step
        out = {pair[a][b] for a, b in d.contact.geom[:n].tolist()}
        out.discard(-1)
        return out

    def object_touches(self, i: int) -> set:
        """Other objects that object i's geoms touch (-2 for the table)."""
        g1, g2 = self.contacts()
        o1, o2 = self.owner[g1], self.owner[g2]
        out = set(int(k) for k in np.concatenate([o2[o1 == i], o1[o2 == i]]) if k != i and k >= 0)
        tab = ((o1 == i) & (g2 == self.table_geom)) | ((o2 == i) & (g1 == self.table_geom))
        if tab.any():
            out.add(-2)
        return out

    def pad_forces(self, i: int) -> tuple:
        """Normal force (N) of each finger (pad and finger body) on object i (0 without contact)."""
        n, out = self.data.ncon, [0.0, 0.0]
        if n == 0:
            return tuple(out)
        side, owner, f6, m, d = self._finger_side_l, self._owner_l, self._f6, self.model, self.data
        for c, (a, b) in enumerate(d.contact.geom[:n].tolist()):
            k = (side[a] if owner[b] == i else 0) + (side[b] if owner[a] == i else 0)
            if k:  # a finger geom against object i: only these need mj_contactForce
                mujoco.mj_contactForce(m, d, c, f6)
                out[k - 1] += abs(f6[0])
        return tuple(out)

    def press_forces(self, i: int) -> tuple:
        """Net force (N) each finger presses object i with: the magnitude of the vector sum of its
        contacts' forces (normal and friction, world axes).

        :meth:`pad_forces` adds the contacts' normal magnitudes, which reads what a pad carries
        when it meets one face; a pad that meets a convex-decomposed wall at two to four hull
        pieces (their facets at 45-90 deg to the squeeze) reads up to 2.5 times the actuator's
        force, though the finger can push the object no harder than its actuator and inertia."""
        d, m = self.data, self.model
        out = [np.zeros(3), np.zeros(3)]
        side, owner, f6 = self._finger_side_l, self._owner_l, self._f6
        for c, (a, b) in enumerate(d.contact.geom[:d.ncon].tolist()):
            if owner[b] == i and side[a]:
                k, sgn = side[a], 1.0  # contact frame's normal points from geom1 (the finger) to geom2
            elif owner[a] == i and side[b]:
                k, sgn = side[b], -1.0
            else:
                continue
            mujoco.mj_contactForce(m, d, c, f6)
            out[k - 1] += sgn * (d.contact.frame[c].reshape(3, 3).T @ f6[:3])
        return tuple(float(np.linalg.norm(v)) for v in out)

    def cup_touches(self, i: int) -> bool:
        """The suction cup is within its sealing margin of object i."""
        body, _ = vacuum.touching(self.model, self.data)
        return body >= 0 and self.model.body_rootid[body] == self.model.body_rootid[self.body_of[i]]

    def contact_forces(self, i: int) -> np.ndarray:
        """Sum of (normal, tangential) contact forces between the arm and object i."""
        n, tot = self.data.ncon, np.zeros(2)
        if n == 0:
            return tot
        pair, f6, m, d = self._arm_pair_l, self._f6, self.model, self.data
        for c, (a, b) in enumerate(d.contact.geom[:n].tolist()):
            if pair[a][b] == i:
                mujoco.mj_contactForce(m, d, c, f6)
                tot += (abs(f6[0]), math.hypot(f6[1], f6[2]))
        return tot

    # ------------------------------------------------------------ state
    def snapshot(self) -> np.ndarray:
        """qpos and qvel concatenated: the state a determinism check compares."""
        return np.concatenate([self.data.qpos, self.data.qvel]).copy()


def new(src, mesh_mode=None) -> Physics:
    """A Physics on the twin of a scene (record, Scene, path or an already built Twin)."""
    twin = src if isinstance(src, scene_mod.Twin) else scene_mod.build(src, mesh_mode)
    return Physics(twin)
