"""Why a solve fails, said before and after IPOPT: failed results with readable messages, the cheap checks
before the solve, IPOPT options checked."""
from __future__ import annotations

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem

from small_problems import FORMS, L1, L2, METHODS, pendulum, planar_arm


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


def test_iteration_limit_of_the_limited_memory_hessian_says_what_to_do():
    prob = Problem(pendulum(), N=10, T=1.0).start([0.0]).goal([2.0]).minimize_effort()
    sol = prob.solve(hessian="limited-memory", ipopt_options={"max_iter": 2})
    assert not sol.success and sol.status == "Maximum_Iterations_Exceeded"
    assert "limited-memory" in sol.message and "max_iter" in sol.message and "hessian='exact'" in sol.message
    exact = prob.solve(ipopt_options={"max_iter": 1})
    assert exact.status == "Maximum_Iterations_Exceeded" and "limited-memory" not in exact.message


def test_unreachable_target_is_named_with_the_reach_of_the_chain():
    prob = Problem(planar_arm(), N=10, T=1.0).start([0.0, 0.0]).goal(frame="tip", position=[3.0, 0, 0])
    prob.minimize_effort()
    hints = prob.diagnose()
    assert len(hints) == 1 and f"at most {L1 + L2:.4g} m" in hints[0] and "tip" in hints[0]
    with pytest.warns(UserWarning, match="probably infeasible"):  # said before IPOPT runs
        sol = prob.solve(ipopt_options={"max_iter": 200})
    assert not sol.success
    # the violation at the last iterate: the tip stops at the arm's full extension, 3 - 1.15 m short
    assert "goal position of tip missed by" in sol.message
    missed = float(sol.message.split("goal position of tip missed by ")[1].split(" m")[0])
    assert missed == pytest.approx(3.0 - (L1 + L2), rel=1e-2)
    assert "t = T" in sol.message


def test_start_outside_a_path_constraint_is_named_with_its_time():
    prob = Problem(planar_arm(), N=10, T=1.0).start([0.0, 0.0]).goal([0.5, 0.0]).minimize_effort()
    tip = prob.frame_position("tip")
    prob.path_constraint(lambda q, v, tau: tip(q)[1], lower=0.1, name="above")  # the start has y = 0
    assert prob.diagnose() == ["path constraint above is violated by 0.1 at t = 0 (the start) "
                               "(0.1 <= 0 <= inf does not hold)"]
    with pytest.warns(UserWarning, match="path constraint above"):
        sol = prob.solve(ipopt_options={"max_iter": 100})
    assert not sol.success and "path constraint above violated by 0.1 at t = 0 (the start)" in sol.message


def test_travel_longer_than_v_max_times_T_is_named():
    prob = Problem(planar_arm(), N=10, T=0.1).start([0.0, 0.0]).goal([2.0, 0.0]).minimize_effort()
    assert prob.diagnose() == ["shoulder must travel 2 but |v| <= 10 allows at most 1 in T = 0.1 s"]


def test_holding_an_equilibrium_with_a_zero_torque_bound_is_no_alarm():
    """The acrobot's upright is an equilibrium: g(q) is round-off, not a torque to hold. A goal at rest that
    cannot be held is a note for a failure, not a reason of infeasibility (the plan may pass through it)."""
    b = pyoptc.ModelBuilder()
    b.add_link("l1", parent="base", joint="continuous", axis=[0, 1, 0], mass=1.0, com=[0, 0, -0.5],
               inertia=np.diag([0.08, 0.08, 0]), joint_name="passive")
    b.add_link("l2", parent="l1", joint="continuous", axis=[0, 1, 0], xyz=[0, 0, -1], mass=1.0, com=[0, 0, -0.5],
               inertia=np.diag([0.08, 0.08, 0]), joint_name="motor")
    prob = Problem(b.build(), N=10, T=1.0).set_bounds(tau_max=[0.0, 10.0]).start([0, 0]).goal([np.pi, 0])
    assert prob.diagnose() == [] and prob.spec().notes == ()
    prob.goal([np.pi / 2, 0])  # horizontal: the passive joint would need m g l torque
    note, = prob.spec().notes
    assert "holding the goal at rest" in note and "at passive" in note and prob.diagnose() == []


