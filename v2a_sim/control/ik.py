"""Inverse kinematics of the tcp site: damped least squares on mj_jacSite.

Solves on a scratch ``MjData`` (the simulation is never touched): position and
orientation of the ``tcp`` site, joint limits respected by clamping, a small
null-space pull towards a rest posture so the elbow stays up.  Returns the
joint vector and the residual, so a caller can call an unreachable pose
unreachable instead of going there badly.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import mujoco
import numpy as np

from v2a_sim.sim import arm as arm_mod

LIMITS = arm_mod.JOINT_LIMITS
REST = arm_mod.HOME_ARM
POS_TOL, ROT_TOL = 4e-3, 3e-2


class IKResult(NamedTuple):
    q: np.ndarray
    pos_err: float
    rot_err: float
    ok: bool


def down_mat(yaw: float, tilt: float = 0.0, axis: str = "x") -> np.ndarray:
    """tcp orientation pointing down with the finger (closing) axis at ``yaw`` in the table plane.

    ``tilt`` rotates the hand about its own x axis (``axis="x"``, perpendicular
    to the fingers) or about the finger axis (``axis="y"``): a flip turns it by pi.
    """
    c, s = math.cos(yaw), math.sin(yaw)
    r = np.array([[-s, c, 0.0], [c, s, 0.0], [0.0, 0.0, -1.0]])  # columns: x, y (fingers), z (approach)
    if tilt:
        ct, st = math.cos(tilt), math.sin(tilt)
        rot = np.array([[1, 0, 0], [0, ct, -st], [0, st, ct]]) if axis == "x" else \
            np.array([[ct, 0, st], [0, 1, 0], [-st, 0, ct]])
        r = r @ rot
    return r


def rot_err(r, target) -> np.ndarray:
    """World-axis rotation error from orientation r to target (small-angle, 0 when equal)."""
    a, b = r, target  # sum over the three axes of a_k x b_k, written out (np.cross is slow)
    return 0.5 * np.array([
        (a[1] * b[2] - a[2] * b[1]).sum(),
        (a[2] * b[0] - a[0] * b[2]).sum(),
        (a[0] * b[1] - a[1] * b[0]).sum()])


class IK:
    def __init__(self, physics):
        self.m = physics.model
        self.d = mujoco.MjData(self.m)
        self.qadr, self.dadr = physics.arm_qadr, physics.arm_dadr
        self.site = physics.tcp
        self._jp = np.zeros((3, self.m.nv))
        self._jr = np.zeros((3, self.m.nv))

    def fk(self, q) -> tuple:
        self.d.qpos[self.qadr] = q
        mujoco.mj_kinematics(self.m, self.d)
        return self.d.site_xpos[self.site].copy(), self.d.site_xmat[self.site].reshape(3, 3).copy()

    def solve(self, pos, mat, q0, iters: int = 60, damping: float = 0.03, rest=None) -> IKResult:
        """Joints putting the tcp at ``pos``/``mat`` from ``q0``; the null space pulls towards ``rest``
        (default the home posture; pass ``q0`` to stay on the current branch)."""
        rest = REST if rest is None else np.asarray(rest, float)
        q = np.clip(np.asarray(q0, float).copy(), LIMITS[:, 0], LIMITS[:, 1])
        mat = np.asarray(mat, float)
        lam2 = damping * damping
        for _ in range(iters):
            p, r = self.fk(q)
            dq_rot = rot_err(r, mat)
            e_pos = np.asarray(pos, float) - p
            if np.linalg.norm(e_pos) < POS_TOL * 0.25 and np.linalg.norm(dq_rot) < ROT_TOL * 0.25:
                break
            mujoco.mj_comPos(self.m, self.d)
            mujoco.mj_jacSite(self.m, self.d, self._jp, self._jr, self.site)
            jac = np.vstack([self._jp[:, self.dadr], self._jr[:, self.dadr]])
            err = np.concatenate([e_pos, dq_rot])
            jinv = jac.T @ np.linalg.inv(jac @ jac.T + lam2 * np.eye(6))
            bias = 0.05 * (rest - q)
            dq = jinv @ err + bias - jinv @ (jac @ bias)
            n = np.linalg.norm(dq)
            if n > 0.4:
                dq *= 0.4 / n
            q = np.clip(q + dq, LIMITS[:, 0], LIMITS[:, 1])
        p, r = self.fk(q)
        pe, re = float(np.linalg.norm(np.asarray(pos) - p)), float(np.linalg.norm(rot_err(r, mat)))
        return IKResult(q, pe, re, pe < POS_TOL and re < ROT_TOL)
