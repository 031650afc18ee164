"""The multiple-shooting transcription of a ProblemSpec: trajectories, their evaluation, and the stage-wise QP.

A trajectory is X (N + 1, nq + nv) the knots' states and U (N + 1, nu) the knots' actuated torques (the last
one sets only the last knot's forces, see pyoptc.ocp.shooting.knots). :meth:`evaluate` rolls each interval's
step (pyoptc.ocp.shooting.step) from its own knot: the gaps x_{k+1} (-) F_k(x_k, u_k) (zero on a consistent
plan), the accelerations and forces; :meth:`qp` is the Gauss-Newton model of the problem around a trajectory in
the tangent space, stage by stage in pyoptc.solve_ocp_qp's form; :meth:`solve` runs a solver (its SQP,
pyoptc.ocp.shooting.sqp) and decodes the result into a Solution verified with the C++ core. It reads a spec; it
must not import the problem.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

from ..._core import difference, frame_pose, integrate
from ..guess import check_guess
from ..solution import Solution, judged
from ..solver import Arguments, Solver
from ..trajectory import Trajectory
from .knots import COSTS, Knots
from .schedule import ContactSchedule
from .interior import ShootingInteriorPoint
from .sqp import ShootingSQP
from .step import derivatives, dynamics, steps

#: what a multiple-shooting problem cannot hold yet (the spec's field, what to say)
UNSUPPORTED = (("waypoints", "waypoints"), ("path_constraints", "path constraints (nor collision avoidance)"),
               ("custom_costs", "custom costs"))


class QP(NamedTuple):
    """ShootingTranscription.qp's Gauss-Newton QP around a trajectory: its stages (pyoptc.solve_ocp_qp's keyword
    arguments), the boxes' row indices per stage, and the residuals r (K, n_r) with their Jacobians
    (dr/dx (K, n_r, 2 nv), dr/du (K, n_r, nu)) that its Hessian 2 J^T J is made of."""
    stages: dict
    boxes: list
    residuals: np.ndarray
    residual_jacobians: tuple[np.ndarray, np.ndarray]


def refuse(spec) -> None:
    """ValueError naming what in the spec multiple shooting does not take (and what to use instead)."""
    other = "; use method='hermite-simpson'"
    if spec.free_time:
        raise ValueError("multiple-shooting takes a fixed horizon (t_min = t_max)" + other)
    if spec.q0 is None:
        raise ValueError("multiple-shooting starts from a given state: set prob.start(q0, v0)")
    for field, words in UNSUPPORTED:
        if getattr(spec, field):
            raise ValueError(f"multiple-shooting does not take {words} yet" + other)
    terms = [term for term, weight in spec.cost_weights if weight and term not in COSTS]
    if terms:
        raise ValueError(f"multiple-shooting has the cost terms {', '.join(COSTS)}, not {', '.join(terms)}" + other)


def stage_rows(knots, rows, lo, hi) -> tuple[list, list, list, list, list]:
    """(C, D, lg, ug, boxes) per knot, in pyoptc.solve_ocp_qp's form lg <= C dx + D du <= ug: the knots' rows
    linearized (Knots.rows with Jacobians; lg = -c on the equalities, -inf on the others; ug = -c), then the
    boxes lo <= (dx, du) <= hi (lo, hi (K, 2 nv + nu)) on the entries with a finite bound as rows of the identity
    (boxes: their indices per knot). Built stacked, knot k's block [rows_k; boxes_k] after knot k - 1's, and
    split into views; for rows without Jacobians (rows.cx None) only (lg, ug), stacked."""
    nx = lo.shape[1] - knots.nu
    K, first = len(lo), knots.row_starts[:-1]
    n_rows = np.diff(np.append(first, len(rows.c)))
    k_box, box = np.nonzero(np.isfinite(lo) | np.isfinite(hi))
    n_box = np.bincount(k_box, minlength=K)
    starts = np.concatenate([[0], np.cumsum(n_rows + n_box)])
    at_row = np.repeat(starts[:-1] - first, n_rows) + np.arange(len(rows.c))  # the rows' places
    at_box = np.repeat(starts[:-1] + n_rows - np.cumsum(n_box) + n_box, n_box) + np.arange(len(box))
    lg, ug = np.zeros(starts[-1]), np.zeros(starts[-1])
    lg[at_row], ug[at_row] = np.where(rows.eq, -rows.c, -np.inf), -rows.c
    lg[at_box], ug[at_box] = lo[k_box, box], hi[k_box, box]
    if rows.cx is None:
        return lg, ug
    C, D = np.zeros((starts[-1], nx)), np.zeros((starts[-1], knots.nu))
    C[at_row], D[at_row] = rows.cx, rows.cu
    state = box < nx
    C[at_box[state], box[state]] = 1.0
    D[at_box[~state], box[~state] - nx] = 1.0
    stages = [slice(a, b) for a, b in zip(starts[:-1], starts[1:])]
    box_ends = np.concatenate([[0], np.cumsum(n_box)])
    return ([C[k] for k in stages], [D[k] for k in stages], [lg[k] for k in stages], [ug[k] for k in stages],
            [box[a:b] for a, b in zip(box_ends[:-1], box_ends[1:])])


@dataclass
class Evaluation:
    """A trajectory's dynamics: a (N + 1, nv), forces (N + 1, m) (lambda_k in the first entries of row k, zeros
    after: Knots.m), gaps (N + 1, 2 nv) (gaps[0]: x_0 (-) the start); deviations: its configurations' Knots.deviations
    (None without a state-deviation cost), computed once for the cost and the QP."""

    a: np.ndarray
    forces: np.ndarray
    gaps: np.ndarray
    deviations: tuple | None = None


class ShootingTranscription:
    """Multiple shooting of one spec on a :class:`pyoptc.ocp.methods.MultipleShooting` (module docstring).

    spec: the ProblemSpec (refused by name where it has what multiple shooting does not take); method: the
    method object (its N). The numbers of a solve (start, goal, bounds, weights, T) come from the spec given
    to :meth:`solve`."""

    def __init__(self, spec, method):
        self.method, self.N = method, method.N
        self._set(spec)

    def _set(self, spec) -> None:
        refuse(spec)
        self.spec = spec
        self.model = spec.reduced_model
        self.nq, self.nv = spec.nq, spec.nv
        self.T = float(spec.t_max)
        self.h = self.T / self.N
        self.schedule = ContactSchedule.of(spec.contacts, self.T, self.N)
        self.knots = Knots(spec, self.schedule, self.h)
        self.nu, self.S = self.knots.nu, self.knots.S
        self.x_start = np.r_[np.asarray(spec.q0, float), np.asarray(spec.v0, float)]

    # ------------------------------------------------------------ states in the tangent space

    def tangent(self, xa, xb) -> np.ndarray:
        """xb (-) xa (2 nv,), or (K, 2 nv) for stacked states (K, nq + nv): pyoptc.difference on q, v_b - v_a."""
        nq = self.nq
        return np.concatenate([difference(self.model, xa[..., :nq], xb[..., :nq]), xb[..., nq:] - xa[..., nq:]],
                              axis=-1)

    def plus(self, X, dX) -> np.ndarray:
        """X (+) dX for stacked states (K, nq + nv) and steps (K, 2 nv)."""
        nq, nv = self.nq, self.nv
        return np.hstack([integrate(self.model, X[:, :nq], dX[:, :nv]), X[:, nq:] + dX[:, nv:]])

    # ------------------------------------------------------------ a trajectory's dynamics, cost and violation

    def first_guess(self) -> tuple[np.ndarray, np.ndarray]:
        """(X, U): crocoddyl's warm start, the quasi-static torques with which the feet held over each interval
        carry the robot at its start (Knots.quasi_static), and the start state at every knot except over the
        flights (:meth:`ballistic_states`)."""
        q0 = self.x_start[:self.nq]
        U = np.array([self.knots.quasi_static(q0, self.schedule.held[k]) for k in range(self.N + 1)])
        return self.ballistic_states(), U.reshape(self.N + 1, self.nu)

    def ballistic_states(self) -> np.ndarray:
        """X (N + 1, nq + nv): the start state, rigidly carried along a free body's path over each flight (a run of
        intervals with no foot held): the goal frame's displacement d shared over the flights by their durations,
        over a flight of duration T the base moved by s d_i + up (g / 2) t (T - t) (s = t / T, up against
        gravity) with that path's velocity (zero at the touchdown knot: its state is after the impact); the start
        state at every knot without flights, a floating base or a goal position. From the quasi-static start the
        Solo12 jump's rollout landed short (60 SQP iterations at the limit); from this first guess 19."""
        nq, N, sch = self.nq, self.N, self.schedule
        X = np.tile(self.x_start, (N + 1, 1))
        goal = self.spec.goal
        target = goal.target if goal is not None else None
        if not self.spec.floating_base or target is None or target.position is None:
            return X
        starts = [k for k in range(N) if not sch.held[k] and (k == 0 or sch.held[k - 1])]
        flights = [(a, next((k for k in range(a, N + 1) if sch.held[k]), N)) for a in starts]
        gravity = np.asarray(self.model.gravity, float)
        g = float(np.linalg.norm(gravity))
        if not flights or g == 0.0:
            return X
        q0, up = self.x_start[:nq], -gravity / g
        d = np.asarray(target.position, float) - frame_pose(self.model, q0, target.frame)[:3, 3]
        # the world displacement of the base per unit of its tangent linear coordinates
        E = np.array([integrate(self.model, q0, e)[:3] - q0[:3] for e in np.eye(self.nv)[:3]]).T
        durations = np.array([b - a for a, b in flights], float)
        moved = np.zeros(3)
        for (a, b), share in zip(flights, durations / durations.sum()):
            T = (b - a) * self.h
            for k in range(a, N + 1):
                t = (k - a) * self.h
                s = min(t / T, 1.0)
                X[k, :3] = q0[:3] + moved + s * share * d + (0.5 * g * t * (T - t) if t < T else 0.0) * up
                if k < b:
                    X[k, nq:nq + 3] = np.linalg.solve(E, share * d / T + g * (T / 2 - t) * up)
            moved = moved + share * d
        return X

    def knot_dynamics(self, k: int, x, u) -> tuple[np.ndarray, np.ndarray]:
        """(a_k, lambda_k (m,), zero-padded) at knot k with the feet of held[k] (the last knot's: its own torque
        u_N)."""
        sch = self.schedule
        a, lam = dynamics(self.model, x[:self.nq], x[self.nq:], self.S @ u, sch.held[k], sch.kind)
        return a, np.concatenate([lam, np.zeros(self.knots.m - len(lam))])

    def evaluation(self, X, a, forces, gaps) -> Evaluation:
        """The Evaluation of the states X with their dynamics' a, forces and gaps."""
        return Evaluation(a, forces, gaps, self.knots.deviations(X))

    def evaluate(self, X, U, strict: bool = False) -> Evaluation | None:
        """The trajectory's Evaluation, or None where the dynamics or a projection refuse it (strict: their
        ValueError, which names the cause)."""
        gaps = np.zeros((self.N + 1, 2 * self.nv))
        gaps[0] = self.tangent(self.x_start, X[0])
        try:
            X1, A, forces = steps(self.model, self.schedule, self.h, X, U @ self.S.T, self.knots.m)
            a_N, lam = self.knot_dynamics(self.N, X[-1], U[-1])
        except ValueError:
            if strict:
                raise
            return None
        nq = self.nq
        gaps[1:, :self.nv] = difference(self.model, X1[:, :nq], X[1:, :nq])
        gaps[1:, self.nv:] = X[1:, nq:] - X1[:, nq:]
        a = np.vstack([A, a_N])
        finite = np.all(np.isfinite(gaps)) and np.all(np.isfinite(a))
        return self.evaluation(X, a, np.vstack([forces, lam]), gaps) if finite else None

    def cost(self, X, U, ev: Evaluation) -> float:
        R = self.knots.residuals(X, U, ev.a, ev.forces, ev.deviations)
        return float(np.sum(R * R))

    def violation(self, X, U, ev: Evaluation) -> np.ndarray:
        """|violations| of the gaps, the rows and the boxes (absolute values, one entry each)."""
        kn = self.knots
        rows = kn.rows(X, ev.forces)
        lo, hi = kn.state_box(X)
        return np.abs(np.concatenate([ev.gaps.ravel(), np.where(rows.eq, np.abs(rows.c), np.maximum(0.0, rows.c)),
                                      np.maximum(lo, 0.0).ravel(), np.maximum(-hi, 0.0).ravel(),
                                      np.maximum(np.abs(U) - kn.tau_max, 0.0).ravel()]))

    # ------------------------------------------------------------ the Gauss-Newton QP

    def qp(self, X, U, ev: Evaluation, regularization: float) -> QP:
        """The QP in the step (dx_k, du_k) around (X, U) (a :class:`QP`), its stages in pyoptc.solve_ocp_qp's form
        {A, B, b, Q, S, R, q, r, C, D, lg, ug, x_init}: min sum_k |r_k + R_k (dx_k, du_k)|^2 (+ regularization
        |(dx, du)|^2), dx_{k+1} = A_k dx_k + B_k du_k - gap_{k+1}, the knots' rows linearized, the boxes as rows
        (their indices per stage in ``boxes``); stage N + 1 a copy of the last state (solve_ocp_qp's last stage
        has no control, the last knot has u_N). The knots' blocks are computed stacked (K = N + 1 at once)."""
        kn, sch, nv, nu, act = self.knots, self.schedule, self.nv, self.nu, self.knots.act
        nx = 2 * nv
        Fx, Ft, a_x, a_t, l_x, l_t = derivatives(self.model, sch, self.h, X, U @ self.S.T, kn.m)
        a_u, l_u = a_t[:, :, act], l_t[:, :, act]  # (d/dtau S = the actuated columns)
        deviations = ev.deviations
        r = kn.residuals(X, U, ev.a, ev.forces, deviations)
        rx, ru = kn.residual_jacobians(X, a_x, a_u, l_x, l_u, deviations)
        rxT, ruT = rx.transpose(0, 2, 1), ru.transpose(0, 2, 1)
        Q, S, R = 2 * rxT @ rx + regularization * np.eye(nx), 2 * ruT @ rx, 2 * ruT @ ru + regularization * np.eye(nu)
        q, r_u = 2 * (rxT @ r[:, :, None])[:, :, 0], 2 * (ruT @ r[:, :, None])[:, :, 0]
        C, D, lg, ug, boxes = stage_rows(kn, kn.rows(X, ev.forces, l_x, l_u), *self._boxes(X, U))
        # (stacked arrays; the last knot's stage goes to the copy stage, which has the regularization only)
        st = {"A": np.concatenate([Fx, np.eye(nx)[None]]), "B": np.concatenate([Ft[:, :, act], np.zeros((1, nx, nu))]),
              "b": np.concatenate([-ev.gaps[1:], np.zeros((1, nx))]), "S": S, "R": R, "r": r_u,
              "Q": np.concatenate([Q, regularization * np.eye(nx)[None]]), "q": np.concatenate([q, np.zeros((1, nx))]),
              "C": C + [np.zeros((0, nx))], "D": D, "lg": lg + [np.zeros(0)], "ug": ug + [np.zeros(0)],
              "x_init": -ev.gaps[0]}
        return QP(st, boxes, r, (rx, ru))

    def _boxes(self, X, U) -> tuple[np.ndarray, np.ndarray]:
        """(lo, hi) (K, 2 nv + nu): the bounds of the step (dx_k, du_k) at (X, U) (x_0 free: x_init holds it)."""
        kn = self.knots
        lo, hi = kn.state_box(X)
        lo, hi = np.hstack([lo, -kn.tau_max - U]), np.hstack([hi, kn.tau_max - U])
        lo[0, :2 * self.nv], hi[0, :2 * self.nv] = -np.inf, np.inf
        return lo, hi

    def bounds(self, X, U, ev: Evaluation) -> tuple[np.ndarray, np.ndarray]:
        """(lg, ug): the bounds of :meth:`qp`'s rows at (X, U), stacked over its stages (where the step dz = 0
        sits in each row: -lg and ug are the rows' slacks there), without the Jacobians."""
        return stage_rows(self.knots, self.knots.rows(X, ev.forces), *self._boxes(X, U))

    # ------------------------------------------------------------ decision vectors, solving, decoding

    def pack(self, X, U) -> np.ndarray:
        return np.r_[X.ravel(), U.ravel()]

    def unpack(self, x) -> tuple[np.ndarray, np.ndarray]:
        n = (self.N + 1) * (self.nq + self.nv)
        return x[:n].reshape(self.N + 1, -1), x[n:].reshape(self.N + 1, self.nu)

    def arguments(self, spec, guess=None) -> Arguments:
        """The solve's Arguments: x0 the packed first guess (:meth:`first_guess`, or a previous Solution: a
        multiple-shooting one on this grid gives its knots and torques as they are; any other, of another N or
        method, its interpolation sampled at this grid's knots, on the same fraction of its horizon, as
        pyoptc.ocp.guess does for collocation); no bounds (they are the QP's rows)."""
        self._set(spec)
        X, U = self.first_guess()
        warm = False
        check_guess(guess, self.nq, self.nv)
        if guess is not None:
            trajectory = guess.trajectory
            if guess.method == self.method.name and guess.N == self.N:
                q, v, tau = trajectory.q, trajectory.v, trajectory.tau
                warm = bool(guess.success)
            else:
                if not (np.isfinite(guess.T) and guess.T > 0):
                    raise ValueError(f"guess has no horizon to sample (T = {guess.T}): warm start from a solved "
                                     "Solution")
                knots = guess.sample(np.linspace(0.0, 1.0, self.N + 1) * guess.T)
                q, v, tau = knots.q.copy(), knots.v, knots.tau
                with np.errstate(invalid="ignore", divide="ignore"):  # (a zero quaternion: refused below)
                    for i, _ in self.knots.layout.rotations:  # (an interpolated quaternion back onto the unit sphere)
                        q[:, i:i + 4] /= np.linalg.norm(q[:, i:i + 4], axis=1, keepdims=True)
            X, U = np.hstack([q, v]), np.asarray(tau, float)[:, self.knots.act]
            if not (np.all(np.isfinite(X)) and np.all(np.isfinite(U))):
                raise ValueError("guess has non-finite states or torques: warm start from a solved Solution")
        empty = np.zeros(0)
        return Arguments(self.pack(X, U), empty, empty, empty, empty, empty, warm_start=warm)

    def cost_terms(self, X, U, ev: Evaluation) -> dict[str, float]:
        """{term: unweighted value} of the spec's cost terms at a trajectory."""
        return self.knots.term_values(X, U, ev.a, ev.forces)

    def trajectory(self, X, U, ev: Evaluation | None) -> Trajectory:
        """The Trajectory of (X, U): the knots' q, v, a, tau = S u and the held feet's forces (zero elsewhere)."""
        nq, N, sch = self.nq, self.N, self.schedule
        a = ev.a if ev is not None else np.full((N + 1, self.nv), np.nan)
        forces = {f: np.zeros((N + 1, sch.rows)) for f in sch.frames}
        if ev is not None:
            for k in range(N + 1):
                for j, f in enumerate(sch.held[k]):
                    forces[f][k] = ev.forces[k][j * sch.rows:(j + 1) * sch.rows]
        return Trajectory(method=self.method, form="forward", T=self.T, t=np.linspace(0.0, self.T, N + 1),
                          q=X[:, :nq], v=X[:, nq:], a=a, tau=U @ self.S.T, contact_forces=forces)

    def solve(self, spec, guess=None, *, solver: Solver | None = None, verbose: bool = False) -> Solution:
        """Solve for ``spec`` from ``guess`` with ``solver`` (default: the interior point
        pyoptc.ocp.shooting.interior.ShootingInteriorPoint, or with a guess the SQP pyoptc.ocp.shooting.sqp.ShootingSQP,
        whose QPs warm start) and decode the result into a Solution verified with the C++ core (never raises on a
        failed solve)."""
        if solver is None:
            solver = ShootingInteriorPoint(verbose=verbose) if guess is None else ShootingSQP(verbose=verbose)
        if not isinstance(solver, ShootingSQP):
            raise ValueError(f"method='multiple-shooting' is solved by its own SQP (solver='sqp') or interior point "
                             f"(solver='interior-point'), not by {getattr(solver, 'name', type(solver).__name__)!r}")
        args = self.arguments(spec, guess)
        x, run = solver.solve(self, args)
        X, U = self.unpack(x)
        ev = self.evaluate(X, U) if np.all(np.isfinite(x)) else None
        terms = self.cost_terms(X, U, ev) if ev is not None else {}
        weights = {t: spec.weights[t] for t in terms}
        stats = replace(run, cost=sum(weights[t] * v for t, v in terms.items()) if ev is not None else float("nan"),
                        cost_terms=terms, cost_weights=weights)
        solution = Solution(spec, self.trajectory(X, U, ev), stats)
        return judged(solution) if solution.success else solution
