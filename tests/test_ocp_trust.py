"""Plans a user can trust (pyoptc.ocp): bounds between the collocation points, warnings on doubtful
converged plans, why a solve failed (diagnosis at IPOPT's last iterate and cheap checks before
it), checked IPOPT options, sampling outside the horizon.

Expected values come from the problems themselves (the model's limits, the arm's link lengths,
the sampled interpolation), never from the code that reports them."""
from __future__ import annotations

import importlib.metadata as md
import warnings
from pathlib import Path

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem

ROBOTS = Path(md.distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots"))
UR5 = ROBOTS / "ur_description/urdf/ur5_robot.urdf"
Q0 = np.array([0.0, -1.2, 1.5, -1.87, -1.57, 0.0])
Q1 = np.array([1.5, -1.8, 1.0, -1.0, -1.57, 0.5])
TAU_MAX = np.array([60, 60, 30, 10, 10, 10.0])
L1, L2 = 0.7, 0.45


@pytest.fixture(scope="module")
def ur5():
    return pyoptc.Model.from_urdf(str(UR5))


def min_time(model, N=20):
    return Problem(model, N=N, T=(0.2, 5.0)).start(Q0).goal(Q1).set_bounds(tau_max=TAU_MAX).minimize_time()


def dense_ratio(sol, model):
    """max over a 20001-point sampling of |v| / v_limit and |tau| / tau_max."""
    s = sol.sample(np.linspace(0.0, sol.T, 20001))
    return (np.abs(s.v) / np.asarray(model.velocity_limit)).max(), (np.abs(s.tau) / TAU_MAX).max()


def planar_arm(shoulder=np.inf):
    b = pyoptc.ModelBuilder()
    z = [0.0, 0.0, 1.0]
    b.add_link("link1", parent="base", joint="revolute", axis=z, mass=2.3, com=[L1, 0, 0], joint_name="shoulder",
               lower=-4, upper=4, effort=shoulder, velocity=10.0)
    b.add_link("link2", parent="link1", joint="revolute", axis=z, xyz=[L1, 0, 0], mass=1.1, com=[L2, 0, 0],
               joint_name="elbow", lower=-4, upper=4, velocity=10.0)
    b.add_link("tip", parent="link2", xyz=[L2, 0, 0])
    return b.build(gravity=[0, -9.81, 0])


# --------------------------------------------------------------------------- between the points


def test_verify_reports_the_excess_between_collocation_points(ur5):
    with pytest.warns(UserWarning, match="between the collocation points"):
        sol = min_time(ur5).solve()
    assert sol.success
    v_ratio, tau_ratio = dense_ratio(sol, ur5)
    assert max(v_ratio, tau_ratio) > 1.1  # the plan breaks its limits between the points ...
    ver = sol.verify()
    assert max(ver.bound_violation.values()) < 1e-6  # ... while holding them at the points
    worst = ver.worst_between
    assert worst is not None and worst.what in ("v", "tau")
    expected = v_ratio - 1 if worst.what == "v" else tau_ratio - 1
    assert worst.relative == pytest.approx(expected, rel=0.02)  # (10 points per interval vs 20001 samples)
    assert 0 <= worst.t <= sol.T and worst.where in sol.joint_names
    assert "between the collocation points" in " ".join(sol.warnings)


@pytest.mark.parametrize("method", ["hermite-simpson", "trapezoidal"])
def test_enforce_between_keeps_the_interpolation_within_the_bounds(ur5, method):
    sol = min_time(ur5).solve(method=method, enforce_between=3)
    assert sol.success
    v_ratio, tau_ratio = dense_ratio(sol, ur5)
    assert v_ratio < 1.01 and tau_ratio < 1.01
    assert not [w for w in sol.warnings if "between" in w]


def test_too_few_intervals_are_flagged():
    """N = 1 converges (the defects hold at its 3 points) but resolves nothing of a swing."""
    prob = Problem(planar_arm(), N=1, T=1.5).start([-np.pi / 2, 0]).goal([0.0, 0.0]).minimize_effort()
    with pytest.warns(UserWarning, match="collocation error"):
        coarse = prob.solve()
    assert coarse.success and any("raise N" in w for w in coarse.warnings)
    fine = prob.solve(N=60)
    assert fine.success and not [w for w in fine.warnings if "collocation error" in w]


def test_torque_chatter_in_minimum_time_is_flagged_and_smoothing_removes_it(ur5):
    sol = min_time(ur5, N=40).solve(method="trapezoidal")
    assert any("chatter" in w for w in sol.warnings)
    tau = sol.tau
    flips = np.mean(np.sign(tau[1:]) * np.sign(tau[:-1]) < 0, axis=0)
    assert flips.max() > 0.8  # the warned joint really alternates
    smooth = min_time(ur5, N=40).minimize_torque_rate(1e-5).solve(method="trapezoidal")
    assert smooth.success and not any("chatter" in w for w in smooth.warnings)


# --------------------------------------------------------------------------- why a solve failed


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
    """The acrobot's upright is an equilibrium: g(q) is round-off, not a torque to hold."""
    b = pyoptc.ModelBuilder()
    b.add_link("l1", parent="base", joint="continuous", axis=[0, 1, 0], mass=1.0, com=[0, 0, -0.5],
               inertia=np.diag([0.08, 0.08, 0]), joint_name="passive")
    b.add_link("l2", parent="l1", joint="continuous", axis=[0, 1, 0], xyz=[0, 0, -1], mass=1.0, com=[0, 0, -0.5],
               inertia=np.diag([0.08, 0.08, 0]), joint_name="motor")
    prob = Problem(b.build(), N=10, T=1.0).set_bounds(tau_max=[0.0, 10.0]).start([0, 0]).goal([np.pi, 0])
    assert prob.diagnose() == []
    prob.goal([np.pi / 2, 0])  # horizontal: the passive joint would need m g l torque
    hint, = prob.diagnose()
    assert "holding the goal at rest" in hint and "passive" in hint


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


def test_sample_outside_the_horizon_raises_or_clamps():
    sol = Problem(planar_arm(), N=5, T=1.0).start([0.0, 0.0]).goal([0.5, 0.0]).minimize_effort().solve()
    with pytest.raises(ValueError, match="outside the trajectory"):
        sol.sample(1.5)
    with pytest.raises(ValueError, match="outside the trajectory"):
        sol.sample([-0.1, 0.5])
    end = sol.sample(1.5, extrapolate="clamp")
    assert np.array_equal(end.q, sol.q[-1]) and np.array_equal(sol.sample(1.0).q, sol.q[-1])
    with pytest.raises(ValueError, match="extrapolate"):
        sol.sample(0.5, extrapolate="linear")


def test_limited_memory_hessian_converges():
    prob = Problem(planar_arm(), N=20, T=1.5).start([-np.pi / 2, 0]).goal([0.3, 0.2]).minimize_effort()
    exact = prob.solve()
    approx = prob.solve(hessian="limited-memory")
    assert approx.success and approx.iterations < 1000
    assert approx.cost == pytest.approx(exact.cost, rel=1e-3)
    assert approx.verify().rnea_defect < 1e-6
