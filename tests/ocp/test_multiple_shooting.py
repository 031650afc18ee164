"""Multiple shooting with exact contacts (method="multiple-shooting", pyoptc.ocp.shooting): the discrete minimum-norm
control of a double integrator in closed form, first-order convergence to Hermite-Simpson's cost, bodies carried by
m g, Solo12 checked by Pinocchio (RNEA with the planned forces, the feet where their phase began), a hop, files,
repeats and refusals (the step itself: tests/dynamics; the rollout's gains, the QP's: tests/ocp/test_ocp_qp.py)."""
from __future__ import annotations

import functools
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem, Solution
from pyoptc.ocp.shooting import ShootingSQP
from pyoptc.ocp.shooting.schedule import ContactSchedule

from pyoptc.ocp.shooting import sqp as sqp_module
from small_problems import G, MASS, SOLO12_FEET, body, hop, hopper, pendulum, rest_to_rest, solo12_squat

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "examples"))
import legged_common as lc  # noqa: E402

METHOD = "multiple-shooting"


def solve(prob, **options):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # (the collocation-error warning of a first-order method)
        return prob.solve(method=METHOD, **options)


@pytest.mark.parametrize("solver", ["interior-point", "sqp"])
def test_double_integrator_is_the_discrete_minimum_norm_control(solver):
    """A point mass from rest to rest: the semi-implicit Euler system x_{k+1} = A x_k + B u_k (A = [[1, h], [0, 1]],
    B = [h^2, h] / m) reaches x_N with the least sum u_k^2 for u = G^T (G G^T)^-1 x_N, G = [A^{N-1} B .. B]
    (the controllability Gramian's solution, computed here), by either solver."""
    N, T, distance = 10, 2.0, 1.5
    sol = solve(rest_to_rest(N=N), solver=solver)
    assert sol.success, sol.message
    h = T / N
    A, B = np.array([[1.0, h], [0.0, 1.0]]), np.array([h * h, h]) / MASS
    Gm = np.column_stack([np.linalg.matrix_power(A, N - 1 - k) @ B for k in range(N)])
    u = Gm.T @ np.linalg.solve(Gm @ Gm.T, np.array([distance, 0.0]))
    assert np.abs(sol.tau[:N, 0] - u).max() < 1e-7 * np.abs(u).max()
    assert abs(sol.tau[N, 0]) < 1e-7 * np.abs(u).max()  # the last knot's torque moves nothing: it costs only
    assert sol.cost == pytest.approx(h * u @ u, rel=1e-8)
    assert sol.q[-1, 0] == pytest.approx(distance, abs=1e-9) and abs(sol.v[-1, 0]) < 1e-9
    check = sol.verify()
    assert check.passed, check.failures
    assert check.defect["v"] < 1e-9 and check.rnea_defect < 1e-9


def test_the_cost_converges_to_hermite_simpsons():
    """A pendulum swing-up by effort: the shooting cost's error against Hermite-Simpson's (fourth order, N = 80)
    shrinks at least like h as h halves (measured: by 4x, second order on this smooth problem)."""
    def prob(N):
        return Problem(pendulum(), N=N, T=1.0).start([0.0]).goal([2.0]).minimize_effort()

    reference = prob(80).solve().cost
    errors = []
    for N in (20, 40, 80):
        sol = solve(prob(N))
        assert sol.success, sol.message
        errors.append(abs(sol.cost - reference))
    ratios = np.array(errors[1:]) / np.array(errors[:-1])
    assert np.all(ratios < 0.6) and errors[-1] < 1e-3 * reference, (errors, ratios)


@pytest.mark.parametrize("solver", ["interior-point", "sqp"])
@pytest.mark.parametrize("kind", ["point", "surface"])
def test_a_body_standing_on_one_contact_is_carried_by_m_g(kind, solver):
    model = body(com=[0.0, 0.0, 0.0])
    q0 = np.concatenate([[0.0, 0.0, 0.1], [0, 0, 0, 1]])
    prob = Problem(model, N=6, T=0.5).start(q0)
    prob.contact("foot", phases=[(0.0, 0.5)], kind=kind, friction=0.5)
    prob.goal(frame="body", position=[0.0, 0.0, 0.1])
    prob.minimize_contact_forces(1e-3)
    sol = solve(prob, solver=solver)
    assert sol.success, sol.message
    expected = np.zeros(3 if kind == "point" else 6)
    expected[2] = model.total_mass * G
    assert np.abs(sol.contact_forces["foot"] - expected).max() < 1e-8 * expected[2]
    assert np.abs(sol.q - q0).max() < 1e-12 and np.abs(sol.v).max() < 1e-12


@functools.lru_cache(maxsize=None)
def solo12_plan():
    pair, prob = solo12_squat(10)
    return pair, prob, solve(prob)


