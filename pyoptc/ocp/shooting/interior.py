"""An interior point for multiple shooting: one Riccati factorization an iteration, slacks and multipliers kept.

The SQP (pyoptc.ocp.shooting.sqp) solves each Gauss-Newton QP to its solution: a cold QP takes 8-18
interior-point iterations, each a Riccati factorization, and the Solo12 jump's 25 QPs took 326. This solver takes
one Newton step of the barrier problem an iteration instead, IPOPT's scheme (Waechter & Biegler, Math. Prog. 106,
2006) on the stage-wise Riccati recursion (FATROP's: Vanroye et al., IROS 2023). The rows of the QP at the iterate
(the pyramids, heights, goals and boxes of ShootingTranscription.qp; -lg and ug are each side's slack there) get
slacks s > 0 and multipliers lambda > 0 that are carried across the iterations. pyoptc.OcpQpBarrierSystem factors
the Newton system of that QP at the point once and gives its steps toward s o lambda = mu (for each mu while mu
falls at the point, and for the correction below: one solve each, so that an iteration costs one factorization; on
the jump 29 instead of 40, the same plan to the bit). The primal trial points are the SQP's closed-loop
rollouts with the Newton system's own gains (the rows held by their barrier weights lambda / s; the SQP caps its
polished QPs' weights at rollout.ROW_WEIGHT, which costs a second factorization: here the cap took as many
iterations and twice the factorizations, 66 against 34 on the Solo12 jump). The slacks move linearly, each by the
fraction to the boundary tau = max(0.99, 1 - mu), and the multipliers by their own fraction (IPOPT's alpha_z, kept
within [mu / (1e10 s), 1e10 mu / s]). The line search is the SQP's rule on the barrier cost phi = cost - mu sum
log s and the violation: the gaps, the equality rows, and s minus the row's own slack. A row whose own slack at
the trial point is above (1 - tau) times its slack before takes that slack as s (a primal barrier there, held by
the fraction to the boundary as the linear s is); the others keep the linear s, and the difference counts as
violation. Measured: with the slacks only pushed up to the rows' own, a row that moved toward its bound along a
rollout counted as violated, and the Talos squat's first step was cut to alpha 3e-3 for 100 iterations.

Where the first trial point is refused and its violation grew, IPOPT's second-order correction (Waechter & Biegler
2006, sec. 2.4) is tried once before the step is halved: the barrier step of the same system (point, linearization
and factorization) with each row moved to the trial point (corrected_bounds), rolled out at its own fraction to the
boundary. Near a solution the rows nearest their bounds (a landing's pyramid facets, slack ~1e-12) left them by
the square of a full step (the Maratos effect) and the merit took alpha 1/2 for 7 of the jump's 31 iterations;
with the correction the jump takes 29 iterations, the trot 16 instead of 19, the squat 9 instead of 10, and the
jump ends at a violation of 8e-15 instead of 2e-10. (The SQP's QPs corrected the same way
lost their warm starts on the jump, 100 iterations: docs/speed.md.)

mu starts at 1e-2 and falls by IPOPT's monotone rule, mu <- max(tol / 10, min(0.2 mu, mu^1.5)), once the barrier
problem is solved to 10 mu: the violation (max norm), the complementarity's spread max |s lambda - mu|, and the QP
model's predicted change of the cost relative to 1 + |phi|. IPOPT's reduced gradient stalls under the Gauss-Newton
Hessian (on the jump it stayed above 0.1 from mu = 2e-6 on). It converges when mu is at its floor, the violation is
<= tol and the model predicts, or a full step makes, a cost change <= tol_cost (1 + |phi|), the SQP's test.

At the last barrier parameter (mu at its floor) the knots' Hessians also get the curvature that Gauss-Newton
leaves out (the residuals', the steps' and the rows' second derivatives weighted by the multipliers), estimated
by a structured secant, a damped BFGS per knot from the change of the knots' Jacobians along each accepted step
(pyoptc.ocp.shooting.secant); a Newton system that cannot be factored with the estimate is factored again
without it, and the estimate starts again from 0. Why: with Gauss-Newton alone, the Solo12 jump's QPs perturbed by
1e-15 (benchmarks/bench_legged_roundoff.py) took 27-35 iterations in 13 of 16 runs and 52-59 in 3, a tail at
mu = 1e-9 where full steps left the rows by the square of the step and the corrected ones raised the cost (the
omitted part was ~60 % of the model's curvature along the step, multipliers up to ~1.7e3); with the estimate,
28-32 in all 16, the unperturbed jump 29 as before, the trot 16 and the squat 9 in 8 of 8 each, and the jump at
N = 20, where Gauss-Newton ended Maximum_Iterations_Exceeded, solves in 52. Why only there: the multipliers are
estimates of the solution's only then; from the first iteration the estimate left the jump unsolved after 100
iterations (3 of 3 seeds) and took the squat from 9 to 19 (from mu = 1e-3 on: the jump 38-54).

Measured (2026-12-25 02:00-02:06, alternating with the build before OcpQpBarrierSystem, load ~1; docs/speed.md):
the Solo12 jump 29 iterations and 29 factorizations, the fastest of 7 fresh solves 0.32-0.35 s (5 % faster than
with a factorization per barrier step; `benchmarks/bench_legged.py`: crocoddyl's FDDP 0.06-0.12 s in the same
runs, 4.0-5.6x; the SQP 25 iterations and 326 factorizations), the trot 16 iterations, 0.20-0.22 s, the Talos
squat 9, 0.09-0.12 s (the SQP 12 and 10). The plans are the SQP's (cost to 3e-10 relative). From a plan the SQP
is faster (its QPs warm start; the interior point starts again at mu = 1e-2: from the jump's own plan 11
iterations against 1), which is why Problem.solve uses it with guess=.
This module must not import the problem.
"""
from __future__ import annotations

