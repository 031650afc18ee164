"""The Gauss-Newton QP of multiple shooting (ShootingTranscription.qp) against finite differences of the problem
itself: its q, r are the cost's gradient in the tangent space, its [[Q, S^T], [S, R]] twice the residuals'
Jacobian squared, its dynamics the steps' Jacobians and gaps, its rows the knots' rows and their Jacobians; on a
Solo12 jump of 30 intervals (flight, touchdown, landing, crocoddyl's posture term, a frame goal) at a perturbed first
guess."""

import sys
from pathlib import Path

import numpy as np
import pytest

from pyoptc.ocp.methods import MultipleShooting
from pyoptc.ocp.shooting import ShootingTranscription

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
import legged_common as lc  # noqa: E402

EPS = 1e-6


@pytest.fixture(scope="module")
def jump():
    """(transcription, X, U, Evaluation, QP stages) of a 30-knot jump around its perturbed first guess."""
    prob = lc.jump_problem(30, timing="crocoddyl", posture=10.0)[0]
    spec = prob.spec()
    tr = ShootingTranscription(spec, MultipleShooting(30))
    X, U = tr.unpack(tr.arguments(spec).x0)
    rng = np.random.default_rng(7)
    X = tr.plus(X, 1e-2 * rng.standard_normal((len(X), 2 * tr.nv)))
    U = U + 0.1 * rng.standard_normal(U.shape)
    ev = tr.evaluate(X, U)
    assert ev is not None
    st = tr.qp(X, U, ev, 0.0).stages
    return tr, X, U, ev, st


def moved(tr, X, U, dX, dU, t):
    """(X (+) t dX, U + t dU)."""
    return tr.plus(X, t * dX), U + t * dU


def residuals(tr, X, U):
    ev = tr.evaluate(X, U)
    return tr.knots.residuals(X, U, ev.a, ev.forces, ev.deviations)


@pytest.mark.parametrize("seed", range(3))
def test_the_gradient_and_the_gauss_newton_hessian_are_the_costs(jump, seed):
    """Along random directions d: q^T dx + r^T du = d cost (central differences), and d^T H e = 2 (J d)^T (J e)
    with J d the residuals' central differences (the Gauss-Newton Hessian, without regularization)."""
    tr, X, U, ev, st = jump
    rng = np.random.default_rng(seed)
    K = tr.N + 1
    d = [(rng.standard_normal((K, 2 * tr.nv)), rng.standard_normal((K, tr.nu))) for _ in range(2)]
    cost = lambda t, dX, dU: tr.cost(*moved(tr, X, U, dX, dU, t), tr.evaluate(*moved(tr, X, U, dX, dU, t)))  # noqa
    dX, dU = d[0]
    slope = (cost(EPS, dX, dU) - cost(-EPS, dX, dU)) / (2 * EPS)
    model_slope = np.sum(st["q"][:K] * dX) + np.sum(st["r"][:K] * dU)
    assert model_slope == pytest.approx(slope, rel=1e-6, abs=1e-6)
    J = [(residuals(tr, *moved(tr, X, U, a, b, EPS)) - residuals(tr, *moved(tr, X, U, a, b, -EPS))) / (2 * EPS)
         for a, b in d]

    def quadratic(a, b):  # sum_k [dx; du]_a^T [[Q, S^T], [S, R]] [dx; du]_b
        (xa, ua), (xb, ub) = a, b
        return float(np.einsum("ki,kij,kj->", xa, st["Q"][:K], xb) + np.einsum("ki,kij,kj->", ua, st["S"][:K], xb)
                     + np.einsum("ki,kij,kj->", xa, st["S"][:K].transpose(0, 2, 1), ub)
                     + np.einsum("ki,kij,kj->", ua, st["R"][:K], ub))

    for a, b in ((0, 0), (0, 1), (1, 1)):
        expected = 2 * float(np.sum(J[a] * J[b]))
        assert quadratic(d[a], d[b]) == pytest.approx(expected, rel=1e-5, abs=1e-6 * (1 + abs(expected)))


