"""Trajectory optimization on problems with known answers (pyoptc.ocp).

- a 1-DOF double integrator (prismatic joint, point mass m, gravity orthogonal to the axis):
  the minimum-effort rest-to-rest transfer over distance d in time T has
  x(t) = d (3 s^2 - 2 s^3), tau(t) = m d / T^2 (6 - 12 s) with s = t / T, and cost 12 m^2 d^2 / T^3;
  the minimum-time transfer with |tau| <= u has T* = 2 sqrt(m d / u);
- a pendulum (point mass on a rod, gravity): convergence orders against a fine reference.

Every solution is also checked with the C++ core (pyoptc.rnea / pyoptc.aba) through
Solution.verify(): dynamics defect, bounds, boundary conditions.
"""
from __future__ import annotations

import json
import shutil
import warnings

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem, Solution

METHODS = ("trapezoidal", "hermite-simpson")
FORMS = ("forward", "inverse")
MASS, DISTANCE, HORIZON = 2.0, 1.5, 2.0
NLP_TOLERANCE = 1e-8  # IPOPT tol and constr_viol_tol used by default


def double_integrator(effort=np.inf, lower=-5.0, upper=5.0) -> pyoptc.Model:
    """Prismatic joint along x carrying a point mass; gravity along -z (orthogonal, no effect)."""
    b = pyoptc.ModelBuilder()
    b.add_link("slider", parent="base", joint="prismatic", axis=np.array([1.0, 0, 0]), mass=MASS,
               com=np.zeros(3), inertia=np.zeros((3, 3)), lower=lower, upper=upper, effort=effort, velocity=10.0)
    return b.build(gravity=np.array([0, 0, -9.81]))


def pendulum(effort=np.inf, limit=10.0, mass=1.0, length=0.5) -> pyoptc.Model:
    """Point mass at distance `length` below a revolute joint about y; gravity -z."""
    b = pyoptc.ModelBuilder()
    b.add_link("rod", parent="base", joint="revolute", axis=np.array([0.0, 1, 0]), mass=mass,
               com=np.array([0, 0, -length]), inertia=np.zeros((3, 3)), lower=-limit, upper=limit,
               effort=effort, velocity=100.0)
    return b.build(gravity=np.array([0, 0, -9.81]))


def check_verified(sol: Solution, tolerance: float = NLP_TOLERANCE) -> None:
    """The C++ core agrees with the solution: dynamics, bounds and boundary conditions."""
    ver = sol.verify(substeps=4)
    assert ver.rnea_defect < tolerance, f"C++ RNEA defect {ver.rnea_defect:.2e}"
    for what, excess in ver.bound_violation.items():
        assert excess < 1e-6, f"{what} bound exceeded by {excess:.2e}"
    for what, error in ver.boundary_error.items():
        assert error < 1e-7, f"{what} error {error:.2e}"


# --------------------------------------------------------------------------- the known optimum


@pytest.mark.parametrize("form", FORMS)
def test_double_integrator_minimum_effort_is_the_analytic_optimum(form):
    prob = Problem(double_integrator(), N=10, T=HORIZON).start([0.0]).goal([DISTANCE]).minimize_effort()
    sol = prob.solve(method="hermite-simpson", form=form)
    assert sol.success and sol.status == "Solve_Succeeded", sol.message
    exact = 12 * MASS**2 * DISTANCE**2 / HORIZON**3
    assert abs(sol.cost - exact) <= 1e-3 * exact
    assert sol.cost_terms["effort"] == pytest.approx(sol.cost)
    t = np.linspace(0.0, HORIZON, 41)
    s = t / HORIZON
    sample = sol.sample(t)
    np.testing.assert_allclose(sample.q[:, 0], DISTANCE * (3 * s**2 - 2 * s**3), atol=1e-7)
    np.testing.assert_allclose(sample.v[:, 0], DISTANCE / HORIZON * (6 * s - 6 * s**2), atol=1e-7)
    np.testing.assert_allclose(sample.tau[:, 0], MASS * DISTANCE / HORIZON**2 * (6 - 12 * s), atol=1e-6)
    assert sol.q.shape == (11, 1) and sol.q_mid.shape == (10, 1) and sol.t[-1] == pytest.approx(HORIZON)
    assert sol.iterations > 0 and sol.solve_time > 0
    check_verified(sol)


