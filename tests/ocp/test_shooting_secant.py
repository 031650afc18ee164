"""The structured secant of multiple shooting's interior point (pyoptc.ocp.shooting.secant): Powell's damped BFGS
knot by knot (the secant condition, positive semi-definiteness, the damping's rule), the rows' multipliers, and
the interior point with it: the Solo12 jump's iterations under round-off, and the Gauss-Newton fallback where
the Newton system with the estimate cannot be factored. (secant_change against the Lagrangian's second
differences: tests/ocp/test_shooting_qp.py.)"""

import sys
import warnings
from pathlib import Path
from unittest import mock

import numpy as np
import pytest

from pyoptc.ocp.shooting import secant
from pyoptc.ocp.shooting.transcription import ShootingTranscription

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
import legged_common as lc  # noqa: E402
from bench_legged_roundoff import perturbed_qp  # noqa: E402


def test_damped_bfgs_keeps_the_secant_condition_and_positive_semi_definiteness():
    """From B = 0: the rank one y y^T / s^T y (B s = y) where s^T y > 0, B unchanged where s^T y <= 0. From a
    positive definite B: B+ s = y where s^T y >= 0.2 s^T B s, else B+ s = theta y + (1 - theta) B s with
    s^T B+ s = 0.2 s^T B s (Powell's rule); B+ symmetric positive semi-definite in every case."""
    rng = np.random.default_rng(3)
    K, n = 40, 6
    s = rng.standard_normal((K, n))
    y = rng.standard_normal((K, n))
    y[::2] = np.sign(np.sum(s * y, axis=1))[::2, None] * y[::2]  # (every other pair with s^T y > 0)
    B = secant.damped_bfgs(np.zeros((K, n, n)), s, y)
    for k in range(K):
        if s[k] @ y[k] > 0:
            np.testing.assert_allclose(B[k] @ s[k], y[k], rtol=1e-12, atol=1e-12)
            np.testing.assert_allclose(B[k], np.outer(y[k], y[k]) / (s[k] @ y[k]), rtol=1e-13)
        else:
            assert not B[k].any()
    L = rng.standard_normal((K, n, n))
    B0 = L @ L.transpose(0, 2, 1) + 0.1 * np.eye(n)
    B1 = secant.damped_bfgs(B0, s, y)
    for k in range(K):
        Bs, sBs, sy = B0[k] @ s[k], s[k] @ B0[k] @ s[k], s[k] @ y[k]
        np.testing.assert_allclose(B1[k], B1[k].T, rtol=0, atol=1e-12 * np.abs(B1[k]).max())
        assert np.linalg.eigvalsh(B1[k]).min() > -1e-10 * np.abs(B1[k]).max()
        if sy >= 0.2 * sBs:
            np.testing.assert_allclose(B1[k] @ s[k], y[k], rtol=1e-10, atol=1e-10)
        else:
            theta = 0.8 * sBs / (sBs - sy)
            np.testing.assert_allclose(B1[k] @ s[k], theta * y[k] + (1 - theta) * Bs, rtol=1e-10, atol=1e-10)
            assert s[k] @ B1[k] @ s[k] == pytest.approx(0.2 * sBs, rel=1e-10)
    assert any(s[k] @ y[k] < 0.2 * s[k] @ B0[k] @ s[k] for k in range(K))  # (both branches ran)
    assert any(s[k] @ y[k] >= 0.2 * s[k] @ B0[k] @ s[k] for k in range(K))


def test_row_multipliers_are_the_upper_minus_the_lower():
    """y = multiplier_upper - multiplier_lower on the sides with a bound, the equality's multiplier_upper, 0 on a
    row without a bound."""
    lower = np.array([True, False, True, False, False])
    upper = np.array([True, True, False, False, False])
    eq = np.array([False, False, False, True, False])
    lo, up = np.array([1.0, 9.0, 2.0, 9.0, 9.0]), np.array([5.0, 3.0, 9.0, -4.0, 9.0])
    np.testing.assert_array_equal(secant.row_multipliers(lo, up, lower, upper, eq), [4.0, 3.0, -2.0, -4.0, 0.0])


def solve_jump(seed=0, patch=None):
    prob = lc.jump_problem(30, timing="crocoddyl", posture=10.0)[0]
    with mock.patch.object(ShootingTranscription, "qp", perturbed_qp(seed, ["Q", "S", "R"], 1e-15)), \
            warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        if patch is None:
            return prob.solve(method="multiple-shooting")
        with mock.patch("pyoptc.ocp.shooting.interior.damped_bfgs", patch):
            return prob.solve(method="multiple-shooting")


def test_the_jumps_iterations_do_not_depend_on_the_round_off_of_its_qps():
    """The Solo12 jump of bench_legged.py (N = 30) with its QPs' Q, S, R perturbed by 1e-15 relative
    (benchmarks/bench_legged_roundoff.py's seeds 3, 6 and 11): with Gauss-Newton's Hessian alone these took 52-59
    iterations, the others 27-35 (docs/speed.md); with the secant in the tail, 30-32, and the same plan."""
    from bench_legged import TASKS
    factory, N = TASKS["jump"]
    costs = []
    for seed in (3, 6, 11):
        prob = factory(N, 10.0)[0]
        with mock.patch.object(ShootingTranscription, "qp", perturbed_qp(seed, ["Q", "S", "R"], 1e-15)), \
                warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            sol = prob.solve(method="multiple-shooting")
        assert sol.success, sol.message
        assert sol.iterations <= 36, (seed, sol.iterations)
        costs.append(sol.cost)
    assert np.ptp(costs) <= 1e-7 * abs(costs[0])


def test_a_secant_estimate_the_newton_system_refuses_falls_back_to_gauss_newton():
    """With the estimate made indefinite (-1e8 I: the Newton system cannot be factored), each iteration of the
    tail is factored again without it: the plan is Gauss-Newton's alone (the estimate patched to 0), to the bit,
    at one more factorization per refused estimate."""
    def indefinite(B, s, y):
        return np.broadcast_to(-1e8 * np.eye(B.shape[1]), B.shape).copy()

    def zero(B, s, y):
        return np.zeros_like(B)

    refused, plain = solve_jump(patch=indefinite), solve_jump(patch=zero)
    assert plain.success and refused.success, (plain.message, refused.message)
    assert refused.iterations == plain.iterations
    np.testing.assert_array_equal(refused.q, plain.q)
    np.testing.assert_array_equal(refused.tau, plain.tau)
    extra = refused.stats.solver["qp_factorizations"] - plain.stats.solver["qp_factorizations"]
    assert extra >= 1