def test_solo12_squats_with_exact_contacts_checked_by_pinocchio():
    """Solo12 lowers its base on four feet: at every knot Pinocchio's RNEA with the planned forces gives the
    planned torques (0 on the base), each foot stays where it started (Pinocchio's kinematics), the forces lie in
    the pyramid, and the goal is met."""
    import pinocchio as pin
    from held_frames import pin_rnea_with_forces
    from pyoptc.ocp.contacts import friction_pyramid

    pair, prob, sol = solo12_plan()
    assert sol.success, sol.message
    pm, data = pair.pin, pair.data
    for k in range(prob.N + 1):
        forces = {f: sol.contact_forces[f][k] for f in SOLO12_FEET}
        tau = pin_rnea_with_forces(pair, sol.q[k], sol.v[k], sol.a[k], forces)
        assert np.abs(tau - sol.tau[k]).max() < 1e-9 * (1 + np.abs(sol.tau).max())
        pin.framesForwardKinematics(pm, data, pair.q_to_pin(sol.q[k]))
        for f in SOLO12_FEET:
            start = pyoptc.frame_pose(pair.model, sol.q[0], f)[:3, 3]
            assert np.abs(data.oMf[pm.getFrameId(f)].translation - start).max() < 1e-12
            assert np.all(friction_pyramid((0, 0, 1), 0.7) @ forces[f] >= -1e-9)
    base = pyoptc.frame_pose(pair.model, sol.q[-1], "base_link")
    assert np.abs(base[:3, 3] - (sol.q[0, :3] + [0, 0, -0.03])).max() < 1e-8
    assert np.abs(sol.v[-1]).max() < 1e-8
    check = sol.verify()
    assert check.passed, check.failures
    assert max(check.defect.values()) < 1e-8


def test_the_hopper_leaves_the_ground_and_lands_exactly():
    """The hopper's stance, flight, stance: no force in flight, the foot above the ground there and on it at the
    touchdown, where it then stays; the rows' verdict passes."""
    model = hopper()
    prob = hop(model, 20)
    sol = solve(prob)
    assert sol.success, sol.message
    foot = pyoptc.frame_pose(model, sol.q, "foot")[:, :3, 3]
    flight = (sol.t > 0.3 + 1e-9) & (sol.t < 0.6 - 1e-9)
    assert np.all(sol.contact_forces["foot"][flight] == 0.0)
    assert foot[flight, 2].max() > 0.05 and foot[flight, 2].min() > 0.0
    landed = sol.t >= 0.6 - 1e-9
    assert np.abs(foot[landed] - foot[landed][0]).max() < 1e-12 and abs(foot[landed][0, 2]) < 1e-9
    check = sol.verify()
    assert check.passed, check.failures
    assert check.contact["foot"]["slip"] < 1e-12 and check.contact["foot"]["penetration"] < 1e-9


def test_a_plan_is_the_same_bits_each_time_and_survives_its_file(tmp_path):
    pair, prob, sol = solo12_plan()
    again = solve(prob)
    assert np.array_equal(again.q, sol.q) and np.array_equal(again.tau, sol.tau)
    path = tmp_path / "plan.json"
    sol.to_json(path)
    loaded = Solution.from_json(path, model=pair.model)
    assert loaded.method == METHOD and np.array_equal(loaded.q, sol.q)
    assert loaded.verify().passed


def test_a_plan_of_another_grid_or_method_warm_starts_it_at_its_knots():
    """guess= across N and method, as the collocation methods take it: a shooting plan on N = 10 starts N = 20 at
    its own knots (every other fine knot; the Euclidean coordinates halfway between them on the others), a
    Hermite-Simpson plan by its interpolation; both end at the cold solve's optimum. Another robot's is refused."""
    from pyoptc.ocp.methods import MultipleShooting
    from pyoptc.ocp.shooting import ShootingTranscription

    model = hopper()
    cold = solve(hop(model, 20))
    coarse = solve(hop(model, 10))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # (N = 10 is coarse for Hermite-Simpson too)
        collocated = hop(model, 10).solve()
    assert cold.success and coarse.success and collocated.success
    spec = hop(model, 20).spec()
    tr = ShootingTranscription(spec, MultipleShooting(20))
    X, U = tr.unpack(tr.arguments(spec, coarse).x0)
    nq, E = model.nq, coarse.layout.euclidean
    at = functools.partial(np.allclose, rtol=0, atol=1e-14)  # (the knots' times / h to round-off)
    assert at(X[::2, :nq], coarse.q) and at(X[::2, nq:], coarse.v)
    assert at(X[1::2, E], 0.5 * (coarse.q[:-1, E] + coarse.q[1:, E]))
    assert at(U[:-1:2], coarse.tau[:-1, tr.knots.act]) and at(U[1::2], coarse.tau[:-1, tr.knots.act])
    for guess in (coarse, collocated):
        warm = solve(hop(model, 20), guess=guess)
        assert warm.success, warm.message
        assert warm.cost == pytest.approx(cold.cost, rel=1e-7)
        assert np.abs(warm.q - cold.q).max() < 1e-5
    other = solve(rest_to_rest(N=10))
    with pytest.raises(ValueError, match="same robot"):
        solve(hop(model, 20), guess=other)