@pytest.mark.parametrize("form", FORMS)
def test_double_integrator_trapezoidal_converges_at_second_order(form):
    exact = 12 * MASS**2 * DISTANCE**2 / HORIZON**3
    errors = []
    for N in (10, 20, 40):
        prob = Problem(double_integrator(), N=N, T=HORIZON).start([0.0]).goal([DISTANCE]).minimize_effort()
        sol = prob.solve(method="trapezoidal", form=form)
        assert sol.success
        check_verified(sol)
        errors.append(abs(sol.cost - exact) / exact)
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(rates > 1.8), rates
    assert errors[-1] < 3e-3


def test_minimum_time_with_torque_limit_is_bang_bang_time():
    u_max = 3.0
    prob = Problem(double_integrator(effort=u_max), N=20, T=(0.1, 5.0))
    prob.start([0.0]).goal([DISTANCE]).minimize_time()
    sol = prob.solve(method="hermite-simpson", form="inverse")
    assert sol.success, sol.message
    assert sol.T == pytest.approx(2 * np.sqrt(MASS * DISTANCE / u_max), rel=1e-6)
    assert np.abs(sol.tau).max() <= u_max * (1 + 1e-7)
    check_verified(sol)


# --------------------------------------------------------------------------- convergence on a pendulum


def _pendulum_solution(N, method, form="forward"):
    prob = Problem(pendulum(), N=N, T=1.0).start([0.0]).goal([2.0]).minimize_effort()
    sol = prob.solve(method=method, form=form)
    assert sol.success, sol.message
    return sol


def test_hermite_simpson_converges_at_fourth_order_and_trapezoidal_at_second():
    reference = _pendulum_solution(160, "hermite-simpson")
    t = np.linspace(0.0, 1.0, 301)
    for method, order, collocation_order in (("hermite-simpson", 4, 3), ("trapezoidal", 2, 2)):
        q_error, cost_error, collocation = [], [], []
        for N in (8, 16, 32):
            sol = _pendulum_solution(N, method)
            check_verified(sol)
            q_error.append(np.abs(sol.sample(t).q - reference.sample(t).q).max())
            cost_error.append(abs(sol.cost - reference.cost))
            collocation.append(sol.collocation_error().sum())
        for name, errors, expected in (("q", q_error, order), ("cost", cost_error, order),
                                       ("collocation error", collocation, collocation_order)):
            rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
            assert np.all(rates > expected - 0.4), f"{method} {name} rates {rates}"


def test_forms_and_methods_agree_on_the_optimum():
    costs = {(m, f): _pendulum_solution(24, m, f) for m in METHODS for f in FORMS}
    for method in METHODS:  # same discretization: the same NLP optimum
        a, b = costs[(method, "forward")], costs[(method, "inverse")]
        assert a.cost == pytest.approx(b.cost, rel=1e-7)
        np.testing.assert_allclose(a.q, b.q, atol=1e-6)
        np.testing.assert_allclose(a.tau, b.tau, atol=1e-5)
    trap, hs = costs[("trapezoidal", "forward")], costs[("hermite-simpson", "forward")]
    assert trap.cost == pytest.approx(hs.cost, rel=3e-2)  # within the trapezoidal discretization error
    np.testing.assert_allclose(trap.q, hs.q, atol=4e-2)  # trapezoidal q error ~ 0.03 at N = 24 (test above)


def test_rollout_drift_shrinks_with_refinement():
    coarse, fine = _pendulum_solution(8, "hermite-simpson"), _pendulum_solution(32, "hermite-simpson")
    drift_coarse, drift_fine = coarse.verify().rollout_q_error, fine.verify().rollout_q_error
    assert drift_fine < drift_coarse / 50 and drift_fine < 1e-5
    assert f"RK4 rollout drift q {drift_fine:.2e}" in str(fine.verify())


