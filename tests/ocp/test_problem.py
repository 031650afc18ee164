"""The problem as the user builds it: analytic optima, bounds, friction, costs and path constraints, and
bad definitions refused where they are given."""
from __future__ import annotations

import warnings

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem

from small_problems import (check_verified, DISTANCE, double_integrator, FORMS, HORIZON, MASS, METHODS,
                          pendulum, rest_to_rest, slider)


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


def test_minimum_time_with_torque_limit_is_bang_bang_time():
    u_max = 3.0
    prob = Problem(double_integrator(effort=u_max), N=20, T=(0.1, 5.0))
    prob.start([0.0]).goal([DISTANCE]).minimize_time()
    sol = prob.solve(method="hermite-simpson", form="inverse")
    assert sol.success, sol.message
    assert sol.T == pytest.approx(2 * np.sqrt(MASS * DISTANCE / u_max), rel=1e-6)
    assert np.abs(sol.tau).max() <= u_max * (1 + 1e-7)
    check_verified(sol)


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


def test_impossible_path_constraint_bounds_are_refused():
    prob = rest_to_rest()
    with pytest.raises(ValueError, match=r"\+inf"):
        prob.path_constraint(lambda q, v, tau: q, lower=np.inf)
    with pytest.raises(ValueError, match="-inf"):
        prob.path_constraint(lambda q, v, tau: q, upper=-np.inf)
    with pytest.raises(ValueError, match="q_min: expected a number"):
        prob.set_bounds(q_min={})


def test_bounds_of_the_wrong_shape_and_too_many_steps_are_refused():
    prob = rest_to_rest()
    with pytest.raises(ValueError, match=r"q_min: expected a scalar or size 1, got shape \(1, 1, 2\)"):
        prob.set_bounds(q_min=-np.ones((1, 1, 2)))
    assert prob.set_bounds(q_min=[[-4.0]]).bounds.q_min.tolist() == [-4.0]
    with pytest.raises(ValueError, match="too many for one call"):
        pyoptc.simulate(slider(), [0.0], dt=1e-300, t_final=1.0)
