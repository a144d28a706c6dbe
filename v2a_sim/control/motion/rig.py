"""The controller's rig: physics, IK, motion with contact monitoring, and memory.

:class:`Rig` is what every primitive controller works with.  Motion goes
through :meth:`Rig.go` (IK to a tcp pose, joint targets interpolated over the
move, contacts watched every control tick) and :meth:`Rig.line` (a straight
tcp line as a chain of IK waypoints).  A move that touches an object outside
its allowed set stops at once and raises :class:`PhysFail` ("touched"); an
unreachable pose raises "unreachable"; each primitive has a tick budget
(``TIME_LIMIT_S``) past which it raises "timeout"; a non-finite state raises
"unstable".  Nothing here reads the symbolic engine's state.
"""
from __future__ import annotations

import math

import numpy as np

from ..constants import IMPACT_MPS
from ..errors import FailCode, PhysFail
from ..twin import geometry
from ..twin import ik as ik_mod
from ..twin.ik import SMOOTH_PEAK, smooth, sweep_path
from ..twin.physics import Physics
from .guards import shatter

TIME_LIMIT_S = 6.0  # simulated seconds per primitive
TRAVEL_Z = 0.30  # tcp height for travel (above every catalogue object)
SPEED = 1.2  # m/s of the tcp on free travel
SLOW = 0.5  # m/s near objects
JOINT_SPEED = 6.0  # rad/s of the fastest joint in a move
HELD_JOINT_SPEED = 4.0  # rad/s: the fastest joint while a held part turns with the hand (flip, held travel)
LEAD_CAP = 0.5  # at most this share of a move's own span as velocity feed-forward
SWEEP_STEP = 0.02  # m between the IK waypoints of a smooth line (sweep_line)
MIN_MOVE_S = 0.024  # s: the shortest move (3 control ticks)
HOME, POINT = -1, -2


