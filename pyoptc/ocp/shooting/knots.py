"""The costs and rows of multiple shooting at one knot, with their Jacobians in the tangent space.

Knot k holds the state x_k = (q_k, v_k) and the actuated torques u_k (tau = S u, S the actuated columns), which
act over interval k; the last knot's u_N sets only that knot's acceleration and forces (so that its forces are
held in the cone too). The cost is least squares, sum_k |r_k|^2, r_k = sqrt(w h) (each built-in term at knot k):
the effort tau^T tau, the contact forces |lambda|^2, the acceleration a^T a, the state deviation
|w_q e(q)|^2 + |w_v v|^2 (Problem.minimize_state_deviation; e from pyoptc.ocp.floating_base.Layout.deviation,
the same function the collocation methods integrate); the N + 1 knots each weigh h (the left rectangle over the
intervals, exact for the held torques and forces, and the last knot's terms). Rows c <= 0 (or = 0): the pyramid
P lambda >= 0 of the held feet (pyoptc.ocp.contacts.friction_pyramid), a swinging foot above its plane, a
touching-down foot on it, and at the last knot the goal (a configuration, a frame target; the final velocity on
the coordinates the held feet leave free). Joint, velocity and torque limits are boxes on the step. This module computes; it
must not import the problem, the transcription or the solution.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as cs
import numpy as np

from ..._core import difference, difference_derivatives, frame_jacobian, frame_pose, gravity
from ..contacts import friction_pyramid
from ..floating_base import Layout

#: the built-in cost terms multiple shooting has (the others are refused by name)
COSTS = ("effort", "contact_forces", "acceleration", "state_deviation")


@dataclass
class Rows:
    """Rows c(x_k, u_k) <= 0 of a knot (= 0 where eq): c (m,), Jacobians cx (m, 2 nv), cu (m, nu) (None when not
    asked for), eq (m,)."""

    c: np.ndarray
    cx: np.ndarray
    cu: np.ndarray
    eq: np.ndarray


def _skew(w):
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def _log3(R: np.ndarray) -> np.ndarray:
    """log of a rotation matrix (3,), the angle in [0, pi)."""
    c = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    t = np.arccos(c)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return w / 2.0 if t < 1e-8 else t / (2.0 * np.sin(t)) * w


def _right_jacobian_inverse(w: np.ndarray) -> np.ndarray:
    """Jr(w)^-1 (3, 3): d log(R exp(d)) = Jr^-1(log R) d (Barfoot, State Estimation for Robotics, 2017, 7.1)."""
    t = np.linalg.norm(w)
    W = _skew(w)
    if t < 1e-6:
        return np.eye(3) + 0.5 * W + W @ W / 12.0
    return np.eye(3) + 0.5 * W + (1.0 / t ** 2 - (1.0 + np.cos(t)) / (2.0 * t * np.sin(t))) * W @ W


def free_velocity_coordinates(model, q, frames, rows: int) -> np.ndarray:
    """The velocity coordinates a goal's velocity rows hold when ``frames`` are held at the last knot: all without
    frames; else nv - m of them complementary to the frames' rows J (m, nv) at q (J v = 0 holds already: the
    step's velocity projection, or the contact rows), by a pivoted Gram-Schmidt on the rows of a null-space basis
    Z of J (the coordinates whose rows of Z are the best conditioned); rows: 3 (point) or 6 (surface)."""
    if not len(frames):
        return np.arange(model.nv)
    J = np.vstack([frame_jacobian(model, q, f, "world_aligned")[:rows] for f in frames])
    _, s, Vt = np.linalg.svd(J)
    Z = Vt[int(np.sum(s > 1e-10 * s[0])):].T.copy()  # (nv, nv - rank)
    chosen = []
    for _ in range(Z.shape[1]):
        i = int(np.argmax(np.linalg.norm(Z, axis=1)))
        chosen.append(i)
        d = Z[i] / np.linalg.norm(Z[i])
        Z -= np.outer(Z @ d, d)
    return np.array(sorted(chosen), dtype=int)


class Knots:
    """The knots' costs and rows of a spec on a ContactSchedule with step h [s] (module docstring)."""

    def __init__(self, spec, schedule, h: float):
        self.spec, self.schedule, self.h = spec, schedule, float(h)
        self.model = spec.reduced_model
        self.nq, self.nv, self.N = spec.nq, spec.nv, schedule.N
        self.act = np.flatnonzero(spec.actuated)
        self.nu = len(self.act)
        self.S = np.zeros((self.nv, self.nu))
        self.S[self.act, np.arange(self.nu)] = 1.0
        weights = dict(spec.cost_weights)
        self.scale = {term: np.sqrt(float(weights.get(term, 0.0)) * self.h) for term in COSTS}
        contacts = {c.frame: c for c in spec.contacts}
        self.contacts = contacts
        self.pyramids = {f: friction_pyramid(c.normal, c.friction) for f, c in contacts.items()}
        self.layout = Layout(self.nq, self.nv, spec.floating_base, spec.ball_quaternions)
        b = spec.bounds
        self.tau_max = np.asarray(b.tau_max, float)[self.act]
        self.v_max = np.asarray(b.v_max, float)
        E, Ev = self.layout.euclidean, self.layout.euclidean_v
        start = 7 if spec.floating_base else 0  # the base's coordinates are not bounded
        self.q_index, self.q_tangent = E[E >= start], Ev[Ev >= (6 if spec.floating_base else 0)]
        self.q_lo, self.q_hi = np.asarray(b.q_min, float)[self.q_index], np.asarray(b.q_max, float)[self.q_index]
        self._deviation = self._deviation_function() if self.scale["state_deviation"] else None
        self._mapped = {}  # K -> the deviation mapped over K configurations
        self.goal = spec.goal
        self.goal_v = None
        if self.goal is not None and self.goal.v is not None:
            self.goal_v = free_velocity_coordinates(self.model, np.asarray(spec.q0, float), schedule.held[self.N],
                                                    schedule.rows)

    # ------------------------------------------------------------ costs

    def _deviation_function(self) -> cs.Function:
        """(q, q_ref) -> (e (nv,), de/d(tangent of q) (nv, nv)): Layout.deviation and its Jacobian through
        dq/d(tangent) = d configuration_rate(q, v) / dv."""
        q, q_ref, v = cs.SX.sym("q", self.nq), cs.SX.sym("q_ref", self.nq), cs.SX.sym("v", self.nv)
        e = self.layout.deviation(q, q_ref)
        tangent = cs.jacobian(self.layout.configuration_rate(q, v), v)
        return cs.Function("deviation", [q, q_ref], [e, cs.mtimes(cs.jacobian(e, q), tangent)])

    def _deviations(self, Q) -> tuple[np.ndarray, np.ndarray]:
        """(e (K, nv), de/dq (K, nv, nv)) of the configurations Q (K, nq): one mapped call."""
        K = len(Q)
        if K not in self._mapped:
            self._mapped[K] = self._deviation.map(K)
        e, D = self._mapped[K](Q.T, self.spec.state_reference.q)
        return np.asarray(e).T, np.asarray(D).reshape(self.nv, K, self.nv).transpose(1, 0, 2)

    def residuals(self, X, U, A, forces) -> list[np.ndarray]:
        """r_k of every knot (the cost is sum_k |r_k|^2): X (K, nq + nv), U (K, nu), A (K, nv), forces [(m_k,)]."""
        s = self.scale
        out = [np.concatenate([s["effort"] * u, s["contact_forces"] * lam, s["acceleration"] * a])
               for u, a, lam in zip(U, A, forces)]
        if self._deviation is not None:
            ref, w = self.spec.state_reference, s["state_deviation"]
            e = self._deviations(X[:, :self.nq])[0]
            out = [np.concatenate([r, w * ref.configuration_weights * ek, w * ref.velocity_weights * x[self.nq:]])
                   for r, ek, x in zip(out, e, X)]
        return out

    def term_values(self, X, U, A, forces) -> dict[str, float]:
        """{term: unweighted value} of the cost terms with a weight (the segments of :meth:`residuals` divided by
        their weights: effort, contact forces, acceleration, state deviation, in that order)."""
        weights = dict(self.spec.cost_weights)
        values = dict.fromkeys(COSTS, 0.0)
        for r, lam in zip(self.residuals(X, U, A, forces), forces):
            ends = np.cumsum([self.nu, len(lam), self.nv, 2 * self.nv if self._deviation is not None else 0])
            for term, segment in zip(COSTS, np.split(r, ends[:-1])):
                values[term] += float(segment @ segment)
        return {term: values[term] / weights[term] for term in COSTS if weights.get(term)}

    def residual_jacobians(self, X, dynamics) -> list[tuple[np.ndarray, np.ndarray]]:
        """(dr_k/dx (n_r, 2 nv), dr_k/du (n_r, nu)) of every knot from its dynamics' Jacobians dynamics[k] =
        (a_x (nv, 2 nv), a_u (nv, nu), lambda_x, lambda_u)."""
        s, nv, nu = self.scale, self.nv, self.nu
        out = []
        for a_x, a_u, l_x, l_u in dynamics:
            out.append(([np.zeros((nu, 2 * nv)), s["contact_forces"] * l_x, s["acceleration"] * a_x],
                        [s["effort"] * np.eye(nu), s["contact_forces"] * l_u, s["acceleration"] * a_u]))
        if self._deviation is not None:
            ref, w = self.spec.state_reference, s["state_deviation"]
            D = self._deviations(X[:, :self.nq])[1]
            velocity = np.hstack([np.zeros((nv, nv)), np.diag(w * ref.velocity_weights)])
            for (rx, ru), Dk in zip(out, D):
                rx += [np.hstack([w * ref.configuration_weights[:, None] * Dk, np.zeros((nv, nv))]), velocity]
                ru += [np.zeros((2 * nv, nu))]
        return [(np.vstack(rx), np.vstack(ru)) for rx, ru in out]

    # ------------------------------------------------------------ rows

    def _heights(self, X, jac: bool) -> dict:
        """{(k, frame): (n . p - height, its Jacobian (2 nv,) or None)} of the swinging and touching-down feet,
        each frame's kinematics in one batched call over its knots."""
        sch, nq, nv = self.schedule, self.nq, self.nv
        out = {}
        for frame, contact in self.contacts.items():
            ks = [k for k in range(self.N + 1) if frame in sch.swing[k] or frame in sch.touchdown[k]]
            if not ks:
                continue
            n = np.asarray(contact.normal, float)
            Q = X[ks, :nq]
            z = frame_pose(self.model, Q, frame)[:, :3, 3] @ n - contact.height
            J = frame_jacobian(self.model, Q, frame, "world_aligned")[:, :3] if jac else None
            for i, k in enumerate(ks):
                out[k, frame] = (z[i], np.concatenate([n @ J[i], np.zeros(nv)]) if jac else None)
        return out

    def rows(self, X, forces, jacobians=None) -> list[Rows]:
        """The rows of every knot (module docstring): X (K, nq + nv), forces [lambda_k]; with Jacobians when
        ``jacobians`` [(lambda_x, lambda_u) per knot] (the forces' Jacobians) is given."""
        nq, nv, nu, sch = self.nq, self.nv, self.nu, self.schedule
        jac = jacobians is not None
        heights = self._heights(X, jac)
        out = []
        for k in range(self.N + 1):
            lam, q, v = forces[k], X[k, :nq], X[k, nq:]
            l_x, l_u = jacobians[k] if jac else (None, None)
            c, cx, cu, eq = [], [], [], []

            def add(value, jx, ju, equality):
                value = np.atleast_1d(value)
                c.append(value)
                eq.append(np.full(len(value), equality))
                if jac:
                    cx.append(jx if jx is not None else np.zeros((len(value), 2 * nv)))
                    cu.append(ju if ju is not None else np.zeros((len(value), nu)))

            for j, frame in enumerate(sch.held[k]):  # -P f <= 0: the force in the pyramid
                P, f = self.pyramids[frame], slice(j * sch.rows, j * sch.rows + 3)
                add(-P @ lam[f], -P @ l_x[f] if jac else None, -P @ l_u[f] if jac else None, False)
            for frame in sch.swing[k] + sch.touchdown[k]:  # above the plane, on it at a touchdown
                z, jz = heights[k, frame]
                down = frame in sch.touchdown[k]
                add(z if down else -z, ((jz if down else -jz)[None]) if jac else None, None, down)
            if k == self.N and self.goal is not None:
                self._goal_rows(q, v, add, jac)
            if not c:
                out.append(Rows(np.zeros(0), np.zeros((0, 2 * nv)), np.zeros((0, nu)), np.zeros(0, bool)))
            else:
                out.append(Rows(np.concatenate(c), np.vstack(cx) if jac else None, np.vstack(cu) if jac else None,
                                np.concatenate(eq)))
        return out

    def _goal_rows(self, q, v, add, jac):
        nv, target = self.nv, self.goal.target
        zeros = np.zeros((3, nv))
        if self.goal.q is not None:  # q_N (-) q_goal = 0 in the tangent space
            q_goal = np.asarray(self.goal.q, float)
            D = difference_derivatives(self.model, q_goal, q)[1] if jac else None
            add(difference(self.model, q_goal, q), np.hstack([D, np.zeros((nv, nv))]) if jac else None,
                None, True)
        if target is not None:
            T = frame_pose(self.model, q, target.frame)
            J = frame_jacobian(self.model, q, target.frame, "world_aligned") if jac else None
            if target.position is not None:
                add(T[:3, 3] - np.asarray(target.position, float), np.hstack([J[:3], zeros]) if jac else None,
                    None, True)
            if target.rotation is not None:
                err = _log3(np.asarray(target.rotation, float).T @ T[:3, :3])
                J_local = T[:3, :3].T @ J[3:] if jac else None
                add(err, np.hstack([_right_jacobian_inverse(err) @ J_local, zeros]) if jac else None, None, True)
        if self.goal_v is not None:
            idx = self.goal_v
            Iv = np.hstack([np.zeros((nv, nv)), np.eye(nv)])[idx]
            add(v[idx] - np.asarray(self.goal.v, float)[idx], Iv, None, True)

    # ------------------------------------------------------------ boxes

    def state_box(self, x) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) (2 nv,) of the step dx at a knot: joint and velocity limits minus the state (on 1-dof joints
        and velocities the tangent step is additive)."""
        nq, nv = self.nq, self.nv
        lo, hi = np.full(2 * nv, -np.inf), np.full(2 * nv, np.inf)
        lo[self.q_tangent], hi[self.q_tangent] = self.q_lo - x[self.q_index], self.q_hi - x[self.q_index]
        lo[nv:], hi[nv:] = -self.v_max - x[nq:], self.v_max - x[nq:]
        return lo, hi

    def quasi_static(self, q, frames) -> np.ndarray:
        """u (nu,): the least-norm actuated torques with which the motors and ``frames`` carry the robot at rest
        at q, g(q) = S u + J^T lambda in the least-squares sense (a fixed base without frames: gravity
        compensation; a floating base in flight: the joints' share, the base falls whatever u)."""
        rows = self.schedule.rows
        J = np.vstack([frame_jacobian(self.model, q, f, "world_aligned")[:rows] for f in frames]) if len(frames) \
            else np.zeros((0, self.nv))
        return np.linalg.lstsq(np.hstack([self.S, J.T]), gravity(self.model, q), rcond=None)[0][:self.nu]
