"""Inverse kinematics of the tcp site: damped least squares on mj_jacSite.

Solves on a scratch ``MjData`` (the simulation is never touched): position and
orientation of the ``tcp`` site, joint limits respected by clamping, a small
null-space pull towards a rest posture so the elbow stays up.  Returns the
joint vector and the residual, so a caller can call an unreachable pose
unreachable instead of going there badly.
"""
from __future__ import annotations

import collections
import math
from typing import NamedTuple

import mujoco
import numpy as np

from v2a_sim.sim import arm as arm_mod

LIMITS = arm_mod.JOINT_LIMITS
REST = arm_mod.HOME_ARM
POS_TOL, ROT_TOL = 4e-3, 3e-2
MEMO = 16  # solves remembered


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
    return np.array(_rot_err(np.asarray(r, float).tolist(), np.asarray(target, float).tolist()))


def _rot_err(a, b) -> list:
    """:func:`rot_err` on nested lists: 0.5 * sum over k of a[:, k] x b[:, k], written out in floats
    (the same products and sums, in the same order, as on arrays; small arrays cost more than the math)."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    return [0.5 * ((a1[0] * b2[0] - a2[0] * b1[0]) + (a1[1] * b2[1] - a2[1] * b1[1]) + (a1[2] * b2[2] - a2[2] * b1[2])),
            0.5 * ((a2[0] * b0[0] - a0[0] * b2[0]) + (a2[1] * b0[1] - a0[1] * b2[1]) + (a2[2] * b0[2] - a0[2] * b2[2])),
            0.5 * ((a0[0] * b1[0] - a1[0] * b0[0]) + (a0[1] * b1[1] - a1[1] * b0[1]) + (a0[2] * b1[2] - a1[2] * b0[2]))]


def _norm(v) -> float:
    """np.linalg.norm of a 3-vector, to the last bit (it is sqrt(dot), and dot rounds unlike a written-out sum)."""
    v = np.array(v)
    return math.sqrt(v.dot(v))


class IK:
    def __init__(self, physics):
        self.m = physics.model
        self.d = mujoco.MjData(self.m)
        self.qadr, self.dadr = physics.arm_qadr, physics.arm_dadr
        self.site = physics.tcp
        self._jp = np.zeros((3, self.m.nv))
        self._jr = np.zeros((3, self.m.nv))
        self._qsel, self._dsel = _span(self.qadr), _span(self.dadr)
        # the 6 x n Jacobian in column-major order, as np.vstack of the fancy-indexed rows made it
        # (BLAS rounds by layout, so this keeps the bits), and the 6-vector error: filled each iteration
        self._jac = np.empty((len(self.dadr), 6)).T
        self._err = np.empty(6)
        self._memo = collections.OrderedDict()  # (arguments) -> IKResult, the last MEMO solves
        self._xpos = self.d.site_xpos[self.site]  # live views of the scratch data's tcp pose
        self._xmat = self.d.site_xmat[self.site].reshape(3, 3)

    def fk(self, q) -> tuple:
        self.d.qpos[self._qsel] = q
        mujoco.mj_kinematics(self.m, self.d)
        return self._xpos.copy(), self._xmat.copy()

    def solve(self, pos, mat, q0, iters: int = 60, damping: float = 0.03, rest=None) -> IKResult:
        """Joints putting the tcp at ``pos``/``mat`` from ``q0``; the null space pulls towards ``rest``
        (default the home posture; pass ``q0`` to stay on the current branch).

        A pure function of its arguments (the arm's kinematics never change at run time), so the
        last few answers are kept: the kinematic checks of a descent ask for the same pose again.
        """
        pos, mat, q0 = np.asarray(pos, float), np.asarray(mat, float), np.asarray(q0, float)
        rest = REST if rest is None else np.asarray(rest, float)
        key = (pos.tobytes(), mat.tobytes(), q0.tobytes(), iters, damping, rest.tobytes())
        memo = self._memo
        r = memo.get(key)
        if r is None:
            r = memo[key] = self._solve(pos, mat, q0, iters, damping, rest)
            if len(memo) > MEMO:
                memo.popitem(last=False)
        else:
            memo.move_to_end(key)
        return r._replace(q=r.q.copy())

    def _solve(self, pos, mat, q0, iters, damping, rest) -> IKResult:
        q = np.clip(q0.copy(), LIMITS[:, 0], LIMITS[:, 1])
        mat_l = mat.tolist()
        damp = damping * damping * np.eye(6)
        m, d, qsel, dsel, jp, jr = self.m, self.d, self._qsel, self._dsel, self._jp, self._jr
        jac, err = self._jac, self._err
        lo, hi = LIMITS[:, 0], LIMITS[:, 1]
        tol_p, tol_r = POS_TOL * 0.25, ROT_TOL * 0.25
        for _ in range(iters):
            d.qpos[qsel] = q
            mujoco.mj_kinematics(m, d)
            dq_rot = _rot_err(self._xmat.tolist(), mat_l)
            e_pos = pos - self._xpos
            if math.sqrt(e_pos.dot(e_pos)) < tol_p and _norm(dq_rot) < tol_r:
                break
            mujoco.mj_comPos(m, d)
            mujoco.mj_jacSite(m, d, jp, jr, self.site)
            jac[:3], jac[3:] = jp[:, dsel], jr[:, dsel]
            err[:3], err[3:] = e_pos, dq_rot
            jinv = jac.T @ _inv(jac @ jac.T + damp)
            bias = 0.05 * (rest - q)
            dq = jinv @ err + bias - jinv @ (jac @ bias)
            n = math.sqrt(dq.dot(dq))
            if n > 0.4:
                dq *= 0.4 / n
            q = np.minimum(np.maximum(q + dq, lo), hi)
        p, r = self.fk(q)
        e = pos - p
        pe, re = math.sqrt(e.dot(e)), _norm(_rot_err(r.tolist(), mat_l))
        return IKResult(q, pe, re, pe < POS_TOL and re < ROT_TOL)


try:  # np.linalg.inv's own kernel without its wrapper (a quarter of a solve's time); J J^T + damping is never singular
    from numpy.linalg import _umath_linalg

    def _inv(a):
        return _umath_linalg.inv(a, signature="d->d")

    if not np.allclose(_inv(np.eye(3) * 2.0), np.eye(3) * 0.5):
        raise ImportError("numpy's private inverse kernel answers differently")
except Exception:  # pragma: no cover - a numpy without (or with another) private kernel
    _inv = np.linalg.inv


def _span(idx):
    """A slice for consecutive indices (a view, cheaper than fancy indexing), else the index array."""
    idx = np.asarray(idx)
    a = int(idx[0])
    return slice(a, a + len(idx)) if np.array_equal(idx, np.arange(a, a + len(idx))) else idx


SMOOTH_PEAK = 1.5  # a smoothstep's peak speed over its mean: a move of d at peak speed v lasts SMOOTH_PEAK * d / v


def smooth(s):
    """The smoothstep 3s^2 - 2s^3 (a float or an array of them)."""
    return s * s * (3.0 - 2.0 * s)


def sweep_path(qs, n: int, by_travel: bool = False):
    """A sweep's joint targets at ticks 0..n+1: a smoothstep over the path, piecewise linear between
    the waypoints ``qs``; spent evenly on each segment, or ``by_travel`` in proportion to its largest
    joint step (so no joint outruns 1.5 x travel / duration: spent evenly, a segment carrying most of
    a joint's travel ran it several times faster, 5-7 rad/s in a flip's 1 s half turn)."""
    s, m = smooth(np.arange(0, n + 2) / n).clip(0, 1), len(qs) - 1
    if by_travel:
        cum = np.concatenate([[0.0], np.cumsum(np.abs(np.diff(qs, axis=0)).max(axis=1) + 1e-12)])
        u = np.interp(s * cum[-1], cum, np.arange(m + 1.0))
    else:
        u = m * s
    k = np.minimum(u.astype(int), m - 1)
    return qs[k] + (qs[k + 1] - qs[k]) * (u - k)[:, None]