class Rig:
    def __init__(self, physics: Physics, recorder=None):
        self.ph = physics
        if physics.ik_solver is None:  # one IK (and its scratch MjData, ~1 ms to allocate) per twin
            physics.ik_solver = ik_mod.IK(physics)
        self.ik = physics.ik_solver
        m = physics.model
        self.servo_lag = -m.actuator_biasprm[physics.arm_act, 2] / m.actuator_gainprm[physics.arm_act, 0]  # kv/kp
        self.recorder = recorder
        self.reset()

    def reset(self) -> None:
        ph = self.ph
        ph.reset()
        self.q = ph.arm_q()  # current joint target
        self.yaw = self.yaw_of(ph.tcp_mat())
        self.where = HOME  # HOME, POINT or an object index: where the controller went
        self.xy = tuple(ph.tcp_pos()[:2])
        self.avoid = frozenset()
        self.descent_avoid = frozenset()  # the avoid set of the last move::down (a held part's descent)
        self.held, self.grip, self.hold_dz = -1, "", 0.0
        self.events = []  # physical events: ("shattered", i), ("flipped", i, over), ...
        self.switch = [False] * ph.n  # latched appliance switches, toggled by button travel
        self.start = [ph.obj_pos(i) for i in range(ph.n)]
        self.max_lift = [0.0] * ph.n
        self.measurements = {}
        self.push_goals = {}  # object -> where the last push of it meant to leave it (push.push_aim)
        self.notes = []
        self.fragile = [i for i in range(ph.n) if ph.scene.objects[i].aff.fragile]
        self._vel = [[0.0, 0.0, 0.0] for _ in self.fragile]  # their velocities at the last tick
        self._z0 = [float(p[2]) for p in self.start]
        self.tare = self._settle_force()
        self.budget_end = None
        self.rim = False  # the held container is gripped by its rim (lift it gently)
        self.spot = None  # (object, xy) where the last empty-hand lowering came down (grasp::attach seals there)
        self.tilt = 0.0  # rad: the hand's lean about its finger axis after a tilted lowering (poses.tilt)

    # ------------------------------------------------------------ budget / watch
    def begin(self) -> None:
        self.budget_end = self.ph.sim_time + TIME_LIMIT_S

    def yaw_of(self, mat) -> float:
        return math.atan2(mat[1, 1], mat[0, 1])

    def tick(self, n: int = 1, allowed=frozenset(), watch: bool = True) -> None:
        """Step n ticks, watching arm contacts, lift heights and the time budget."""
        ph, d = self.ph, self.ph.data
        end = math.inf if self.budget_end is None else self.budget_end
        for _ in range(n):
            if not ph.step(1):
                raise PhysFail(FailCode.UNSTABLE, "the simulation went non-finite")
            if self.recorder is not None:
                self.recorder.maybe(ph)
            if watch:
                bad = ph.arm_touches() - allowed
                if bad:
                    raise PhysFail(FailCode.TOUCHED, f"the arm touched object(s) {sorted(bad)}")
            if d.time > end:
                raise PhysFail(FailCode.TIMEOUT, f"the primitive ran past {TIME_LIMIT_S:.0f} s")
            if self.fragile:
                self._impacts()
        lift, z = self.max_lift, ph.xpos_z.tolist()
        for i, b in enumerate(self.ph.body_of):
            dz = z[b] - self._z0[i]
            if dz > lift[i]:
                lift[i] = dz

    def _impacts(self) -> None:
        """A fragile object that stops faster than IMPACT_MPS in one tick has hit something: it breaks."""
        qv = self.ph.qvel_live.tolist()  # plain floats: a few objects, cheaper than small numpy arrays
        for k, i in enumerate(self.fragile):
            a, old = self.ph.free_dadr[i], self._vel[k]
            v = qv[a:a + 3]
            dv = math.sqrt((v[0] - old[0]) ** 2 + (v[1] - old[1]) ** 2 + (v[2] - old[2]) ** 2)
            if dv > IMPACT_MPS and i != self.held:
                shatter(self, i, f"velocity change {dv:.1f} m/s in one tick")
            self._vel[k] = v

    def allowed(self, *extra) -> frozenset:
        """Objects the arm may touch now: the held one (and what rests in it) and ``extra``."""
        out = set(k for k in extra if k is not None and k >= 0)
        if self.held >= 0:
            out.add(self.held)
        return frozenset(out)

    # ------------------------------------------------------------ motion
    def reaches(self, pos, mat) -> bool:
        """IK reaches the pose from the current target or the rest posture (the seeds solve tries)."""
        return self.ik.solve(pos, mat, self.q).ok or self.ik.solve(pos, mat, ik_mod.REST).ok

    def solve(self, pos, mat) -> np.ndarray:
        r = self.ik.solve(pos, mat, self.q)
        if not r.ok:
            r2 = self.ik.solve(pos, mat, ik_mod.REST)
            r = r2 if r2.pos_err + r2.rot_err < r.pos_err + r.rot_err else r
        if not r.ok:
            raise PhysFail(FailCode.UNREACHABLE, f"no arm pose reaches tcp {np.round(pos, 3).tolist()}"
                           f" (residual {r.pos_err * 1000:.0f} mm, {r.rot_err:.2f} rad)")
        return r.q

    def joint_move(self, q_goal, duration: float, allowed=frozenset(), watch=True) -> None:
        """Joint targets along a smoothstep from the current target to ``q_goal``.

        The position servos (kp, kv) lag a moving target by kv/kp seconds of
        its velocity; the target is led by that much (velocity feed-forward).
        """
        q0, ph = self.q.copy(), self.ph
        n = max(1, int(round(duration / ph.dt_tick)))
        lead = np.minimum(self.servo_lag / (n * ph.dt_tick), LEAD_CAP)  # short moves: partial lead, no overshoot
        s = (np.arange(1, n + 1) / n)[:, None]  # every tick's target at once (the same arithmetic per element)
        path = q0 + (q_goal - q0) * (smooth(s) + lead * 6.0 * s * (1.0 - s))
        for row in path:
            ph.set_arm_ctrl(row)
            self.tick(1, allowed, watch)
        ph.set_arm_ctrl(q_goal)
        self.q = np.asarray(q_goal, float).copy()

    def go(self, pos, mat=None, speed: float = SPEED, allowed=frozenset(), watch=True, settle=4,
           tol: float | None = 0.003) -> None:
        """Move the tcp to ``pos`` (orientation ``mat``, default: down at the current yaw)."""
        mat = ik_mod.down_mat(self.yaw) if mat is None else mat
        q = self.solve(pos, mat)
        dist = float(np.linalg.norm(np.asarray(pos) - self.ik.fk(self.q)[0]))  # from the commanded pose
        dq = float(np.max(np.abs(q - self.q)))
        self.joint_move(q, max(dist / speed, dq / JOINT_SPEED, MIN_MOVE_S), allowed, watch)
        self.tick(settle, allowed, watch)
        if settle and tol:
            self.converge(pos, allowed, watch, tol)

    def converge(self, pos, allowed=frozenset(), watch=True, tol: float = 0.003, most: int = 40) -> float:
        """Tick until the tcp is within ``tol`` of the commanded pose (or ``most`` ticks); returns the error.

        The commanded pose is the forward kinematics of the joint target (IK
        leaves up to its tolerance between that and ``pos``).
        """
        pos = self.ik.fk(self.q)[0]
        tcp = self.ph.data.site_xpos[self.ph.tcp]  # a live view
        e = tcp - pos
        err = math.sqrt(e.dot(e))  # np.linalg.norm to the bit, without its wrapper
        for _ in range(most):
            if err < tol:
                break
            self.tick(1, allowed, watch)
            e = tcp - pos
            err = math.sqrt(e.dot(e))
        return err

    def line(self, pos, speed: float = SLOW, allowed=frozenset(), watch=True, step: float = 0.03, mat=None) -> None:
        """A straight tcp line to ``pos`` through IK waypoints ``step`` apart."""
        p0 = self.ph.tcp_pos()
        pos = np.asarray(pos, float)
        n = max(1, int(math.ceil(np.linalg.norm(pos - p0) / step)))
        for k in range(1, n + 1):
            self.go(p0 + (pos - p0) * k / n, mat, speed, allowed, watch, settle=0)
        self.tick(2, allowed, watch)
        self.converge(pos, allowed, watch)

    def sweep(self, qs, duration: float, allowed=frozenset(), by_travel: bool = False):
        """One smooth joint motion through the waypoints ``qs`` (qs[0] the current target), as
        :func:`sweep_path`, led by the servos' lag; yields after every tick.  A chain of separate
        stop-and-go moves jerked held objects loose."""
        ph, qs = self.ph, np.asarray(qs, float)
        n = max(1, int(round(duration / ph.dt_tick)))
        path = sweep_path(qs, n, by_travel)
        vel = np.gradient(path, ph.dt_tick, axis=0)
        for row, v in zip(path[1:n + 1], vel[1:n + 1]):
            ph.set_arm_ctrl(row + self.servo_lag * v)
            self.tick(1, allowed)
            yield
        ph.set_arm_ctrl(qs[-1])
        self.q = qs[-1].copy()

    def sweep_line(self, pos, speed: float, allowed=frozenset(), tol: float = 0.003, step: float = SWEEP_STEP) -> None:
        """A straight tcp line to ``pos`` at the hand's orientation as one smooth joint motion
        through IK waypoints ``step`` apart, each seeded by the last (the way a held object is
        carried).  :meth:`line`'s chain of stop-and-go moves (each a smoothstep from rest) and a
        single joint-space move (:meth:`go`: the tcp leaves the straight line and the hand
        tilts on the way) both swung a held glass along the pads until it slid out of them.
        Where a waypoint is out of IK's reach, :meth:`line` does the move."""
        p0 = self.ph.tcp_pos()
        pos = np.asarray(pos, float)
        mat = ik_mod.down_mat(self.yaw)
        dist = float(np.linalg.norm(pos - p0))
        n = max(1, int(math.ceil(dist / step)))
        qs = [self.q.copy()]
        for k in range(1, n + 1):
            r = self.ik.solve(p0 + (pos - p0) * k / n, mat, qs[-1])
            if not r.ok:
                return self.line(pos, speed, allowed)
            qs.append(r.q)
        span = float(np.max(np.sum(np.abs(np.diff(np.asarray(qs), axis=0)), axis=0)))
        duration = max(SMOOTH_PEAK * dist / speed, SMOOTH_PEAK * span / JOINT_SPEED, MIN_MOVE_S)  # speed: the peak
        for _ in self.sweep(qs, duration, allowed):
            pass
        self.tick(2, allowed)
        self.converge(pos, allowed, True, tol)

    def near_yaw(self, yaw: float) -> float:
        """``yaw`` turned by whole turns to within half a turn of the hand's yaw."""
        return self.yaw + (yaw - self.yaw + math.pi) % (2 * math.pi) - math.pi

    def turn(self, yaw: float, allowed=frozenset(), exact: bool = False) -> None:
        """Turn the hand (about the vertical) to a finger yaw: the nearer of yaw and yaw + pi, or ``exact``."""
        cur = self.yaw
        d = (yaw - cur + math.pi / 2) % math.pi - math.pi / 2
        self.yaw = yaw if exact else cur + d
        self.go(self.ph.tcp_pos(), ik_mod.down_mat(self.yaw), allowed=allowed)

    # ------------------------------------------------------------ sensing
    def _settle_force(self) -> np.ndarray:
        return self.ph.wrist_force()

    def held_now(self, i: int) -> bool:
        """Object i is held: both pads press it, or the suction cup sticks to it."""
        if i < 0:
            return False
        if self.grip == "attach":
            return self.ph.cup_touches(i)
        f = self.ph.pad_forces(i)
        return f[0] > 0.2 and f[1] > 0.2

    def travel_z(self) -> float:
        z = TRAVEL_Z
        if self.held >= 0:
            z = max(z, max(self.ph.height) + self.hold_dz + 0.05)
        return z

    def lowered(self) -> bool:
        return self.ph.tcp_pos()[2] < self.travel_z() - 0.05

    def over(self) -> int:
        """The object under the hand (its footprint contains the tcp's xy), -1 for none."""
        p = self.ph.tcp_pos()
        for i in range(self.ph.n):
            if i != self.held and geometry.inside_footprint(self.ph, i, p[:2], 0.0):
                return i
        return -1