def test_a_start_at_rest_beyond_the_torque_limits_is_no_warning_when_the_plan_exists():
    """Panda, torque limits a quarter of the URDF's: gravity at the start needs more than joint 4's limit, but
    the acceleration at the start is free (the arm falls, then is driven): the minimum-time plan converges
    and verifies, with no 'probably infeasible' warning before it; the fact stays a note of the spec."""
    import warnings

    from robots import urdf_path

    model = pyoptc.Model.from_urdf(urdf_path("panda"))
    fingers = [n for n in model.joint_names if "finger" in n]
    prob = Problem(model, N=12, T=(0.2, 3.0), locked_joints={n: 0.0 for n in fingers})
    prob.set_bounds(tau_max=0.25 * prob.bounds.tau_max)
    ready = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    prob.start(ready).goal(ready + [0.8, 0.4, -0.5, 0.6, 0.3, -0.4, 0.5]).minimize_time().minimize_effort(1e-5)
    g = pyoptc.gravity(prob.spec().reduced_model, ready)
    assert np.any(np.abs(g) > prob.bounds.tau_max)  # (the premise)
    assert any("holding the start at rest" in n for n in prob.spec().notes)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        sol = prob.solve()
    assert not [w for w in caught if "probably infeasible" in str(w.message)]
    assert sol.success and sol.verify().passed


def test_ipopt_options_are_checked_before_the_solve():
    prob = Problem(planar_arm(), N=5, T=1.0).start([0.0, 0.0]).goal([0.5, 0.0]).minimize_effort()
    with pytest.raises(ValueError, match=r"unknown IPOPT option 'max_itr'.*'max_iter'"):
        prob.solve(ipopt_options={"max_itr": 10})
    with pytest.raises(ValueError, match="'max_iter' takes an integer"):
        prob.solve(ipopt_options={"max_iter": 2.5})
    with pytest.raises(ValueError, match="'tol' takes a number"):
        prob.solve(ipopt_options={"tol": "small"})
    with pytest.raises(ValueError, match="'hessian_approximation' = 'bfgs' is not one of exact, limited-memory"):
        prob.solve(ipopt_options={"hessian_approximation": "bfgs"})
    with pytest.raises(ValueError, match="max_iter"):  # out of range: IPOPT's own words
        prob.solve(ipopt_options={"max_iter": -1})
    assert prob.solve(ipopt_options={"max_iter": 100.0, "tol": 1e-9}).success


def test_a_linear_solver_this_ipopt_lacks_is_refused_before_the_solve():
    """IPOPT lists HSL's ma27 ... ma97 and Pardiso among linear_solver's values, but loads them from libraries
    installed separately: without them it stops with Invalid_Option (checked here on IPOPT itself, in a child
    process). The option check refuses them before the solve and names what this IPOPT can use."""
    import ctypes.util
    import subprocess
    import sys

    if ctypes.util.find_library("hsl") or ctypes.util.find_library("coinhsl"):
        pytest.skip("an HSL library is installed here")
    code = ("import casadi as cs; x = cs.SX.sym('x'); s = cs.nlpsol('s', 'ipopt', {'x': x, 'f': x * x}, "
            "{'print_time': False, 'error_on_fail': False, 'ipopt': {'linear_solver': 'ma27', 'print_level': 0}}); "
            "s(x0=1.0); print(s.stats()['return_status'])")
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.split()[-1] == "Invalid_Option"
    prob = Problem(planar_arm(), N=5, T=1.0).start([0.0, 0.0]).goal([0.5, 0.0]).minimize_effort()
    for name in ("ma27", "ma57", "ma77", "ma86", "ma97"):
        with pytest.raises(ValueError, match=rf"'linear_solver' = '{name}': this IPOPT cannot use it.*available: .*mumps"):
            prob.solve(ipopt_options={"linear_solver": name})
    assert prob.solve(ipopt_options={"linear_solver": "mumps"}).success
