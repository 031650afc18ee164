"""The costs and rows of multiple shooting at its knots, with their Jacobians in the tangent space.

Knot k holds the state x_k = (q_k, v_k) and the actuated torques u_k (tau = S u, S the actuated columns), which
act over interval k; the last knot's u_N sets only that knot's acceleration and forces (so that its forces are
held in the cone too). The cost is least squares, sum_k |r_k|^2, r_k = sqrt(w h) (each built-in term at knot k):
the effort tau^T tau, the contact forces |lambda|^2, the acceleration a^T a, the state deviation
|w_q e(q)|^2 + |w_v v|^2 (Problem.minimize_state_deviation; e from pyoptc.ocp.floating_base.Layout.deviation,
the same function the collocation methods integrate); the N + 1 knots each weigh h (the left rectangle over the
intervals, exact for the held torques and forces, and the last knot's terms). Rows c <= 0 (or = 0): the pyramid
P lambda >= 0 of the held feet (pyoptc.ocp.contacts.friction_pyramid), a swinging foot above its plane, a
touching-down foot on it, and at the last knot the goal (a configuration, a frame target; the final velocity on
the coordinates the held feet leave free). Joint, velocity and torque limits are boxes on the step. All knots
at once: residuals, their Jacobians and the rows stacked over the knots (numpy on (K, ...) arrays, the forces
lambda_k zero-padded to the widest held set's m entries), each frame's kinematics one batched call. This module
computes; it must not import the problem, the transcription or the solution.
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
        self._mapped = {}  # K -> the deviation mapped over K configurations, its Jacobian's nonzeros' (rows, cols)
        self.m = schedule.rows * max(len(held) for held in schedule.held)  # the forces' padded width
        self.goal = spec.goal
        self.goal_v = None
        if self.goal is not None and self.goal.v is not None:
            self.goal_v = free_velocity_coordinates(self.model, np.asarray(spec.q0, float), schedule.held[self.N],
                                                    schedule.rows)
        self._row_layout()

    # ------------------------------------------------------------ costs

    def _deviation_function(self) -> cs.Function:
        """(q, q_ref) -> (e (nv,), de/d(tangent of q) (nv, nv)): Layout.deviation and its Jacobian through
        dq/d(tangent) = d configuration_rate(q, v) / dv."""
        q, q_ref, v = cs.SX.sym("q", self.nq), cs.SX.sym("q_ref", self.nq), cs.SX.sym("v", self.nv)
        e = self.layout.deviation(q, q_ref)
        tangent = cs.jacobian(self.layout.configuration_rate(q, v), v)
        return cs.Function("deviation", [q, q_ref], [e, cs.mtimes(cs.jacobian(e, q), tangent)])

    def _deviations(self, Q) -> tuple[np.ndarray, np.ndarray]:
        """(e (K, nv), de/dq (K, nv, nv)) of the configurations Q (K, nq): one mapped call (its results read by
        their nonzeros: numpy's conversion of a sparse DM goes entry by entry, 3x slower)."""
        K, nv = len(Q), self.nv
        if K not in self._mapped:
            f = self._deviation.map(K)
            rows, cols = f.sparsity_out(1).get_triplet()
            self._mapped[K] = f, np.asarray(rows, int), np.asarray(cols, int)
        f, rows, cols = self._mapped[K]
        e, D = f(Q.T, self.spec.state_reference.q)
        dense = np.zeros((nv, K * nv))
        dense[rows, cols] = D.nonzeros()
        return np.reshape(e.nonzeros(), (K, nv)), dense.reshape(nv, K, nv).transpose(1, 0, 2)

    def deviations(self, X) -> tuple[np.ndarray, np.ndarray] | None:
        """(e (K, nv), de/dq (K, nv, nv)) of the states X' configurations, None without a state-deviation cost."""
        return self._deviations(X[:, :self.nq]) if self._deviation is not None else None

    def residuals(self, X, U, A, forces, deviations=None) -> np.ndarray:
        """R (K, n_r): r_k of every knot in rows (the cost is sum_k |r_k|^2), (effort, forces, acceleration, state
        deviation) segments of widths (nu, m, nv, 2 nv or 0); X (K, nq + nv), U (K, nu), A (K, nv), forces (K, m)
        (zero-padded, :attr:`m`); deviations: :meth:`deviations` of X when known."""
        s = self.scale
        parts = [s["effort"] * U, s["contact_forces"] * forces, s["acceleration"] * A]
        if self._deviation is not None:
            ref, w = self.spec.state_reference, s["state_deviation"]
            e = (deviations if deviations is not None else self.deviations(X))[0]
            parts += [w * ref.configuration_weights * e, w * ref.velocity_weights * X[:, self.nq:]]
        return np.hstack(parts)

    def term_values(self, X, U, A, forces) -> dict[str, float]:
        """{term: unweighted value} of the cost terms with a weight (the segments of :meth:`residuals` divided by
        their weights: effort, contact forces, acceleration, state deviation, in that order)."""
        weights = dict(self.spec.cost_weights)
        R = self.residuals(X, U, A, forces)
        ends = np.cumsum([self.nu, self.m, self.nv])
        values = {term: float(np.sum(segment * segment)) for term, segment in zip(COSTS, np.split(R, ends, axis=1))}
        return {term: values.get(term, 0.0) / weights[term] for term in COSTS if weights.get(term)}

    def residual_jacobians(self, X, a_x, a_u, l_x, l_u, deviations=None) -> tuple[np.ndarray, np.ndarray]:
        """(dR/dx (K, n_r, 2 nv), dR/du (K, n_r, nu)): the Jacobians of :meth:`residuals`' rows from the dynamics'
        a_x (K, nv, 2 nv), a_u (K, nv, nu), lambda_x (K, m, 2 nv), lambda_u (K, m, nu) (zero-padded)."""
        s, nv, nu, K = self.scale, self.nv, self.nu, len(X)
        rx = [np.zeros((K, nu, 2 * nv)), s["contact_forces"] * l_x, s["acceleration"] * a_x]
        ru = [np.broadcast_to(s["effort"] * np.eye(nu), (K, nu, nu)), s["contact_forces"] * l_u,
              s["acceleration"] * a_u]
        if self._deviation is not None:
            ref, w = self.spec.state_reference, s["state_deviation"]
            D = (deviations if deviations is not None else self.deviations(X))[1]
            configuration = np.concatenate([w * ref.configuration_weights[:, None] * D, np.zeros((K, nv, nv))], axis=2)
            velocity = np.hstack([np.zeros((nv, nv)), np.diag(w * ref.velocity_weights)])
            rx += [configuration, np.broadcast_to(velocity, (K, nv, 2 * nv))]
            ru += [np.zeros((K, 2 * nv, nu))]
        return np.concatenate(rx, axis=1), np.concatenate(ru, axis=1)

    # ------------------------------------------------------------ rows

    def _row_layout(self) -> None:
        """Where each knot's rows lie in the stacked rows (module docstring; knot by knot, in each: the held feet's
        pyramids, the swinging and touching-down feet's heights, then the goal at the last knot): per frame its
        pyramid's (knots, slots in lambda_k, first rows) and its heights' (knots, rows, touching down); the
        knots' first rows (self.row_starts (K + 1,), the last one where the goal's rows begin)."""
        sch = self.schedule
        self._pyramid_rows = {f: ([], [], []) for f in self.contacts}
        self._height_rows = {f: ([], [], []) for f in self.contacts}
        starts, row = [], 0
        for k in range(self.N + 1):
            starts.append(row)
            for j, frame in enumerate(sch.held[k]):  # -P f <= 0: the force in the pyramid
                for part, value in zip(self._pyramid_rows[frame], (k, j, row)):
                    part.append(value)
                row += len(self.pyramids[frame])
            for frame in sch.swing[k] + sch.touchdown[k]:  # above the plane, on it at a touchdown
                for part, value in zip(self._height_rows[frame], (k, row, frame in sch.touchdown[k])):
                    part.append(value)
                row += 1
        self.row_starts = np.array(starts + [row])
        self._eq = np.zeros(row, bool)
        for layout in (self._pyramid_rows, self._height_rows):
            for frame, parts in list(layout.items()):
                if parts[0]:
                    layout[frame] = tuple(np.asarray(part) for part in parts)
                else:
                    del layout[frame]  # (a frame never held, or never off the ground)
        for _, rows, down in self._height_rows.values():
            self._eq[rows] = down

    def rows(self, X, forces, l_x=None, l_u=None) -> Rows:
        """The rows of all knots stacked (knot k's: rows [row_starts[k], row_starts[k + 1]), the last knot's to the
        end): X (K, nq + nv), forces (K, m) (zero-padded); with Jacobians when the forces' l_x (K, m, 2 nv), l_u
        (K, m, nu) are given. Each frame's kinematics in one batched call over its knots."""
        nq, nv, nu, r = self.nq, self.nv, self.nu, self.schedule.rows
        jac = l_x is not None
        n = self.row_starts[-1]
        c = np.zeros(n)
        cx, cu = (np.zeros((n, 2 * nv)), np.zeros((n, nu))) if jac else (None, None)
        for frame, (ks, slots, first) in self._pyramid_rows.items():
            P, k = self.pyramids[frame], ks[:, None]
            f = (r * slots)[:, None] + np.arange(3)  # the frame's force in lambda_k
            rows = first[:, None] + np.arange(len(P))
            c[rows] = -forces[k, f] @ P.T
            if jac:
                cx[rows] = -P @ l_x[k, f]
                cu[rows] = -P @ l_u[k, f]
        for frame, (ks, rows, down) in self._height_rows.items():
            contact, sign = self.contacts[frame], np.where(down, 1.0, -1.0)
            normal = np.asarray(contact.normal, float)
            Q = X[ks, :nq]
            c[rows] = sign * (frame_pose(self.model, Q, frame)[:, :3, 3] @ normal - contact.height)
            if jac:
                cx[rows, :nv] = sign[:, None] * (normal @ frame_jacobian(self.model, Q, frame, "world_aligned")[:, :3])
        out = Rows(c, cx, cu, self._eq)
        if self.goal is not None:
            goal = []

            def add(value, jx, ju, equality):
                value = np.atleast_1d(value)
                goal.append(Rows(value, jx if jx is not None or not jac else np.zeros((len(value), 2 * nv)),
                                 ju if ju is not None or not jac else np.zeros((len(value), nu)),
                                 np.full(len(value), equality)))

            self._goal_rows(X[-1, :nq], X[-1, nq:], add, jac)
            parts = [out] + goal
            out = Rows(np.concatenate([p.c for p in parts]), np.vstack([p.cx for p in parts]) if jac else None,
                       np.vstack([p.cu for p in parts]) if jac else None, np.concatenate([p.eq for p in parts]))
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

    def state_box(self, X) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) (K, 2 nv) of the steps dx at the knots X (K, nq + nv): joint and velocity limits minus the
        state (on 1-dof joints and velocities the tangent step is additive)."""
        nq, nv = self.nq, self.nv
        lo, hi = np.full((len(X), 2 * nv), -np.inf), np.full((len(X), 2 * nv), np.inf)
        lo[:, self.q_tangent], hi[:, self.q_tangent] = self.q_lo - X[:, self.q_index], self.q_hi - X[:, self.q_index]
        lo[:, nv:], hi[:, nv:] = -self.v_max - X[:, nq:], self.v_max - X[:, nq:]
        return lo, hi

    def quasi_static(self, q, frames) -> np.ndarray:
        """u (nu,): the least-norm actuated torques with which the motors and ``frames`` carry the robot at rest
        at q, g(q) = S u + J^T lambda in the least-squares sense (a fixed base without frames: gravity
        compensation; a floating base in flight: the joints' share, the base falls whatever u)."""
        rows = self.schedule.rows
        J = np.vstack([frame_jacobian(self.model, q, f, "world_aligned")[:rows] for f in frames]) if len(frames) \
            else np.zeros((0, self.nv))
        return np.linalg.lstsq(np.hstack([self.S, J.T]), gravity(self.model, q), rcond=None)[0][:self.nu]