def test_track_executes_the_plan_under_feedback():
    """sol.track: the C++ simulation under computed torque follows the plan to the goal; its
    torque is the plan's (the feedback only corrects)."""
    sol = _pendulum_solution(32, "hermite-simpson")
    run = sol.track(dt=1e-3, kp=400.0)
    assert run.t[-1] == pytest.approx(sol.T) and run.q.shape == (1001, 1)
    plan = sol.sample(run.t)
    tracking = np.abs(run.q - plan.q).max()
    assert tracking < 1e-3
    assert abs(run.q[-1, 0] - 2.0) < 1e-3 and abs(run.v[-1, 0]) < 1e-2  # the goal, at rest
    assert np.abs(run.tau[:-1] - plan.tau[:-1]).max() < 0.05 * np.abs(plan.tau).max()
    text = sol.report()
    assert "C++ RNEA defect" in text and f"max |q - q_plan| = {tracking:.1e}" in text


def test_joint_friction_is_part_of_the_dynamics():
    b = pyoptc.ModelBuilder()
    b.add_link("rod", parent="base", joint="revolute", axis=np.array([0.0, 1, 0]), mass=1.0,
               com=np.array([0, 0, -0.5]), inertia=np.zeros((3, 3)), damping=0.8, friction=0.3)
    smooth = b.build(gravity=np.array([0, 0, -9.81])).copy_with(joint_friction=True, coulomb_smoothing=0.05,
                                                                armature=0.02)
    costs = []
    for model in (smooth, smooth.copy_with(joint_friction=False)):
        prob = Problem(model, N=16, T=1.0).start([0.0]).goal([2.0]).minimize_effort()
        for form in FORMS:
            sol = prob.solve(form=form)
            assert sol.success
            check_verified(sol)  # the C++ RNEA includes the same friction
        costs.append(sol.cost)
    assert costs[0] > costs[1]  # friction costs effort
    with pytest.warns(UserWarning, match="coulomb_smoothing"):
        Problem(smooth.copy_with(coulomb_smoothing=0.0), N=4, T=1.0)


# --------------------------------------------------------------------------- bounds and failures


def test_torque_bounds_hold_when_active():
    prob = Problem(pendulum(effort=4.0), N=30, T=1.0).start([0.0]).goal([2.5]).minimize_effort()
    sol = prob.solve(method="hermite-simpson", form="inverse")
    assert sol.success, sol.message
    assert np.abs(sol.tau).max() == pytest.approx(4.0, rel=1e-6)  # active (5.1 N m without the limit)
    check_verified(sol)


def test_position_bounds_override_holds():
    prob = Problem(double_integrator(), N=20, T=HORIZON).start([0.0]).goal([0.0])
    prob.waypoint(0.5, [1.0]).set_bounds(q_max=0.8).minimize_effort()
    sol = prob.solve(method="trapezoidal")
    assert not sol.success  # the waypoint is beyond the overridden bound
    prob.set_bounds(q_max=1.2)
    sol = prob.solve(method="trapezoidal")
    assert sol.success and sol.q.max() <= 1.2 + 1e-7
    assert sol.sample(0.5 * HORIZON).q[0] == pytest.approx(1.0, abs=1e-7)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("form", FORMS)
def test_goal_outside_joint_limits_is_a_failed_result(method, form):
    prob = Problem(pendulum(limit=1.0), N=10, T=1.0).start([0.0]).goal([2.0]).minimize_effort()
    sol = prob.solve(method=method, form=form)
    assert not sol.success
    assert sol.status in ("Infeasible_Problem_Detected", "Restoration_Failed", "Local_Infeasibility")
    assert "outside its position bounds" in sol.message and "base_to_rod" in sol.message


def test_goal_unreachable_with_torque_limits_is_a_failed_result():
    prob = Problem(pendulum(effort=1.0), N=10, T=1.0).start([0.0]).goal([1.5]).minimize_effort()
    sol = prob.solve()
    assert not sol.success and sol.status == "Infeasible_Problem_Detected"
    assert "holding the goal at rest" in sol.message
    assert "FAILED" in sol.summary()


def test_iteration_limit_is_a_failed_result():
    prob = Problem(pendulum(), N=10, T=1.0).start([0.0]).goal([2.0]).minimize_effort()
    sol = prob.solve(ipopt_options={"max_iter": 1})
    assert not sol.success and sol.status == "Maximum_Iterations_Exceeded" and sol.iterations == 1


# --------------------------------------------------------------------------- bad definitions