def test_the_dynamics_and_the_rows_are_the_steps_and_the_knots(jump):
    """A, B are the steps' Jacobians and b the gaps (on a consistent trajectory, the solved plan, the gaps
    x_{k+1} (-) F_k(x_k, u_k) move by dx_{k+1} - A dx_k - B du_k), the rows' C, D those of the knots' rows, and lg,
    ug their bounds at the point (central differences)."""
    tr = jump[0]
    sol = lc.jump_problem(30, timing="crocoddyl", posture=10.0)[0].solve(method="multiple-shooting")
    assert sol.success, sol.message
    X, U = np.hstack([sol.q, sol.v]), sol.tau[:, tr.knots.act]
    ev = tr.evaluate(X, U)
    assert np.abs(ev.gaps).max() < 1e-10
    st = tr.qp(X, U, ev, 0.0).stages
    rng = np.random.default_rng(11)
    K = tr.N + 1
    dX, dU = rng.standard_normal((K, 2 * tr.nv)), rng.standard_normal((K, tr.nu))
    gaps = lambda t: tr.evaluate(*moved(tr, X, U, dX, dU, t)).gaps  # noqa: E731
    dgaps = (gaps(EPS) - gaps(-EPS)) / (2 * EPS)
    for k in range(tr.N):  # gap_{k+1} = x_{k+1} (-) F_k: d gap = dx_{k+1} - (A dx_k + B du_k)
        predicted = dX[k + 1] - (st["A"][k] @ dX[k] + st["B"][k] @ dU[k])
        np.testing.assert_allclose(dgaps[k + 1], predicted, atol=1e-5 * (1 + np.abs(predicted).max()))
    np.testing.assert_allclose(st["b"][:tr.N], -ev.gaps[1:], rtol=0, atol=0)
    bounds = lambda t: tr.bounds(*moved(tr, X, U, dX, dU, t), tr.evaluate(*moved(tr, X, U, dX, dU, t)))  # noqa
    (lg_p, ug_p), (lg_m, ug_m) = bounds(EPS), bounds(-EPS)
    lg0, ug0 = np.concatenate(st["lg"]), np.concatenate(st["ug"])
    rows = np.concatenate([C @ dx + D @ du for C, D, dx, du in zip(st["C"], st["D"], dX, dU)])
    # the bounds are -c(x) (and boxes minus the state): they move by -(C dx + D du)
    finite = np.isfinite(ug0)
    np.testing.assert_allclose(((ug_p - ug_m) / (2 * EPS))[finite], -rows[finite],
                               atol=1e-5 * (1 + np.abs(rows).max()))
    np.testing.assert_array_equal(np.isfinite(lg0), np.isfinite(lg_p))
    np.testing.assert_allclose(lg0, tr.bounds(X, U, ev)[0], rtol=0, atol=0)


@pytest.mark.parametrize("seed", range(2))
def test_the_secant_change_is_the_curvature_that_gauss_newton_leaves_out(jump, seed):
    """secant_change (pyoptc.ocp.shooting.secant) between the QPs at z (-) eps s and z (+) eps s, over 2 eps, at
    fixed multipliers m = (r0, pi, y), is the Hessian of Phi(z) = 2 r0^T r(z) - pi^T gaps(z) + y^T c(z) along s
    (the residuals', the steps' and the rows' second derivatives; c = -ug, or -lg, tr.bounds' rows): sum_k
    s_k^T y_k equals Phi's second difference along z (+) t s. Oracle: function values only. (The base's angular
    tangent of s and the base-pose entries of pi are zero, so that z (+) t s moves along its chart's own axes and
    the gaps' base pose (their (-) curvature, not the secant's) is not weighted.)"""
    from pyoptc.ocp.shooting.secant import secant_change
    tr, X, U, _, _ = jump
    rng = np.random.default_rng(20 + seed)
    K, nv = tr.N + 1, tr.nv
    s_x, s_u = rng.standard_normal((K, 2 * nv)), rng.standard_normal((K, tr.nu))
    s_x[:, 3:6] = 0.0
    r0 = rng.standard_normal(residuals(tr, X, U).shape)
    costates = rng.standard_normal((K + 1, 2 * nv))
    costates[:, :6] = 0.0
    lg, ug = tr.bounds(X, U, tr.evaluate(X, U))
    y = rng.standard_normal(len(ug))

    def phi(t):
        Xt, Ut = moved(tr, X, U, s_x, s_u, t)
        ev = tr.evaluate(Xt, Ut)
        lg_t, ug_t = tr.bounds(Xt, Ut, ev)
        c = np.where(np.isfinite(ug_t), -ug_t, np.where(np.isfinite(lg_t), -lg_t, 0.0))
        r = tr.knots.residuals(Xt, Ut, ev.a, ev.forces, ev.deviations)
        return 2 * np.sum(r0 * r) - np.sum(costates[1:K] * ev.gaps[1:]) + y @ c

    def qp(t):
        Xt, Ut = moved(tr, X, U, s_x, s_u, t)
        return tr.qp(Xt, Ut, tr.evaluate(Xt, Ut), 0.0)

    minus = qp(-EPS)
    change = secant_change(minus, qp(EPS), r0, costates, y) / (2 * EPS)
    predicted = float(np.sum(np.hstack([s_x, s_u]) * change))
    delta = 1e-4
    second = (phi(delta) - 2 * phi(0.0) + phi(-delta)) / delta ** 2
    assert abs(predicted) > 1.0  # (a curvature to find: Gauss-Newton's estimate of it is 0)
    assert predicted == pytest.approx(second, rel=1e-4)
