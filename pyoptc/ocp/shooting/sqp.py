"""The SQP that solves a multiple-shooting transcription: Gauss-Newton steps from pyoptc.solve_ocp_qp, a line search.

Each iteration linearizes the steps, rows and boxes and takes the least-squares cost's Gauss-Newton Hessian
(ShootingTranscription.qp: crocoddyl's FDDP ignores the dynamics' curvature too), solves that QP with the C++
Riccati interior point, warm started from the previous QP's active set (where it still holds, a few Riccati
factorizations instead of 8-18 interior-point iterations: 9 of the Talos squat's 10 QPs), and searches along the step by closed-loop rollouts (pyoptc.ocp.shooting.rollout: the
QP's step with its feedback gains through the nonlinear steps, FDDP's). While the violation's l2 norm h is above
``h_merit`` a trial point is taken by a filter (OCS2's multiple-shooting SQP, Grandia et al. 2023: h shrinks by
a fraction or the cost drops by gamma h), against the current point and every earlier one of this regime
(Fletcher & Leyffer 2002: without that memory an arm reach cycled between cost and violation for 100
iterations, and the Solo12 jump took 23 iterations instead of 19); below it, by Armijo's rule on the l1 merit
cost + nu |violation|_1 with nu above the QP's multipliers (Nocedal & Wright 2006, sec. 18.3). Why both
(measured on the legged benchmarks): from a quasi-static first guess the l1 norm of ~3000 gaps grows
quadratically along a step and held alpha at ~1e-2; near the solution the filter took full Gauss-Newton steps
that traded violation for cost. Converged: the QP solved, the violation (max norm) <= tol, and the QP's model
predicts, or a full step makes, a cost change <= tol_cost (1 + cost) (the Gauss-Newton iteration converges
linearly; the stationarity stalls near 1e-5 while the cost has 9 digits). This module must not import the
problem.
"""
from __future__ import annotations

import time

import numpy as np

from ..._core import solve_ocp_qp
from ..solver import Arguments, Solver, Stats
from .rollout import ROW_WEIGHT, closed_loop


