"""The interior point of multiple shooting (solver="interior-point", pyoptc.ocp.shooting.interior): the double
integrator's discrete minimum-norm control in closed form, a body carried by m g, the hopper's hop and Solo12's
squat at the SQP's cost with the same verdicts (Pinocchio's RNEA with the planned forces for Solo12), the same bits
twice, and failures and refusals by name (the Newton step itself: tests/ocp/test_ocp_qp_barrier_step.py)."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem
from pyoptc.ocp.shooting import ShootingInteriorPoint, ShootingSQP

from small_problems import MASS, SOLO12_FEET, G, body, hop, hopper, rest_to_rest, solo12_squat

METHOD = "multiple-shooting"


def solve(prob, solver="interior-point"):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # (the collocation-error warning of a first-order method)
        return prob.solve(method=METHOD, solver=solver)


def test_the_double_integrator_is_the_discrete_minimum_norm_control():
    """As the SQP's test: u = G^T (G G^T)^-1 x_N for the semi-implicit Euler system (no rows: the barrier is empty
    and the first Newton step is the solution)."""
    N, T, distance = 10, 2.0, 1.5
    sol = solve(rest_to_rest(N=N))
    assert sol.success, sol.message
    h = T / N
    A, B = np.array([[1.0, h], [0.0, 1.0]]), np.array([h * h, h]) / MASS
    Gm = np.column_stack([np.linalg.matrix_power(A, N - 1 - k) @ B for k in range(N)])
    u = Gm.T @ np.linalg.solve(Gm @ Gm.T, np.array([distance, 0.0]))
    assert np.abs(sol.tau[:N, 0] - u).max() < 1e-7 * np.abs(u).max()
    assert sol.q[-1, 0] == pytest.approx(distance, abs=1e-9) and abs(sol.v[-1, 0]) < 1e-9


def test_a_body_standing_on_its_foot_is_carried_by_m_g():
    model = body(com=[0.0, 0.0, 0.0])
    q0 = np.concatenate([[0.0, 0.0, 0.1], [0, 0, 0, 1]])
    prob = Problem(model, N=6, T=0.5).start(q0)
    prob.contact("foot", phases=[(0.0, 0.5)], friction=0.5)
    prob.goal(frame="body", position=q0[:3])
    sol = solve(prob.minimize_contact_forces(1e-3))
    assert sol.success, sol.message
    expected = np.array([0.0, 0.0, model.total_mass * G])
    assert np.abs(sol.contact_forces["foot"] - expected).max() < 1e-8 * expected[2]
    assert np.abs(sol.q - q0).max() < 1e-12 and np.abs(sol.v).max() < 1e-12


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