def test_the_schedule_holds_the_feet_over_whole_intervals():
    """Phases on a grid of 0.1 s: a foot is held over an interval only when both its knots are in one phase, it
    touches down at a phase's first knot, it swings at the knots outside its phases."""
    model = body()
    prob = Problem(model, N=10, T=1.0).start(np.concatenate([[0, 0, 0.1], [0, 0, 0, 1]]))
    prob.contact("foot", phases=[(0.0, 0.3), (0.6, 1.0)]).minimize_contact_forces(1e-3)
    sch = ContactSchedule.of(prob.spec().contacts, 1.0, 10)
    assert [bool(h) for h in sch.held[:10]] == [True] * 3 + [False] * 3 + [True] * 4
    assert [k for k in range(11) if sch.touchdown[k]] == [6]
    assert [k for k in range(11) if sch.swing[k]] == [4, 5]
    assert [k for k in range(10) if sch.touching[k]] == [0, 1, 2, 5, 6, 7, 8, 9]


def standing_body():
    prob = Problem(body(), N=6, T=1.0).start(np.concatenate([[0, 0, 0.1], [0, 0, 0, 1]]))
    return prob.contact("foot", phases=[(0.0, 1.0)]).minimize_contact_forces(1e-3)


@pytest.mark.parametrize("change, message", [
    (lambda p: p.waypoint(0.5, q=p.q0), "waypoints"),
    (lambda p: p.minimize_torque_rate(1.0), "torque_rate"),
    (lambda p: p.path_constraint(lambda q, v, tau: q[0], upper=1.0), "path constraints"),
    (lambda p: p.minimize(lambda q, v, tau: q[0] ** 2), "custom costs"),
])
def test_what_it_does_not_take_is_refused_by_name(change, message):
    prob = rest_to_rest(N=6)
    change(prob)
    with pytest.raises(ValueError, match=message):
        prob.solve(method=METHOD)


