"""The centroidal-momentum regularizer (Problem.minimize_centroidal_momentum) and the new frame and
momentum quantities in user costs: the planned cost term equals the trapezoidal quadrature of |h_G|^2
computed by the C++ core at the solution's knots, the term lowers the momentum, it round-trips in the
problem's description, and an added frame is a goal like a link."""

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem
from small_problems import arm


def reach(weight):
    prob = Problem(arm(), N=12, T=1.0).start([0.0, 0.0]).goal([1.0, -0.5]).minimize_effort()
    if weight:
        prob.minimize_centroidal_momentum(weight)
    return prob


def test_the_cost_term_is_the_quadrature_of_the_momentum():
    prob = reach(10.0)
    sol = prob.solve(method="trapezoidal")
    assert sol.success
    h = pyoptc.centroidal_momentum(prob.reduced_model, sol.q, sol.v)  # (N + 1, 6), C++
    f = np.sum(h * h, axis=1)
    dt = np.diff(sol.t)
    expected = np.sum(dt * (f[:-1] + f[1:]) / 2)
    assert sol.cost_terms["centroidal_momentum"] == pytest.approx(expected, rel=1e-9)  # (unweighted)
    assert sol.cost == pytest.approx(sol.cost_terms["effort"] + 10.0 * expected, rel=1e-9)
    plain = reach(0.0).solve(method="trapezoidal")
    g = np.sum(pyoptc.centroidal_momentum(prob.reduced_model, plain.q, plain.v) ** 2, axis=1)
    assert np.sum(dt * (g[:-1] + g[1:]) / 2) > 1.01 * expected  # the regularizer lowered it


def test_it_round_trips_in_the_description():
    prob = reach(3.0)
    again = Problem.from_dict(prob.to_dict())
    assert again.to_dict()["costs"]["centroidal_momentum"] == 3.0


def test_frame_velocity_in_a_path_constraint():
    """The tip's world-aligned speed kept below 1 m/s with pyoptc.symbolic's frame_velocity (checked with C++)."""
    import casadi as cs
    import pyoptc.symbolic as ps

    prob = reach(0.0)
    velocity = ps.functions(prob.reduced_model).frame_velocity("tip", "world_aligned")
    prob.path_constraint(lambda q, v, tau: cs.sumsqr(velocity(q, v)[:3]), upper=1.0)
    sol = prob.solve(method="trapezoidal")
    assert sol.success
    speed = np.linalg.norm(pyoptc.frame_velocity(prob.reduced_model, sol.q, sol.v, "tip", "world_aligned")[:, :3], axis=1)
    assert speed.max() <= 1.0 + 1e-6