def test_bad_definitions_raise_value_error_naming_the_problem():
    model = pendulum(limit=1.0)
    for kwargs, words in [(dict(N=0, T=1.0), "N"), (dict(N=2.5, T=1.0), "N"), (dict(N=10, T=0.0), "T"),
                          (dict(N=10, T=-1.0), "T"), (dict(N=10, T=(2.0, 1.0)), "t_min"),
                          (dict(N=10, T=(0.5, np.inf)), "t_max"), (dict(N=10, T=1.0, locked_joints={"nope": 0}), "nope")]:
        with pytest.raises(ValueError, match=words):
            Problem(model, **kwargs)
    with pytest.raises(ValueError, match="pyoptc.Model"):
        Problem("robot.urdf", N=10, T=1.0)
    prob = Problem(model, N=10, T=1.0)
    with pytest.raises(ValueError, match="size 1"):
        prob.start([0.0, 0.0])
    with pytest.raises(ValueError, match="non-finite"):
        prob.start([np.nan])
    with pytest.raises(ValueError, match="outside the position bounds.*base_to_rod"):
        prob.start([1.5])
    with pytest.raises(ValueError, match="velocity bounds"):
        prob.start([0.0], v0=[1e3])
    with pytest.raises(ValueError, match="unknown frame 'hand'"):
        prob.goal(frame="hand", position=[0, 0, 0])
    with pytest.raises(ValueError, match="position"):
        prob.goal(frame="rod", position=[0, 0])
    with pytest.raises(ValueError, match="rotation"):
        prob.goal(frame="rod", orientation=np.ones((3, 3)))
    with pytest.raises(ValueError, match="final_velocity"):
        prob.goal([0.5], final_velocity="sometimes")
    with pytest.raises(ValueError, match="time fraction"):
        prob.waypoint(1.5, [0.0])
    with pytest.raises(ValueError, match="free final time"):
        prob.minimize_time()
    with pytest.raises(ValueError, match="weight"):
        prob.minimize_effort(-1.0)
    with pytest.raises(ValueError, match="start"):
        prob.minimize_effort().solve()
    prob.start([0.0]).goal([0.5])
    with pytest.raises(ValueError, match="method"):
        prob.solve(method="euler")
    with pytest.raises(ValueError, match="dynamics"):
        prob.solve(form="implicit")
    with pytest.raises(ValueError, match="lower > upper"):
        prob.path_constraint(lambda q, v, tau: q, lower=1.0, upper=0.0)
    with pytest.raises(ValueError, match="start configuration"):
        prob.set_bounds(q_min=0.1)  # the start would fall outside
    with pytest.raises(ValueError, match="guess"):
        prob.solve(guess=np.zeros(3))


def test_urdf_zero_effort_and_velocity_limits_mean_unspecified():
    urdf = """<robot name="r"><link name="base"/>
      <joint name="j" type="revolute"><parent link="base"/><child link="l"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" effort="0" velocity="0"/></joint>
      <link name="l"><inertial><mass value="1"/><origin xyz="0.3 0 0"/>
        <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link></robot>"""
    model = pyoptc.Model.from_urdf(urdf)
    with pytest.warns(UserWarning, match="effort=0.*unbounded.*: j"):
        prob = Problem(model, N=5, T=1.0)
    assert np.isinf(prob.bounds.tau_max[0]) and np.isinf(prob.bounds.v_max[0])
    assert prob.bounds.q_min[0] == -1 and prob.bounds.q_max[0] == 1
    prob.set_bounds(tau_max=3.0, v_max=[2.0])
    assert prob.bounds.tau_max[0] == 3.0 and prob.bounds.v_max[0] == 2.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Problem(pendulum(effort=5.0), N=5, T=1.0)  # proper limits: no warning


# --------------------------------------------------------------------------- solution object


@pytest.mark.parametrize("method", METHODS)
def test_sample_is_collocation_consistent(method):
    sol = _pendulum_solution(6, method, "inverse")
    at_knots = sol.sample(sol.t)
    for name in ("q", "v", "a", "tau"):
        np.testing.assert_allclose(getattr(at_knots, name), getattr(sol, name), atol=1e-12)
    if method == "hermite-simpson":
        at_mids = sol.sample(sol.t_mid)
        for name in ("q", "v", "a", "tau"):
            np.testing.assert_allclose(getattr(at_mids, name), getattr(sol, name + "_mid"), atol=1e-7)
    else:
        assert sol.t_mid is None and sol.q_mid is None
    one = sol.sample(0.3)
    assert one.q.shape == (1,) and sol.sample([0.1, 0.2]).q.shape == (2, 1)
    # the interpolated q has the interpolated v as its slope (up to the collocation error)
    t = np.linspace(0.05, 0.95, 19)
    dq = (sol.sample(t + 1e-6).q - sol.sample(t - 1e-6).q) / 2e-6
    assert np.abs(dq - sol.sample(t).v).max() < 0.3


