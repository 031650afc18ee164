"""The Lagrangian's curvature that the Gauss-Newton QP leaves out, knot by knot, by a structured secant.

ShootingTranscription.qp's stage Hessians are Gauss-Newton's, 2 J_r^T J_r: they leave out the residuals' second
derivatives (2 sum_i r_i d2 r_i), the steps' (pi_{k+1}^T d2 F_k) and the rows' (y_k^T d2 c_k). Where those matter,
the Solo12 jump's tail at the last barrier parameter (multipliers up to ~1e3, ~60 % of the model's curvature
along the step), full steps leave the rows by the square of the step, the corrected ones raise the barrier cost,
and the interior point crawls: 27-35 or 52-59 iterations by the round-off of its QPs, 28-32 with this estimate
(pyoptc.ocp.shooting.interior, which uses it at its last barrier parameter; docs/speed.md).

The Lagrangian is a sum of knot functions, each of its own (x_k, u_k) (the gaps' -pi_k^T x_k is linear in the
tangent space), so its Hessian is block diagonal by knot, and each block gets its own quasi-Newton estimate
(partitioned quasi-Newton: Griewank & Toint, Numer. Math. 39, 1982). The estimate B_k is of the omitted part alone,
from the structured secant of Dennis, Gay & Welsch (NL2SOL, ACM TOMS 7, 1981): along the step s_k,
y_k = (J_k(z+) - J_k(z))^T m+, with J_k the knot's Jacobians (the residuals', the step's, the rows') and m+ the
multipliers after the step (2 r+, pi_{k+1}, y_k): the change of the Lagrangian's gradient less its Gauss-Newton
part. B_k is updated by BFGS with Powell's damping (Powell 1978; Nocedal & Wright, Numerical Optimization, 2006,
Procedure 18.2), from B_k = 0 by the first pair with s^T y > 0 (the rank-one y y^T / s^T y), so that it stays
positive semi-definite, and the Riccati recursion's stage Hessians with it. It computes; this module must not
import the problem.
"""
from __future__ import annotations

import numpy as np


def row_multipliers(multiplier_lower, multiplier_upper, lower, upper, equality) -> np.ndarray:
    """The rows' multipliers y (the derivative of the Lagrangian along the rows C dx + D du), stacked as the
    QP's rows: multiplier_upper - multiplier_lower (OcpQpBarrierSystem's point, read on the masks lower, upper,
    equality of the sides with a bound; an equality's y is its multiplier_upper)."""
    return np.where(upper | equality, multiplier_upper, 0.0) - np.where(lower, multiplier_lower, 0.0)


def secant_change(before, after, residuals, costates, rows) -> np.ndarray:
    """(K, 2 nv + nu): y_k = (J_k(z+) - J_k(z))^T m+ per knot k = 0..N between the QPs ``before`` and ``after``
    a step (ShootingTranscription.qp's), at the multipliers m+ = (2 residuals (K, n_r), the costates pi_{k+1}
    (costates (N + 2, nx), OcpQpBarrierSystem's: of the dynamics into x_{k+1}), the rows' y (row_multipliers,
    stacked)): the change of the knot's Lagrangian gradient less its Gauss-Newton part (the module docstring)."""
    (st0, (rx0, ru0)), (st1, (rx1, ru1)) = (before.stages, before.residual_jacobians), \
        (after.stages, after.residual_jacobians)
    K, nx, w = len(residuals), rx0.shape[2], 2 * residuals
    y = np.concatenate([np.einsum("kri,kr->ki", rx1 - rx0, w), np.einsum("kri,kr->ki", ru1 - ru0, w)], axis=1)
    pi = costates[1:K]  # (the last knot goes to the copy stage, x_{N+1} = x_N: no curvature)
    y[:K - 1, :nx] += np.einsum("kri,kr->ki", st1["A"][:K - 1] - st0["A"][:K - 1], pi)
    y[:K - 1, nx:] += np.einsum("kri,kr->ki", st1["B"][:K - 1] - st0["B"][:K - 1], pi)
    C0, D0, C1, D1 = (np.concatenate(st[key][:K]) for st in (st0, st1) for key in ("C", "D"))
    counts = np.array([len(C) for C in st0["C"][:K]])
    held = counts > 0  # (the knots with rows: np.add.reduceat sums each one's)
    if held.any():
        y[held] += np.add.reduceat(np.hstack([C1 - C0, D1 - D0]) * rows[:counts.sum(), None],
                                   (np.cumsum(counts) - counts)[held], axis=0)
    return y


def damped_bfgs(B: np.ndarray, s: np.ndarray, y: np.ndarray) -> np.ndarray:
    """B (K, n, n) updated by the pairs s, y (K, n), knot by knot: BFGS with Powell's damping (y replaced by
    theta y + (1 - theta) B s where s^T y < 0.2 s^T B s, theta = 0.8 s^T B s / (s^T B s - s^T y)); where
    s^T B s = 0 (B = 0 along s, the first pair), the rank one y y^T / s^T y if s^T y > 0, else B as it is.
    Positive semi-definite stays so."""
    Bs = np.einsum("kij,kj->ki", B, s)
    sBs, sy = np.einsum("ki,ki->k", s, Bs), np.einsum("ki,ki->k", s, y)
    damped = sBs > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        theta = np.where(damped & (sy < 0.2 * sBs), 0.8 * sBs / (sBs - sy), 1.0)
        y = theta[:, None] * y + (1 - theta)[:, None] * Bs
        sy = np.einsum("ki,ki->k", s, y)
        take = damped | (sy > 0)
        new = np.einsum("ki,kj->kij", y, y) / np.where(take, sy, 1.0)[:, None, None]
        new -= np.where(damped, 1.0, 0.0)[:, None, None] * np.einsum("ki,kj->kij", Bs, Bs) / \
            np.where(damped, sBs, 1.0)[:, None, None]
    return B + np.where(take[:, None, None], new, 0.0)


def with_curvature(st: dict, B: np.ndarray) -> dict:
    """The QP ``st`` with B (K, nx + nu, nx + nu) added to its knots' [[Q, S^T], [S, R]] (the copy stage keeps
    its own)."""
    K, nx = len(B), st["Q"].shape[1]
    Q = st["Q"].copy()
    Q[:K] += B[:, :nx, :nx]
    return dict(st, Q=Q, S=st["S"] + B[:, nx:, :nx], R=st["R"] + B[:, nx:, nx:])