import time

import numpy as np

from ..._core import OcpQpBarrierSystem
from ..solver import Arguments, Stats
from .rollout import closed_loop
from .secant import damped_bfgs, row_multipliers, secant_change, with_curvature
from .sqp import ShootingSQP

MU_INIT = 1e-2    # the first barrier parameter (1e-1 and 1e-3: as many iterations or more on the legged tasks)
PUSH = 1e-2       # the first slacks' floor (IPOPT's bound_push)
KAPPA_EPS = 10.0  # the barrier problem is solved at an error <= KAPPA_EPS mu
KAPPA_MU, THETA_MU = 0.2, 1.5  # mu <- min(KAPPA_MU mu, mu^THETA_MU) (IPOPT's defaults)
K_SIGMA = 1e10    # the multipliers within [mu / (K_SIGMA s), K_SIGMA mu / s] (IPOPT's kappa_Sigma)


def corrected_bounds(st: dict, dX, dU, trial_bounds, alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """(lg', ug') (the rows stacked over the stages of the QP ``st``, ShootingTranscription.qp) of a second-order
    correction of the step (dX (N + 1, nx), dU (N + 1, nu)) refused at alpha (Waechter & Biegler, Math. Prog. 106,
    2006, sec. 2.4): each row's linearization moved to the trial point, lg' = lg_t + alpha (C dx + D du), ug'
    likewise (infinite sides stay so), with (lg_t, ug_t) the rows' bounds there (ShootingTranscription.bounds,
    stacked), so that the step d' from the same point and linearization keeps c(trial) + J (d' - alpha d) within
    the bounds."""
    lg_t, ug_t = trial_bounds
    moved = np.concatenate([C @ dx + D @ du for C, D, dx, du in zip(st["C"], st["D"], dX, dU)])
    moved = np.concatenate([moved, np.zeros(len(lg_t) - len(moved))])  # (the copy stage has no rows)
    return lg_t + alpha * moved, ug_t + alpha * moved


class ShootingInteriorPoint(ShootingSQP):
    """The interior point of multiple shooting (module docstring), ``solver="interior-point"``. Its options are the
    SQP's (tol, tol_cost, max_iterations, regularization, h_merit, verbose; qp_tolerance is not read: there are
    no QPs solved to a tolerance)."""

    name = "interior-point"

    @staticmethod
    def _sides(lg, ug):
        """(lower, upper, equality) masks of the stacked rows: the sides with a finite bound, and the equalities."""
        eq = lg == ug
        return np.isfinite(lg) & ~eq, np.isfinite(ug) & ~eq, eq

    def _measure(self, tr, X, U, ev, s_lo, s_up, mu, floor_lo, floor_up):
        """((phi, l1, max, l2) of the point (the barrier cost and the violation's norms), its slacks): a row whose
        own slack is above its floor takes that slack, another one keeps s, and s minus its own slack is its
        violation."""
        lg, ug = tr.bounds(X, U, ev)
        lower, upper, eq = self._sides(lg, ug)
        s_lo = np.where(lower, np.where(-lg > floor_lo, -lg, s_lo), 1.0)
        s_up = np.where(upper, np.where(ug > floor_up, ug, s_up), 1.0)
        v = np.abs(np.concatenate([ev.gaps.ravel(), ug[eq], (s_lo + lg)[lower], (s_up - ug)[upper]]))
        phi = tr.cost(X, U, ev) - mu * (np.sum(np.log(s_lo[lower])) + np.sum(np.log(s_up[upper])))
        return (phi, float(v.sum()), float(v.max(initial=0.0)), float(np.sqrt(v @ v))), s_lo, s_up

    @staticmethod
    def _max_step(v, dv, mask, tau) -> float:
        """The largest alpha in (0, 1] with v + alpha dv >= (1 - tau) v on the mask."""
        shrinking = mask & (dv < 0)
        return float(min(1.0, np.min(-tau * v[shrinking] / dv[shrinking], initial=1.0)))

    def _correction(self, tr, st, system, X, U, ev, dX, dU, trial, alpha, gains, barrier, sides, tau):
        """IPOPT's second-order correction of the step (dX, dU) refused at alpha (Waechter & Biegler 2006, sec.
        2.4): the barrier step of the same system (point, factorization and mu ``barrier["mu"]``) with the rows
        moved to the trial point (corrected_bounds), rolled out at its own fraction to the boundary. (its result,
        that alpha, the trial point or None)."""
        N, (lower, upper) = tr.N, sides
        lg, ug = corrected_bounds(st, dX, dU, tr.bounds(*trial), alpha)
        corrected = system.step(barrier["mu"], lg=lg, ug=ug)
        if not corrected["ok"]:
            return corrected, 0.0, None
        s_lo, s_up = barrier["slack_lower"], barrier["slack_upper"]
        a = min(self._max_step(s_lo, corrected["slack_lower"], lower, tau),
                self._max_step(s_up, corrected["slack_upper"], upper, tau))
        return corrected, a, closed_loop(tr, X, U, corrected["x"][:N + 1], corrected["u"][:N + 1], a,
                                         corrected["feedback"] or gains, ev.gaps)

    def solve(self, transcription, arguments: Arguments) -> tuple[np.ndarray, Stats]:
        """Solve a pyoptc.ocp.shooting.ShootingTranscription from arguments.x0 (its packed first guess)."""
        tr, started = transcription, time.perf_counter()
        X, U, ev, refused = self._first_guess(tr, arguments, started)
        if refused:
            return refused
        N = tr.N
        lg, ug = tr.bounds(X, U, ev)
        lower, upper, eq = self._sides(lg, ug)
        mu, mu_min = MU_INIT, self.tol / 10
        s_lo = np.where(lower, np.maximum(-lg, PUSH), 1.0)
        s_up = np.where(upper, np.maximum(ug, PUSH), 1.0)
        l_lo, l_up = np.where(lower, mu / s_lo, 1.0), np.where(upper, mu / s_up, 0.0)  # (y = 0 on the equalities)
        point, s_lo, s_up = self._measure(tr, X, U, ev, s_lo, s_up, mu, (1 - 0.99) * s_lo, (1 - 0.99) * s_up)
        nu_merit, status, message = 1.0, "Maximum_Iterations_Exceeded", \
            f"not converged in {self.max_iterations} interior-point iterations"
        times = {"qp_assembly": 0.0, "qp": 0.0, "line_search": 0.0}
        factorizations, filter_, it, alphas = 0, [], 0, []
        nz = 2 * tr.nv + tr.nu
        secant, last = np.zeros((N + 1, nz, nz)), None  # (the secant's B_k; the last step's QP and point)
        for it in range(1, self.max_iterations + 1):
            t0 = time.perf_counter()
            qp = tr.qp(X, U, ev, self.regularization)
            st = qp.stages
            if last is not None and mu <= mu_min:  # (the secant at the last barrier parameter: the module docstring)
                before, X0, U0, costates, rows = last
                steps = np.hstack([tr.tangent(X0, X), U - U0])
                secant = damped_bfgs(secant, steps, secant_change(before, qp, qp.residuals, costates, rows))
                st = with_curvature(st, secant)
            t1 = time.perf_counter()
            system = OcpQpBarrierSystem(**st, slack_lower=s_lo, slack_upper=s_up, multiplier_lower=l_lo,
                                        multiplier_upper=l_up)
            factorizations += system.factorizations
            out = system.step(mu)
            if not out["ok"] and st is not qp.stages:  # (not factored with the secant's B: Gauss-Newton's alone)
                secant, st = np.zeros_like(secant), qp.stages
                system = OcpQpBarrierSystem(**st, slack_lower=s_lo, slack_upper=s_up, multiplier_lower=l_lo,
                                            multiplier_upper=l_up)
                factorizations += system.factorizations
                out = system.step(mu)
            while out["ok"]:  # the step at mu; mu falls while the barrier problem is solved here (s, lambda kept)
                dX, dU = out["x"][:N + 1], out["u"][:N + 1]
                dcost, curvature = self._model_change(st, dX, dU)
                spread = np.abs(np.concatenate([(s_lo * l_lo)[lower], (s_up * l_up)[upper]]) - mu).max(initial=0.0)
                error = max(point[2], float(spread), abs(dcost + 0.5 * curvature) / (1 + abs(point[0])))
                if mu <= mu_min or error > KAPPA_EPS * mu:
                    break
                mu, filter_ = max(mu_min, min(KAPPA_MU * mu, mu ** THETA_MU)), []
                point, s_lo, s_up = self._measure(tr, X, U, ev, s_lo, s_up, mu, np.inf, np.inf)  # (s kept)
                out = system.step(mu)
            times["qp_assembly"] += t1 - t0
            times["qp"] += time.perf_counter() - t1
            if not out["ok"]:
                status, message = "QP_Failed", f"the Newton system of iteration {it} is {out['status']!r}"
                break
            ds_lo, ds_up = out["slack_lower"], out["slack_upper"]
            gains = out["feedback"] or [np.zeros((tr.nu, 2 * tr.nv))] * (N + 1)
            tau = max(0.99, 1 - mu)
            a_primal = min(self._max_step(s_lo, ds_lo, lower, tau), self._max_step(s_up, ds_up, upper, tau))
            largest = max(float(np.abs(l_lo[lower]).max(initial=0.0)), float(np.abs(l_up[upper | eq]).max(initial=0.0)),
                          float(np.abs(out["costates"][1:]).max(initial=0.0)))
            nu_merit = max(nu_merit, 1.5 * largest)
            dphi = dcost - mu * (np.sum((ds_lo / s_lo)[lower]) + np.sum((ds_up / s_up)[upper]))
            if self.verbose:
                print(f"{it:4d} phi {point[0]:.8e} violation {point[2]:.1e} mu {mu:.1e} |step| "
                      f"{max(np.abs(dX).max(), np.abs(dU).max()):.1e} alpha_max {a_primal:.2g}", flush=True)
            converged = abs(dcost + 0.5 * curvature) <= self.tol_cost * (1 + abs(point[0]))
            if mu <= mu_min and point[2] <= self.tol and converged:
                status, message = "Solve_Succeeded", f"converged in {it} interior-point iterations (violation " \
                                                     f"{point[2]:.1e}, the model predicts no further cost change)"
                break
            t3 = time.perf_counter()
            barrier = dict(slack_lower=s_lo, slack_upper=s_up, multiplier_lower=l_lo, multiplier_upper=l_up, mu=mu)

            def along(step):  # the measure of trial points along a step's slacks
                return lambda Xn, Un, evn, alpha: self._measure(
                    tr, Xn, Un, evn, s_lo + alpha * step["slack_lower"], s_up + alpha * step["slack_upper"], mu,
                    (1 - tau) * s_lo, (1 - tau) * s_up)

            def acceptable(trial, alpha):
                return self._acceptable(point, trial[0], alpha, dphi, nu_merit, filter_)

            def correct(trial, measured, alpha):  # (where the refused first trial's violation grew)
                if measured[0][1] < point[1]:
                    return None
                corrected, a, second = self._correction(tr, st, system, X, U, ev, dX, dU, trial, alpha, gains,
                                                        barrier, (lower, upper), tau)
                measured = along(corrected)(*second, a) if second is not None else None
                if measured is None or not acceptable(measured, alpha):
                    return None
                taken["step"] = corrected
                if self.verbose:
                    print(f"       second-order correction: alpha {a:.3g}, violation {measured[0][2]:.1e}")
                return a, second, measured

            taken = {"step": out}
            found = self._backtrack(tr, X, U, dX, dU, gains, ev.gaps, a_primal, along(out), acceptable, correct)
            times["line_search"] += time.perf_counter() - t3
            if found is None:
                status, message = "Line_Search_Failed", f"no step along the Newton direction was accepted at " \
                                                        f"iteration {it} (violation {point[2]:.1e}, mu {mu:.1e})"
                break
            previous = self._leave(point, filter_)
            step = taken["step"]
            dl_lo, dl_up = step["multiplier_lower"], step["multiplier_upper"]
            a_dual = min(self._max_step(l_lo, dl_lo, lower, tau), self._max_step(l_up, dl_up, upper, tau))
            X0, U0 = X, U
            alpha, (X, U, ev), (point, s_lo, s_up) = found
            alphas.append(alpha)
            l_lo = np.where(lower, np.clip(l_lo + a_dual * dl_lo, mu / (K_SIGMA * s_lo), K_SIGMA * mu / s_lo), 1.0)
            l_up = np.where(upper, np.clip(l_up + a_dual * dl_up, mu / (K_SIGMA * s_up), K_SIGMA * mu / s_up),
                            np.where(eq, l_up + alpha * dl_up, 0.0))
            if self.verbose:
                print(f"       alpha {alpha:.3g}", flush=True)
            last = (qp, X0, U0, step["costates"], row_multipliers(l_lo, l_up, lower, upper, eq))
            if (mu <= mu_min and alpha == 1.0 and point[2] <= self.tol
                    and abs(previous - point[0]) <= self.tol_cost * (1 + abs(point[0]))):
                status, message = "Solve_Succeeded", f"converged in {it} interior-point iterations (violation " \
                                                     f"{point[2]:.1e})"
                break
        if status == "Maximum_Iterations_Exceeded":
            message += self._stalled(point[2], alphas)
        extra = {"qp_factorizations": factorizations, "violation": point[2], "barrier": mu,
                 "t_wall_nlp_f": times["line_search"], "t_wall_nlp_jac_g": times["qp_assembly"],
                 "t_wall_qp": times["qp"]}
        return self._stats(tr, X, U, status == "Solve_Succeeded", status, message, it, started, extra)