def test_warm_start_and_refinement():
    prob = Problem(pendulum(), N=10, T=1.0).start([0.0]).goal([2.0]).minimize_effort()
    cold = prob.solve()
    warm = prob.solve(guess=cold)
    assert warm.success and warm.cost == pytest.approx(cold.cost, rel=1e-9)
    assert warm.iterations <= cold.iterations
    finer = Problem(pendulum(), N=20, T=1.0).start([0.0]).goal([2.0]).minimize_effort()
    refined = finer.solve(method="trapezoidal", form="inverse", guess=cold)  # across N, method and form
    assert refined.success


def test_transcription_is_reused_when_only_data_change():
    prob = Problem(pendulum(), N=10, T=1.0).start([0.0]).goal([2.0]).minimize_effort()
    first = prob.transcribe()
    sol = prob.solve()
    prob.start([0.2]).goal([1.0]).minimize_effort(2.0).set_bounds(tau_max=20.0)
    assert prob.transcribe() is first
    moved = prob.solve()
    assert moved.success and moved.q[0, 0] == pytest.approx(0.2) and moved.q[-1, 0] == pytest.approx(1.0)
    assert moved.cost_terms["effort"] * 2.0 == pytest.approx(moved.cost)
    assert moved.cost != pytest.approx(sol.cost)
    prob.minimize_torque_rate(1e-3)  # a new term changes the structure
    assert prob.transcribe() is not first


def test_costs_combine_and_custom_terms():
    prob = Problem(pendulum(), N=12, T=(0.5, 2.0)).start([0.0]).goal([1.0])
    prob.minimize_effort(1.0).minimize_time(5.0).minimize_acceleration(0.01).minimize_torque_rate(1e-4)
    prob.minimize(lambda q, v, tau: v[0] ** 2, weight=0.1, name="speed")
    prob.minimize(lambda q, v, tau: (q[0] - 1.0) ** 2, weight=1.0, final=True, name="final_pull")
    for method in METHODS:
        sol = prob.solve(method=method)
        assert sol.success, sol.message
        assert set(sol.cost_terms) == {"effort", "time", "acceleration", "torque_rate", "speed", "final_pull"}
        weights = {"effort": 1.0, "time": 5.0, "acceleration": 0.01, "torque_rate": 1e-4, "speed": 0.1,
                   "final_pull": 1.0}
        assert sum(weights[k] * v for k, v in sol.cost_terms.items()) == pytest.approx(sol.cost, rel=1e-9)
        assert sol.cost_terms["time"] == pytest.approx(sol.T) and 0.5 <= sol.T <= 2.0
        t = np.linspace(0.0, sol.T, 2001)
        speed = np.trapezoid(sol.sample(t).v[:, 0] ** 2, t)
        assert sol.cost_terms["speed"] == pytest.approx(speed, rel=2e-2)
        check_verified(sol)


def test_path_constraint_holds_at_every_collocation_point():
    prob = Problem(double_integrator(), N=16, T=HORIZON).start([0.0]).goal([DISTANCE]).minimize_effort()
    v_cap = 0.9  # below the unconstrained peak speed 1.5 d / T = 1.125
    prob.path_constraint(lambda q, v, tau: v, upper=v_cap, name="speed_cap")
    for method in METHODS:
        sol = prob.solve(method=method)
        assert sol.success
        assert prob.transcribe(method).g_index["path_speed_cap"].shape == (17, 1)
        assert sol.points()["v"].max() <= v_cap + 1e-7
        assert sol.points()["v"].max() == pytest.approx(v_cap, abs=1e-6)  # active
        assert sol.cost > 12 * MASS**2 * DISTANCE**2 / HORIZON**3


