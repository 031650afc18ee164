"""A converged plan checked with the C++ core: the interpolation between the points, too few intervals,
torque chatter, the open-loop rollout, tracking under feedback."""
from __future__ import annotations


import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem

from robots import urdf_path
from small_problems import pendulum_solution, planar_arm


def test_rollout_drift_shrinks_with_refinement():
    coarse, fine = pendulum_solution(8, "hermite-simpson"), pendulum_solution(32, "hermite-simpson")
    drift_coarse, drift_fine = coarse.verify().rollout_q_error, fine.verify().rollout_q_error
    assert drift_fine < drift_coarse / 50 and drift_fine < 1e-5
    assert f"RK4 rollout drift q {drift_fine:.2e}" in str(fine.verify())


def test_track_executes_the_plan_under_feedback():
    """sol.track: the C++ simulation under computed torque follows the plan to the goal; its
    torque is the plan's (the feedback only corrects)."""
    sol = pendulum_solution(32, "hermite-simpson")
    run = sol.track(dt=1e-3, kp=400.0)
    assert run.t[-1] == pytest.approx(sol.T) and run.q.shape == (1001, 1)
    plan = sol.sample(run.t)
    tracking = np.abs(run.q - plan.q).max()
    assert tracking < 1e-3
    assert abs(run.q[-1, 0] - 2.0) < 1e-3 and abs(run.v[-1, 0]) < 1e-2  # the goal, at rest
    assert np.abs(run.tau[:-1] - plan.tau[:-1]).max() < 0.05 * np.abs(plan.tau).max()
    text = sol.report()
    assert "C++ RNEA defect" in text and f"max |q - q_plan| = {tracking:.1e}" in text


UR5 = urdf_path("ur5")
Q0 = np.array([0.0, -1.2, 1.5, -1.87, -1.57, 0.0])
Q1 = np.array([1.5, -1.8, 1.0, -1.0, -1.57, 0.5])
TAU_MAX = np.array([60, 60, 30, 10, 10, 10.0])


@pytest.fixture(scope="module")
def ur5():
    return pyoptc.Model.from_urdf(str(UR5))


def min_time(model, N=20):
    return Problem(model, N=N, T=(0.2, 5.0)).start(Q0).goal(Q1).set_bounds(tau_max=TAU_MAX).minimize_time()


def dense_ratio(sol, model):
    """max over a 20001-point sampling of |v| / v_limit and |tau| / tau_max."""
    s = sol.sample(np.linspace(0.0, sol.T, 20001))
    return (np.abs(s.v) / np.asarray(model.velocity_limit)).max(), (np.abs(s.tau) / TAU_MAX).max()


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