def test_free_time_options_and_other_solvers_are_refused_by_name():
    free = Problem(pendulum(), N=6, T=(0.5, 2.0)).start([0.0]).goal([1.0]).minimize_effort()
    with pytest.raises(ValueError, match="fixed horizon"):
        free.solve(method=METHOD)
    prob = rest_to_rest(N=6)
    with pytest.raises(ValueError, match="hessian"):
        prob.solve(method=METHOD, hessian="gauss-newton")
    with pytest.raises(ValueError, match="own SQP"):
        prob.solve(method=METHOD, solver="ipopt")
    with pytest.raises(ValueError, match="multiple-shooting"):
        prob.solve(solver="sqp")  # (Hermite-Simpson's NLP)
    for bad in ({"tol": -1.0}, {"max_iterations": 0}, {"regularization": float("nan")}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            ShootingSQP(**bad)
    with pytest.raises(ValueError, match="base_orientation"):
        standing_body().minimize_base_orientation(1.0).solve(method=METHOD)
    mixed = standing_body()
    mixed.contact("body", phases=[(0.0, 1.0)], kind="surface", height=0.1)
    with pytest.raises(ValueError, match="one kind"):
        mixed.solve(method=METHOD)


def test_a_failed_solve_says_so():
    """An iteration limit: success False, a status and a message, never an exception."""
    pair, prob = solo12_squat(10)
    sol = prob.solve(method=METHOD, solver=ShootingSQP(max_iterations=1))
    assert not sol.success and sol.status == "Maximum_Iterations_Exceeded" and "1 SQP iterations" in sol.message


def test_a_failed_solve_names_a_qp_that_did_not_converge(monkeypatch):
    """Every QP cut at one interior-point iteration (none converges): the failure's message says that the last
    QP's direction was not its solution, with the QP's own status."""
    solve_qp = sqp_module.solve_ocp_qp
    monkeypatch.setattr(sqp_module, "solve_ocp_qp", lambda **kw: solve_qp(**kw, max_iterations=1))
    pair, prob = solo12_squat(10)
    sol = prob.solve(method=METHOD, solver=ShootingSQP(max_iterations=3))
    assert not sol.success and sol.status in ("Line_Search_Failed", "Maximum_Iterations_Exceeded")
    assert "the last QP ended 'max_iterations' after 1 interior-point iterations" in sol.message, sol.message


def test_a_first_guess_the_dynamics_refuse_is_a_failure_naming_the_cause():
    """A free body whose inertia vanishes (a massless floating root, as some URDFs of pybullet_data have): the
    solve fails with the dynamics' own words, as Hermite-Simpson's transcription refuses it."""
    b = pyoptc.ModelBuilder("body", mass=0.0, com=[0, 0, 0], inertia=np.zeros((3, 3)))
    model = b.build(floating_base=True)
    prob = Problem(model, N=4, T=1.0).start(np.r_[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]).minimize_effort()
    sol = prob.solve(method=METHOD)
    assert not sol.success and sol.status == "Invalid_First_Guess" and "singular mass matrix" in sol.message



def test_between_knots_the_base_turns_along_the_geodesic():
    """Sampled between knots, a plan's base orientation is R_k Exp(s Log(R_k^T R_k+1)) (Pinocchio's exp3 and log3
    on rotation matrices, not pyoptc's quaternions), at every interval at once, whatever the knots' rotations
    (random ones here, up to ~2.5 rad apart, some quaternions of negative w)."""
    import dataclasses

    import pinocchio as pin

    _, prob, sol = solo12_plan()
    rng = np.random.default_rng(5)
    quats = rng.normal(size=(prob.N + 1, 4))
    quats /= np.linalg.norm(quats, axis=1, keepdims=True)
    q = sol.trajectory.q.copy()
    q[:, 3:7] = quats
    trajectory = dataclasses.replace(sol.trajectory, q=q)
    t = np.sort(rng.uniform(0.0, sol.T * (1 - 1e-12), 200))
    sampled = trajectory.method.sample(trajectory, t, sol.layout)["q"]
    h = sol.T / prob.N
    rotation = lambda x: pin.Quaternion(np.asarray(x, float)).normalized().toRotationMatrix()  # noqa: E731 (x y z w)
    for i, ti in enumerate(t):
        k = min(int(ti // h), prob.N - 1)
        s = ti / h - k
        R0, R1 = rotation(q[k, 3:7]), rotation(q[k + 1, 3:7])
        expected = R0 @ pin.exp3(s * pin.log3(R0.T @ R1))
        np.testing.assert_allclose(rotation(sampled[i, 3:7]), expected, atol=1e-12)


def test_the_jumps_last_qp_is_solved_exactly_by_a_warm_start_from_its_own_active_set(monkeypatch):
    """The Solo12 jump's SQP subproblem at the solution is flat along the feet's internal forces and has weakly
    active pyramid facets at lift-off and touch-down (s ~ lambda ~ sqrt(mu) where the interior point stops). The
    active set a cold solve returns counts those rows as held, so that a warm start from it is that QP's exact
    solution (a cold solve at tolerance 1e-13) in at most two factorizations. Counting only the rows with
    lambda > s, the warm start failed and fell back to the interior point."""
    qps = []
    original = sqp_module.solve_ocp_qp
    monkeypatch.setattr(sqp_module, "solve_ocp_qp", lambda **kw: (qps.append(kw), original(**kw))[1])
    prob = lc.jump_problem(59, timing="crocoddyl", posture=10.0)[0]  # (benchmarks/bench_legged.py's jump)
    assert solve(prob, solver="sqp").success
    qp = {key: value for key, value in qps[-1].items() if key != "active_set"}
    exact = pyoptc.solve_ocp_qp(**{**qp, "tolerance": 1e-13})
    cold = pyoptc.solve_ocp_qp(**qp)
    warm = pyoptc.solve_ocp_qp(**qp, active_set=cold["active_set"])
    assert exact["converged"] and cold["converged"]
    assert warm["warm_started"] and warm["factorizations"] <= 2, (warm["warm_started"], warm["factorizations"])
    scale = 1 + np.abs(exact["u"]).max()
    np.testing.assert_allclose(warm["u"], exact["u"], atol=1e-9 * scale)
    np.testing.assert_allclose(warm["x"], exact["x"], atol=1e-9 * scale)
    assert warm["violation"] <= 1e-12 and warm["objective"] == pytest.approx(exact["objective"], abs=1e-12)
    # and whatever the last bits of the data (a build's round-off): the QP's q perturbed by 1e-15 relative, its own
    # cold solve's active set warm starts it (the method of multipliers' passes were stopped where a pass gained
    # less than a digit: 13 of 20 such perturbations)
    rng = np.random.default_rng(0)
    for _ in range(10):
        perturbed = dict(qp, q=qp["q"] * (1 + 1e-15 * rng.standard_normal(qp["q"].shape)))
        cold = pyoptc.solve_ocp_qp(**perturbed)
        warm = pyoptc.solve_ocp_qp(**perturbed, active_set=cold["active_set"])
        assert warm["warm_started"] and warm["factorizations"] <= 2, (warm["warm_started"], warm["factorizations"])
