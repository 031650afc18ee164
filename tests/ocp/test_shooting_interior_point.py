"""The interior point of multiple shooting (solver="interior-point", pyoptc.ocp.shooting.interior): the hopper's hop
and Solo12's squat at the SQP's cost with the same verdicts (Pinocchio's RNEA with the planned forces for Solo12),
the same bits twice, and failures and refusals by name (its closed forms, the double integrator and a body carried
by m g, with the SQP's in tests/ocp/test_multiple_shooting.py; the Newton step itself:
tests/ocp/test_ocp_qp_barrier_step.py)."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem
from pyoptc.ocp.shooting import ShootingInteriorPoint, ShootingSQP

from small_problems import SOLO12_FEET, hop, hopper, rest_to_rest, solo12_squat

METHOD = "multiple-shooting"


def solve(prob, solver="interior-point"):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # (the collocation-error warning of a first-order method)
        return prob.solve(method=METHOD, solver=solver)


@pytest.mark.parametrize("task", ["hop", "squat"])
def test_it_reaches_the_sqps_plan_and_its_verdicts(task):
    """The same local solution as the SQP's (cost to 1e-7 relative: both stop at tol_cost, the interior point at
    mu = tol / 10, inside the rows), no force in the hop's flight, the feet held exactly, verified."""
    if task == "hop":
        model = hopper()
        make = lambda: hop(model, 20)  # noqa: E731
    else:
        pair, _ = solo12_squat(10)
        make = lambda: solo12_squat(10)[1]  # noqa: E731
    ours, sqp = solve(make()), solve(make(), "sqp")
    assert ours.success and sqp.success, (ours.message, sqp.message)
    assert ours.stats.solver["return_status"] == "Solve_Succeeded" and "interior-point iterations" in ours.message
    assert ours.cost == pytest.approx(sqp.cost, rel=1e-7)
    check = ours.verify()
    assert check.passed, check.failures
    if task == "hop":
        flight = (ours.t > 0.3 + 1e-9) & (ours.t < 0.6 - 1e-9)
        assert np.all(ours.contact_forces["foot"][flight] == 0.0)
        assert check.contact["foot"]["slip"] < 1e-12 and check.contact["foot"]["penetration"] < 1e-9
    else:
        from held_frames import pin_rnea_with_forces
        from pyoptc.ocp.contacts import friction_pyramid

        for k in range(len(ours.t)):
            forces = {f: ours.contact_forces[f][k] for f in SOLO12_FEET}
            tau = pin_rnea_with_forces(pair, ours.q[k], ours.v[k], ours.a[k], forces)
            assert np.abs(tau - ours.tau[k]).max() < 1e-9 * (1 + np.abs(ours.tau).max())
            for f in SOLO12_FEET:
                assert np.all(friction_pyramid((0, 0, 1), 0.7) @ forces[f] >= -1e-9)


def test_a_plan_is_the_same_bits_each_time():
    model = hopper()
    a, b = solve(hop(model, 12)), solve(hop(model, 12))
    assert a.success and np.array_equal(a.q, b.q) and np.array_equal(a.tau, b.tau)
    assert a.iterations == b.iterations and a.stats.solver["qp_factorizations"] == b.stats.solver["qp_factorizations"]


def test_failures_and_refusals_are_named():
    pair, prob = solo12_squat(10)
    sol = prob.solve(method=METHOD, solver=ShootingInteriorPoint(max_iterations=1))
    assert not sol.success and sol.status == "Maximum_Iterations_Exceeded"
    assert "1 interior-point iterations" in sol.message
    b = pyoptc.ModelBuilder("body", mass=0.0, com=[0, 0, 0], inertia=np.zeros((3, 3)))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # (the model's and the problem's own warnings)
        massless = Problem(b.build(floating_base=True), N=4, T=1.0).start(np.r_[0, 0, 0, 0, 0, 0, 1.0])
        sol = massless.minimize_effort().solve(method=METHOD, solver="interior-point")
    assert not sol.success and sol.status == "Invalid_First_Guess" and "singular mass matrix" in sol.message
    with pytest.raises(ValueError, match="multiple-shooting"):
        rest_to_rest(N=6).solve(solver="interior-point")  # (Hermite-Simpson's NLP)
    with pytest.raises(ValueError, match="tol"):
        ShootingInteriorPoint(tol=0.0)
    assert isinstance(ShootingInteriorPoint(), ShootingSQP)  # (the SQP's options and line search)


def test_the_second_order_correction_moves_each_row_to_the_trial_point():
    """corrected_bounds (IPOPT's second-order correction, Waechter & Biegler 2006, sec. 2.4): where the rows are
    linear in the step, the trial's bounds are the linear prediction lg - alpha G dz and the correction gives the QP's
    own bounds back (the same step); a second-order error e of the rows' slacks at the trial moves both bounds by -e;
    infinite sides stay infinite."""
    from pyoptc.ocp.shooting.interior import corrected_bounds

    rng = np.random.default_rng(3)
    nx, nu, sizes = 3, 2, [4, 0, 5, 0]  # (the last stage: solve_ocp_qp's copy stage, no control and no rows)
    C = [rng.normal(size=(m, nx)) for m in sizes]
    D = [rng.normal(size=(m, nu)) for m in sizes[:-1]]
    lg = np.concatenate([np.where(rng.random(m) < 0.3, -np.inf, -rng.random(m)) for m in sizes])
    ug = np.concatenate([np.where(rng.random(m) < 0.3, np.inf, rng.random(m)) for m in sizes])
    st = {"C": C, "D": D}
    dX, dU, alpha = rng.normal(size=(3, nx)), rng.normal(size=(3, nu)), 0.7
    G_dz = np.concatenate([C[k] @ dX[k] + D[k] @ dU[k] for k in range(3)])  # (the copy stage has no rows)
    back = corrected_bounds(st, dX, dU, (lg - alpha * G_dz, ug - alpha * G_dz), alpha)
    for mine, theirs in zip(back, (lg, ug)):
        assert np.array_equal(np.isinf(mine), np.isinf(theirs))
        np.testing.assert_allclose(mine, theirs, rtol=0, atol=1e-14)
    e = rng.normal(size=len(G_dz)) * 1e-3  # the rows' values at the trial beyond the linear prediction
    moved = corrected_bounds(st, dX, dU, (lg - alpha * G_dz - e, ug - alpha * G_dz - e), alpha)
    np.testing.assert_allclose(moved[0], lg - e, rtol=0, atol=1e-14)
    np.testing.assert_allclose(moved[1], ug - e, rtol=0, atol=1e-14)


def test_a_stall_at_the_iteration_limit_says_what_to_use_instead():
    """Maximum_Iterations_Exceeded after 10 steps cut to alpha <= 0.1 names the cause and the method that has the
    missing curvature (both solvers share the rule); other endings add nothing."""
    solver = ShootingInteriorPoint()
    hint = solver._stalled(3.2e-6, [1.0, 0.5] + [2e-4] * 9 + [4e-3])
    assert "last 10 steps were cut to alpha <= 0.004" in hint and "3.2e-06" in hint and "hermite-simpson" in hint
    assert solver._stalled(3.2e-6, [2e-4] * 9 + [0.2]) == ""  # (a step of 0.2 among the last 10)
    assert solver._stalled(3.2e-6, [2e-4] * 9) == ""  # (fewer than 10 steps)