def test_named_index_maps_describe_the_decision_vector():
    prob = Problem(pendulum(), N=4, T=1.0).start([0.0]).goal([1.0]).minimize_effort()
    tr = prob.transcribe("hermite-simpson", "inverse")
    w = tr.w_index
    assert w["q"].shape == (5, 1) and w["q_mid"].shape == (4, 1) and w["a"].shape == (5, 1)
    all_indices = np.concatenate([w[name].ravel() for name in w.names()])
    assert sorted(all_indices) == list(range(w.size))  # a partition of the decision vector
    assert w["q"][1, 0] > w["tau_mid"][0, 0]  # time order: knot 0, midpoint 0, knot 1, ...
    assert tr.g_index["rnea"].shape == (5, 1) and tr.g_index["defect_v_mid"].shape == (4, 1)


def test_save_and_plot(tmp_path):
    sol = _pendulum_solution(8, "hermite-simpson")
    sol.to_csv(tmp_path / "sol.csv")
    rows = (tmp_path / "sol.csv").read_text().splitlines()
    assert rows[0] == "t,midpoint,q_base_to_rod,v_base_to_rod,a_base_to_rod,tau_base_to_rod"
    assert len(rows) == 1 + 9 + 8
    sol.to_json(tmp_path / "sol.json")
    assert json.loads((tmp_path / "sol.json").read_text())["status"] == "Solve_Succeeded"
    loaded = Solution.from_json(tmp_path / "sol.json")
    t = np.linspace(0.0, sol.T, 13)
    np.testing.assert_allclose(loaded.sample(t).q, sol.sample(t).q, atol=1e-14)
    assert loaded.cost == sol.cost and loaded.method == sol.method
    fig = sol.plot(tmp_path / "sol.png")
    assert (tmp_path / "sol.png").stat().st_size > 1000
    assert len(fig.axes) == 3


# --------------------------------------------------------------------------- transcription options


@pytest.mark.parametrize("options", [dict(use_map=False), dict(expand=True), dict(hessian="limited-memory")],
                         ids=["no-map", "expand", "limited-memory"])
def test_transcription_options_reach_the_same_optimum(options):
    reference = _pendulum_solution(10, "hermite-simpson", "inverse")
    prob = Problem(pendulum(), N=10, T=1.0).start([0.0]).goal([2.0]).minimize_effort()
    sol = prob.solve(method="hermite-simpson", form="inverse", **options)
    assert sol.success, sol.message
    assert sol.cost == pytest.approx(reference.cost, rel=1e-6)
    np.testing.assert_allclose(sol.q, reference.q, atol=1e-5)


@pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None, reason="no C compiler")
def test_compiled_nlp_matches_and_is_cached_on_disk(tmp_path):
    reference = _pendulum_solution(6, "trapezoidal", "inverse")
    prob = Problem(pendulum(), N=6, T=1.0).start([0.0]).goal([2.0]).minimize_effort()
    first = prob.transcribe("trapezoidal", "inverse", compile=True, cache_dir=tmp_path)
    sol = first.solve(prob)
    assert sol.success and sol.cost == pytest.approx(reference.cost, rel=1e-10)
    assert first.compile_time > 0 and len(list(tmp_path.glob("pyoptc_block_*.so"))) > 0
    again = Problem(pendulum(), N=6, T=1.0).start([0.0]).goal([1.0]).minimize_effort()  # same structure
    second = again.transcribe("trapezoidal", "inverse", compile=True, cache_dir=tmp_path)
    assert second.solve(again).success and second.compile_time == 0.0  # loaded from the cache


def test_a_single_interval():
    prob = Problem(double_integrator(), N=1, T=HORIZON).start([0.0]).goal([DISTANCE]).minimize_effort()
    sol = prob.solve(method="hermite-simpson")  # cubic q, linear tau: exact on one interval
    assert sol.success and sol.q.shape == (2, 1)
    assert sol.cost == pytest.approx(12 * MASS**2 * DISTANCE**2 / HORIZON**3, rel=1e-8)
    # trapezoidal rest-to-rest on one interval: q1 - q0 = h (v0 + v1) / 2 = 0 cannot reach d
    trap = prob.solve(method="trapezoidal")
    assert not trap.success and trap.status == "Infeasible_Problem_Detected"
