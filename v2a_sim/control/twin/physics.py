"""The simulated twin with named read-outs: poses, contacts, joints, sensors.

:class:`Physics` owns one ``MjModel`` (built by :mod:`v2a_sim.sim.scene`, never
edited there: the few run-time settings the controllers need are applied to
the compiled model, see :func:`.setup.tune`) and one ``MjData``.  Everything a
physical verdict reads comes through these methods, so the verdicts can be
audited in one place: object poses, which object geoms the arm touches, the
finger pads' contacts and normal forces, the lid hinge angle, the button slide
travel, the wrist force sensor, the liquid mass.  The ids it reads by are resolved
once (:func:`.setup.resolve_ids`); the contact read-outs are in :mod:`.contacts`.
"""
from __future__ import annotations

import hashlib
import json
import math

import mujoco
import numpy as np

from v2a_sim.sim import objects as objects_mod
from v2a_sim.sim import scene as scene_mod
from v2a_sim.sim import suction

from . import vacuum
from .contacts import Contacts
from .setup import FINGER_CLOSE, resolve_ids, tune

G = 9.81
CUP_EXT_M = 0.06  # m: the suction cup's slide fully out (its face 1.5 cm below the tcp)
SUBSTEPS = 4  # physics steps per control tick (ctrl and contacts read once per tick)
_FRACS = tuple((k + 1) / SUBSTEPS for k in range(SUBSTEPS))


def advance(m, d, arm, prev, probe=None) -> np.ndarray:
    """One control tick: SUBSTEPS physics steps with the arm servos' targets ramped linearly from
    ``prev`` (the last tick's) to the ones now in ``d.ctrl[arm]``, as a servo drive interpolates
    its set-points; returns the new targets.  Held flat, each tick's target step kicked the hand
    and a held glass crept along the pads until squeezed out.  The rollout benchmark's replay
    calls this too, so it replays the same motion.  ``probe`` (or None) is called after every
    physics step: a read-out sampled once a tick aliases what rings at the tick's rate."""
    new = d.ctrl[arm].copy()
    if probe is None and np.array_equal(new, prev):
        mujoco.mj_step(m, d, nstep=SUBSTEPS)
        return new
    step = new - prev
    for f in _FRACS:
        d.ctrl[arm] = prev + step * f
        mujoco.mj_step(m, d)
        if probe is not None:
            probe()
    d.ctrl[arm] = new
    return new


_BADQPOS, _BADQVEL, _BADQACC = (int(mujoco.mjtWarning.mjWARN_BADQPOS), int(mujoco.mjtWarning.mjWARN_BADQVEL),
                                int(mujoco.mjtWarning.mjWARN_BADQACC))


class Physics(Contacts):
    """One twin in simulation: ids resolved once, read-outs by object index."""

    def __init__(self, twin):
        self.twin, self.scene = twin, twin.scene
        self.model = m = twin.model
        tune(m)
        self.data = mujoco.MjData(m)
        self.scratch = mujoco.MjData(m)  # for mj_setConst after a mass change
        self._f6 = np.zeros(6)
        self._warn = self.data.warning.number  # a live view: MuJoCo's warning counters
        self.qvel_live = self.data.qvel  # live views (MjData's buffers never move): no new array object a tick
        self.xpos_z = self.data.xpos[:, 2]
        self.ctrl_log = None  # a list to record each tick's controls (benchmarks replay them)
        self.probe = None  # a callable run after every physics step (measure::weight's wrist read-out)
        self.ik_solver = None  # the rigs' IK of this twin (motion.rig makes it on first use)
        self.n = len(twin.objects)
        resolve_ids(self, m)
        self.reset()

    def reset(self) -> None:
        """Home keyframe; run-time model edits (finger force, liquid) undone."""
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
            self.ctrl_prev = advance(m, d, self._arm_ctrl, self.ctrl_prev, self.probe)
        self.time_steps += SUBSTEPS * ticks
        return self.finite()

    def finite(self) -> bool:
        """No bad-state warning from MuJoCo (it resets a diverged state) and finite velocities."""
        w, q = self._warn, self.qvel_live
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
        self.data.ctrl[self.suction_ext] = float(np.clip(extend, 0.0, CUP_EXT_M))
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

    # ------------------------------------------------------------ state
    def snapshot(self) -> np.ndarray:
        """qpos and qvel concatenated: the state a determinism check compares."""
        return np.concatenate([self.data.qpos, self.data.qvel]).copy()


def new(src, mesh_mode=None) -> Physics:
    """A Physics on the twin of a scene (record, Scene, path or an already built Twin)."""
    twin = src if isinstance(src, scene_mod.Twin) else scene_mod.build(src, mesh_mode)
    return Physics(twin)


_LAST: dict = {}  # scene key -> Physics: this process's twin of the last scene it was asked for


def reused(scene_rec: dict, key: str | None = None) -> Physics:
    """This process's twin of ``scene_rec``, built once and reused while the same scene comes again (the plans of
    a sweep come grouped by scene; every rollout resets it). ``key`` names the scene, by default a digest of the
    record, so scenes of two datasets never share a twin."""
    key = key or hashlib.sha256(json.dumps(scene_rec, sort_keys=True).encode()).hexdigest()
    if key not in _LAST:
        _LAST.clear()
        _LAST[key] = new(scene_rec)
    return _LAST[key]