class ShootingSQP(Solver):
    """The Gauss-Newton SQP of multiple shooting (module docstring): tol (violation, max norm [m, rad, m/s,
    N]), tol_cost (relative cost change of a full step), max_iterations, regularization (added to the Hessian's
    diagonal), h_merit (the l2 violation below which the merit rule replaces the filter), qp_tolerance,
    verbose (one line per iteration)."""

    name = "sqp"

    def __init__(self, tol: float = 1e-8, tol_cost: float = 1e-10, max_iterations: int = 100,
                 regularization: float = 1e-8, h_merit: float = 1e-3, qp_tolerance: float = 1e-10,
                 verbose: bool = False):
        for key, value in (("tol", tol), ("tol_cost", tol_cost), ("h_merit", h_merit),
                           ("qp_tolerance", qp_tolerance)):
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value > 0):
                raise ValueError(f"ShootingSQP: {key} must be a positive number, got {value!r}")
        if not (isinstance(regularization, (int, float)) and np.isfinite(regularization) and regularization >= 0):
            raise ValueError(f"ShootingSQP: regularization must be >= 0, got {regularization!r}")
        if isinstance(max_iterations, bool) or not isinstance(max_iterations, (int, np.integer)) or max_iterations < 1:
            raise ValueError(f"ShootingSQP: max_iterations must be an integer >= 1, got {max_iterations!r}")
        self.tol, self.tol_cost, self.max_iterations = float(tol), float(tol_cost), int(max_iterations)
        self.regularization, self.h_merit, self.qp_tolerance = float(regularization), float(h_merit), float(qp_tolerance)
        self.verbose = verbose

    # ------------------------------------------------------------ the pieces of an iteration

    def _point(self, tr, X, U, ev):
        v = tr.violation(X, U, ev)
        return tr.cost(X, U, ev), float(v.sum()), float(v.max(initial=0.0)), float(np.sqrt(v @ v))

    def _acceptable(self, before, after, alpha, dcost, nu, filter_):
        """Whether a trial point ``after`` is taken from ``before`` (module docstring); ``filter_``: the (h, cost)
        pairs no new point may be dominated by (Fletcher & Leyffer 2002; Waechter & Biegler 2006, sec. 2.3)."""
        (c0, l10, _, h0), (c1, l11, _, h1) = before, after
        if h0 < self.h_merit:  # (with the merit's round-off: at a solution a step changes it by ~eps only)
            roundoff = 100 * np.finfo(float).eps * (1 + abs(c0) + nu * l10)
            return c1 + nu * l11 <= c0 + nu * l10 + 1e-4 * alpha * min(dcost - nu * l10, 0.0) + roundoff
        gamma, h_max = 1e-6, 1e6
        return h1 <= h_max and all(h1 <= (1 - gamma) * h or c1 <= c - gamma * h for h, c in [(h0, c0), *filter_])

    def _stalled(self, violation: float, alphas: list) -> str:
        """What Maximum_Iterations_Exceeded adds where the last 10 steps were cut to alpha <= 0.1: the Gauss-Newton
        model, without the curvature of the dynamics, predicts them poorly (measured: arm7 reaches with the effort
        cost alone, N = 20, alpha 2e-4 to 4e-3 for 60 iterations at a violation of 5e-9 to 3e-6; IPOPT on
        Hermite-Simpson, with the exact Hessian, solved them)."""
        recent = alphas[-10:]
        if len(recent) < 10 or max(recent) > 0.1:
            return ""
        return (f"; its last {len(recent)} steps were cut to alpha <= {max(recent):.1g} at a violation of "
                f"{violation:.1e}: the Gauss-Newton model lacks the curvature of the dynamics there (as on an arm "
                "with an effort cost alone), which method='hermite-simpson' has (IPOPT's exact Hessian)")

    def _leave(self, point, filter_) -> float:
        """The cost of the point left, which the filter keeps in its regime (no later point cycles back to it)."""
        if point[3] >= self.h_merit:
            filter_.append((point[3], point[0]))
        return point[0]

    @staticmethod
    def _backtrack(tr, X, U, dX, dU, gains, gaps, alpha, measure, acceptable, correct=None):
        """The first trial point along the step at alpha, alpha / 2, ... (to 1e-6) that ``acceptable(measured,
        alpha)`` takes: (alpha, (X, U, Evaluation), measured), or None; the trial points are closed-loop rollouts
        (pyoptc.ocp.shooting.rollout), ``measure(X, U, Evaluation, alpha)`` gives measured. ``correct(trial,
        measured, alpha)``, when given, is tried once where the first trial is refused: the same result or None."""
        first = True
        while alpha > 1e-6:
            trial = closed_loop(tr, X, U, dX, dU, alpha, gains, gaps)
            if trial is not None:
                measured = measure(*trial, alpha)
                if acceptable(measured, alpha):
                    return alpha, trial, measured
                corrected = correct(trial, measured, alpha) if first and correct is not None else None
                if corrected is not None:
                    return corrected
            first, alpha = False, alpha / 2
        return None

    @staticmethod
    def _largest_multiplier(out) -> float:
        """The largest |multiplier| of the QP's result: its rows' and boxes', and its dynamics' (the costates into
        x_1 .. x_N; x_0 is the QP's fixed start)."""
        largest = max((float(np.abs(m).max(initial=0.0)) for m in out["multipliers"]), default=0.0)
        return max(largest, float(np.abs(out["costates"][1:]).max(initial=0.0)))

    @staticmethod
    def _model_change(st, dX, dU) -> tuple[float, float]:
        """The QP model's linear and quadratic parts along the step (dX, dU) ((N + 1, nx), (N + 1, nu)):
        sum_k q_k^T dx_k + r_k^T du_k and sum_k dx_k^T Q_k dx_k + du_k^T (2 S_k dx_k + R_k du_k)."""
        n = len(dX)
        Q, S, R = st["Q"][:n], st["S"][:n], st["R"][:n]
        linear = float(np.sum(st["q"][:n] * dX) + np.sum(st["r"][:n] * dU))
        quadratic = float(np.einsum("ki,kij,kj->", dX, Q, dX) + np.einsum("ki,kij,kj->", dU, 2 * S, dX)
                          + np.einsum("ki,kij,kj->", dU, R, dU))
        return linear, quadratic

    # ------------------------------------------------------------ the iteration

    def solve(self, transcription, arguments: Arguments) -> tuple[np.ndarray, Stats]:
        """Solve a pyoptc.ocp.shooting.ShootingTranscription from arguments.x0 (its packed first guess)."""
        tr, started = transcription, time.perf_counter()
        X, U, ev, refused = self._first_guess(tr, arguments, started)
        return refused or self._iterate(tr, X, U, ev, started)

    def _first_guess(self, tr, arguments: Arguments, started: float):
        """(X, U, Evaluation, None) of the packed first guess, or (X, U, None, the Invalid_First_Guess result)."""
        if not getattr(getattr(tr, "method", None), "shooting", False):
            raise ValueError(f"solver={self.name!r} solves method='multiple-shooting' (a ShootingTranscription), not "
                             f"{type(tr).__name__}; use solver='ipopt' or 'fatrop' with collocation")
        X, U = tr.unpack(np.array(arguments.x0, float))
        try:
            ev = tr.evaluate(X, U, strict=True)
        except ValueError as error:  # (the dynamics' own words: e.g. a singular mass matrix, a projection)
            return X, U, None, self._stats(tr, X, U, False, "Invalid_First_Guess",
                                           f"the first guess's dynamics fail: {error}", 0, started, {})
        if ev is None:
            return X, U, None, self._stats(tr, X, U, False, "Invalid_First_Guess",
                                           "the first guess's dynamics are not finite", 0, started, {})
        return X, U, ev, None

    def _iterate(self, tr, X, U, ev, started):
        """The SQP's iterations from (X, U) (ev: their Evaluation)."""
        N, nv, nu = tr.N, tr.nv, tr.nu
        point = self._point(tr, X, U, ev)
        nu_merit, status, message = 1.0, "Maximum_Iterations_Exceeded", \
            f"not converged in {self.max_iterations} SQP iterations"
        times = {"qp_assembly": 0.0, "qp": 0.0, "line_search": 0.0}
        qp_iterations, it, filter_, active_set, warm_qps, factorizations, alphas = [], 0, [], None, 0, 0, []
        for it in range(1, self.max_iterations + 1):
            t0 = time.perf_counter()
            st = tr.qp(X, U, ev, self.regularization).stages
            t1 = time.perf_counter()
            out = solve_ocp_qp(**st, tolerance=self.qp_tolerance, feedback_weight=ROW_WEIGHT, active_set=active_set)
            t2 = time.perf_counter()
            active_set = out["active_set"] if out["converged"] else None  # (the next QP's guess)
            warm_qps += bool(out["warm_started"])
            factorizations += int(out["factorizations"])
            times["qp_assembly"] += t1 - t0
            times["qp"] += t2 - t1
            qp_iterations.append(int(out["iterations"]))
            dX, dU = np.asarray(out["x"]), np.asarray(out["u"])
            if not (np.all(np.isfinite(dX)) and np.all(np.isfinite(dU))):
                status, message = "QP_Failed", f"the QP of SQP iteration {it} ended {out['status']!r}"
                break
            gains = out["feedback"] or [np.zeros((nu, 2 * nv))] * (N + 1)  # (no factorization: open loop)
            dX, dU = dX[:N + 1], dU[:N + 1]
            if self.verbose:
                print(f"{it:4d} cost {point[0]:.8e} violation {point[2]:.1e} |step| "
                      f"{max(np.abs(dX).max(), np.abs(dU).max()):.1e} QP {out['iterations']} it {out['status']}",
                      flush=True)
            nu_merit = max(nu_merit, 1.5 * self._largest_multiplier(out))
            dcost, curvature = self._model_change(st, dX, dU)
            if (out["converged"] and point[2] <= self.tol
                    and abs(dcost + 0.5 * curvature) <= self.tol_cost * (1 + abs(point[0]))):
                status, message = "Solve_Succeeded", f"converged in {it} SQP iterations (violation {point[2]:.1e}, " \
                                                     "the QP predicts no further cost change)"
                break
            t3 = time.perf_counter()
            found = self._backtrack(tr, X, U, dX, dU, gains, ev.gaps, 1.0,
                                    lambda Xn, Un, evn, alpha: self._point(tr, Xn, Un, evn),
                                    lambda trial, alpha: self._acceptable(point, trial, alpha, dcost, nu_merit, filter_))
            times["line_search"] += time.perf_counter() - t3
            if found is None:
                status, message = "Line_Search_Failed", f"no step along the QP's direction was accepted at SQP " \
                                                        f"iteration {it} (violation {point[2]:.1e})"
                break
            previous = self._leave(point, filter_)
            alpha, (X, U, ev), point = found
            alphas.append(alpha)
            if self.verbose:
                print(f"       alpha {alpha:.3g}", flush=True)
            if (out["converged"] and alpha == 1.0 and point[2] <= self.tol
                    and abs(previous - point[0]) <= self.tol_cost * (1 + abs(point[0]))):
                status, message = "Solve_Succeeded", f"converged in {it} SQP iterations (violation {point[2]:.1e})"
                break
        if status == "Maximum_Iterations_Exceeded":
            message += self._stalled(point[2], alphas)
        if status in ("Line_Search_Failed", "Maximum_Iterations_Exceeded") and not out["converged"]:
            message += (f"; the last QP ended {out['status']!r} after {out['iterations']} interior-point iterations, so "
                        "its direction was not the QP's solution (far from a plan, the linearized rows may have none)")
        # (the split under CasADi's oracle names, so that Solution.timing reads it as an NLP solver's: the
        # evaluations of the steps, costs and rows; their derivatives and the QP's assembly; the QPs are the rest)
        extra = {"qp_iterations": qp_iterations, "qp_warm_starts": warm_qps, "qp_factorizations": factorizations, "violation": point[2], "t_wall_nlp_f": times["line_search"],
                 "t_wall_nlp_jac_g": times["qp_assembly"], "t_wall_qp": times["qp"]}
        return self._stats(tr, X, U, status == "Solve_Succeeded", status, message, it, started, extra)

    def _stats(self, tr, X, U, success, status, message, iterations, started, extra):
        return tr.pack(X, U), Stats(success=success, status=status, message=message, iterations=iterations,
                                    solve_time=time.perf_counter() - started, solver={"return_status": status,
                                                                                     **extra})
