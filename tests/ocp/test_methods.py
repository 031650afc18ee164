"""The discretization methods as objects (pyoptc.ocp.methods), against closed forms: Hermite-Simpson is
exact for cubic states, trapezoidal for quadratic ones, their quadratures for the polynomials of their
degree, their interpolation and control points; and as used by a solve: orders of convergence,
the interpolation through the points, one interval, warm starts across methods, the choice per solve."""
from __future__ import annotations

import pickle

import numpy as np
import pytest

from pyoptc.ocp import Collocation, HermiteSimpson, Problem, Trapezoidal
from pyoptc.ocp.floating_base import Layout
from pyoptc.ocp.methods import METHODS as REGISTERED, discretization
from pyoptc.ocp.trajectory import Trajectory

from small_problems import (check_verified, DISTANCE, double_integrator, FORMS, HORIZON, MASS, METHODS,
                          pendulum, pendulum_solution, rest_to_rest, slider)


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


def test_hermite_simpson_converges_at_fourth_order_and_trapezoidal_at_second():
    reference = pendulum_solution(160, "hermite-simpson")
    t = np.linspace(0.0, 1.0, 301)
    for method, order, collocation_order in (("hermite-simpson", 4, 3), ("trapezoidal", 2, 2)):
        q_error, cost_error, collocation = [], [], []
        for N in (8, 16, 32):
            sol = pendulum_solution(N, method)
            check_verified(sol)
            q_error.append(np.abs(sol.sample(t).q - reference.sample(t).q).max())
            cost_error.append(abs(sol.cost - reference.cost))
            collocation.append(sol.collocation_error().sum())
        for name, errors, expected in (("q", q_error, order), ("cost", cost_error, order),
                                       ("collocation error", collocation, collocation_order)):
            rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
            assert np.all(rates > expected - 0.4), f"{method} {name} rates {rates}"


def test_forms_and_methods_agree_on_the_optimum():
    costs = {(m, f): pendulum_solution(24, m, f) for m in METHODS for f in FORMS}
    for method in METHODS:  # same discretization: the same NLP optimum
        a, b = costs[(method, "forward")], costs[(method, "inverse")]
        assert a.cost == pytest.approx(b.cost, rel=1e-7)
        np.testing.assert_allclose(a.q, b.q, atol=1e-6)
        np.testing.assert_allclose(a.tau, b.tau, atol=1e-5)
    trap, hs = costs[("trapezoidal", "forward")], costs[("hermite-simpson", "forward")]
    assert trap.cost == pytest.approx(hs.cost, rel=3e-2)  # within the trapezoidal discretization error
    np.testing.assert_allclose(trap.q, hs.q, atol=4e-2)  # trapezoidal q error ~ 0.03 at N = 24 (test above)


@pytest.mark.parametrize("method", METHODS)
def test_sample_is_collocation_consistent(method):
    sol = pendulum_solution(6, method, "inverse")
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


def test_a_single_interval():
    prob = Problem(double_integrator(), N=1, T=HORIZON).start([0.0]).goal([DISTANCE]).minimize_effort()
    sol = prob.solve(method="hermite-simpson")  # cubic q, linear tau: exact on one interval
    assert sol.success and sol.q.shape == (2, 1)
    assert sol.cost == pytest.approx(12 * MASS**2 * DISTANCE**2 / HORIZON**3, rel=1e-8)
    # trapezoidal rest-to-rest on one interval: q1 - q0 = h (v0 + v1) / 2 = 0 cannot reach d
    trap = prob.solve(method="trapezoidal")
    assert not trap.success and trap.status == "Infeasible_Problem_Detected"


def test_discretization_changes_per_solve_without_a_new_problem():
    prob = rest_to_rest(N=10)
    exact = 12 * 2.0**2 * 1.5**2 / 2.0**3  # 12 m^2 d^2 / T^3, minimum effort of a double integrator
    coarse = prob.solve(method="trapezoidal", N=4)
    fine = prob.solve(method="trapezoidal", N=40, form="forward")
    assert coarse.N == 4 and fine.N == 40 and fine.form == "forward"
    assert abs(fine.cost - exact) < abs(coarse.cost - exact)
    assert prob.collocation.N == 10  # the problem's default is unchanged
    again = prob.solve(collocation=Collocation("trapezoidal", 40, "forward"))
    assert again.cost == pytest.approx(fine.cost, rel=1e-12)


def test_collocation_is_validated_where_given():
    with pytest.raises(ValueError, match="collocation method"):
        Collocation("euler", 10)
    with pytest.raises(ValueError, match="dynamics form"):
        Collocation(form="implicit")
    with pytest.raises(ValueError, match="N"):
        Collocation(N=0)
    with pytest.raises(ValueError, match="N"):
        Problem(slider(), N=2.5, T=1.0)
    with pytest.raises(ValueError, match="collocation method"):
        rest_to_rest().solve(method="rk4")


# --------------------------------------------------------------------------- the method objects on closed forms

H = 0.37  # an interval's length [s]
C = np.array([0.3, -1.2, 2.5, -0.8, 1.1])  # x(t) = sum_i C_i t^i (truncated to the degree a test needs)


def poly(c, t, derivative=0):
    """sum_i c_i t^i (or its derivative) at t."""
    c = np.polynomial.polynomial.polyder(c, derivative) if derivative else c
    return np.polynomial.polynomial.polyval(t, c)


def at_points(method, c, derivative=0):
    """The values of the polynomial c at the points of one interval [0, H], in time order."""
    s = [0.0] + [s for _, s in method.interior] + [1.0]
    return [np.atleast_1d(poly(c, si * H, derivative)) for si in s]


@pytest.mark.parametrize("method, degree", [(HermiteSimpson(4), 3), (Trapezoidal(4), 2)])
def test_a_method_is_exact_on_the_polynomials_of_its_degree(method, degree):
    """Defects zero, interpolants and their rates exact, quadrature exact, for a state of the method's
    degree (cubic: Hermite-Simpson, quadratic: trapezoidal) and an input of its input degree."""
    c = C[:degree + 1]
    x, f = at_points(method, c), at_points(method, c, 1)
    assert all(np.abs(d).max() < 1e-14 for d in method.defects(x, f, H))
    s = np.linspace(0.0, 1.0, 7)[:, None]
    np.testing.assert_allclose(method.state_at(s, x, f, H), poly(c, s * H), rtol=0, atol=1e-14)
    np.testing.assert_allclose(method.state_rate_at(s, x, f, H), poly(c, s * H, 1), rtol=0, atol=1e-13)
    u_c = C[:method.degree[1] + 1]
    u = at_points(method, u_c)
    np.testing.assert_allclose(method.input_at(s, u), poly(u_c, s * H), rtol=0, atol=1e-14)
    np.testing.assert_allclose(method.input_rate_at(s, u) / H, poly(u_c, s * H, 1), rtol=0, atol=1e-13)
    L_c = C[:(3 if isinstance(method, HermiteSimpson) else 1) + 1]  # Simpson: exact for cubics; trapezoid: lines
    integral = np.polynomial.polynomial.polyint(L_c)
    assert method.quadrature(at_points(method, L_c), H)[0] == pytest.approx(poly(integral, H) - poly(integral, 0.0),
                                                                            rel=1e-14)
    rate = np.polynomial.polynomial.polyder(u_c)  # |du/dt|^2 integrated exactly for the input interpolant
    square = np.polynomial.polynomial.polyint(np.polynomial.polynomial.polymul(rate, rate))
    assert method.rate_squared_integral(u, H, np.dot) == pytest.approx(poly(square, H) - poly(square, 0.0), rel=1e-13)


def test_the_defects_see_a_state_beyond_the_degree():
    """x = t^5: Simpson's rule misses by -h^5/24, the Hermite midpoint by 5 h^5/32 (closed forms); the
    trapezoidal rule (on x = t^3) by -h^3/2."""
    hs, trap = HermiteSimpson(1), Trapezoidal(1)
    c5, c3 = np.array([0, 0, 0, 0, 0, 1.0]), np.array([0, 0, 0, 1.0])
    midpoint, simpson = hs.defects(at_points(hs, c5), at_points(hs, c5, 1), H)
    assert simpson[0] == pytest.approx(-H**5 / 24, rel=1e-12)
    # x_m - (x_0 + x_h)/2 - h/8 (f_0 - f_h) = h^5/32 - h^5/2 + 5 h^5/8
    assert midpoint[0] == pytest.approx(5 * H**5 / 32, rel=1e-12)
    (trapezoid,) = trap.defects(at_points(trap, c3), at_points(trap, c3, 1), H)
    assert trapezoid[0] == pytest.approx(-H**3 / 2, rel=1e-12)


@pytest.mark.parametrize("method", [HermiteSimpson(1), Trapezoidal(1)])
def test_the_lie_group_step_of_a_constant_rate_is_exact(method):
    """A constant body rate w: Theta(s) = w s h for both methods (the commutator w x w vanishes)."""
    w = np.array([0.4, -1.3, 2.2])
    rates = [w] * (len(method.interior) + 2)
    for s in (0.25, 0.5, 1.0):
        np.testing.assert_allclose(method.rotation_increment(s, rates, w, H), w * s * H, rtol=1e-14, atol=1e-15)


def test_quadrature_weights_are_the_rules_on_the_grid():
    """Per unit h: trapezoidal [1/2, 1, .., 1, 1/2]; Simpson 1/6 at the ends, 2/6 at inner knots, 4/6 at midpoints."""
    (knots,) = Trapezoidal(4).quadrature_weights()
    np.testing.assert_allclose(knots, [0.5, 1, 1, 1, 0.5], rtol=1e-15)
    knots, mids = HermiteSimpson(4).quadrature_weights()
    np.testing.assert_allclose(knots, [1 / 6, 2 / 6, 2 / 6, 2 / 6, 1 / 6], rtol=1e-15)
    np.testing.assert_allclose(mids, [4 / 6] * 4, rtol=1e-15)


def trajectory_of(method, c, T=1.1):
    """The Trajectory of q(t) = poly(c) on [0, T] (v = q', a = q'', tau = a) at the method's points."""
    out = {}
    for suffix, s in method.groups:
        t = np.linspace(0.0, T, method.N + 1) if not suffix else (np.arange(method.N) + s) * T / method.N
        out["t" + suffix] = t
        for name, d in (("q", 0), ("v", 1), ("a", 2), ("tau", 2)):
            out[name + suffix] = poly(c, t, d)[:, None]
        out["contact_forces" + suffix] = {}
    return Trajectory(method=method, form="inverse", T=T, **out)


@pytest.mark.parametrize("method, degree", [(HermiteSimpson(3), 3), (Trapezoidal(3), 2)])
def test_sampling_a_trajectory_of_the_method_degree_is_exact(method, degree):
    """A Trajectory of a polynomial of the method's degree samples back to it everywhere (q, v, a),
    and its points come in time order."""
    c = C[:degree + 1]
    traj = trajectory_of(method, c)
    t = np.random.default_rng(3).uniform(0.0, traj.T, 50)
    x = method.sample(traj, t, Layout(1, 1, False))
    for name, d in (("q", 0), ("v", 1), ("a", 2)):
        np.testing.assert_allclose(x[name][:, 0], poly(c, t, d), rtol=0, atol=1e-12, err_msg=name)
    points = method.points(traj)
    assert np.all(np.diff(points["t"]) > 0)
    assert len(points["t"]) == sum(method.count(j) for j in range(len(method.groups)))
    assert points["midpoint"].sum() == (method.N if method.interior else 0)


def test_the_control_points_bound_the_interpolation_between_the_cuts():
    """Bernstein control points of the cubic q on k + 1 pieces: every value of q between two cuts lies within
    the hull of the piece's end values and control points (and the hull is not trivially wide)."""
    method, k = HermiteSimpson(1), 2
    c = np.array([0.0, 3.0, -9.0, 6.5])  # overshoots inside the interval
    x, f = at_points(method, c), at_points(method, c, 1)
    rows, cuts = method.control_points(k, [x], [f], [at_points(method, np.array([0.0]))], H)
    control = np.array([p[0] for i, p in rows if i == 0]).reshape(k + 1, 2)  # two interior points per cubic piece
    assert [s for s, _, _ in cuts] == [1 / 3, 2 / 3]  # (no cut at a midpoint here)
    edges = np.linspace(0.0, 1.0, k + 2)
    for j in range(k + 1):
        s = np.linspace(edges[j], edges[j + 1], 50)
        values = poly(c, s * H)
        hull = np.concatenate([control[j], poly(c, edges[j:j + 2] * H)])
        assert hull.min() - 1e-12 <= values.min() and values.max() <= hull.max() + 1e-12
        assert hull.max() - hull.min() < 2 * (values.max() - values.min()) + 1e-12


def test_the_points_of_the_methods():
    hs, trap = HermiteSimpson(2), Trapezoidal(2)
    assert [t for t, _, _ in hs.point_times(1.0)] == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert hs.point_at(0.25) == (1, 0) and hs.point_at(0.5) == (0, 1) and hs.point_at(0.3) is None
    assert trap.point_at(0.25) is None and trap.point_at(1.0) == (0, 2)
    assert hs.split_name("rnea_mid") == ("rnea", 0.5) and hs.split_name("rnea") == ("rnea", 0.0)
    assert hs.interval_points(1) == [(0, 1), (1, 1), (0, 2)] and trap.interval_points(1) == [(0, 1), (0, 2)]
    knots_to_knots, mid_start = [(0, 0), (1, 0), (0, 1)], [(1, 0), (0, 1), (1, 1)]
    assert hs.holds_at_knots(knots_to_knots) and not hs.holds_at_knots(mid_start)
    assert not HermiteSimpson(2, "points").holds_at_knots(knots_to_knots)
    assert not trap.holds_at_knots(knots_to_knots) and trap.slack_contacts(3) == [] and hs.slack_contacts(2) == [0, 1]
    assert "DIRCON" in hs.contact_scheme() and "(trapezoidal)" in trap.contact_scheme()


def test_method_objects_are_values():
    assert HermiteSimpson(10) == HermiteSimpson(10) != Trapezoidal(10)
    assert HermiteSimpson(10) != HermiteSimpson(10, "points") and len({HermiteSimpson(10), HermiteSimpson(10)}) == 1
    assert pickle.loads(pickle.dumps(HermiteSimpson(7, "points"))) == HermiteSimpson(7, "points")
    assert set(REGISTERED) == set(METHODS) | {"multiple-shooting"} and discretization("trapezoidal", 3) == Trapezoidal(3)
    assert Collocation("trapezoidal", 5).discretization("points") == Trapezoidal(5, "points")
    for bad, message in ((lambda: HermiteSimpson(0), "N"), (lambda: Trapezoidal(2.5), "N"),
                         (lambda: HermiteSimpson(3, "midpoints"), "contact_constraints"),
                         (lambda: discretization("euler", 3), "unknown collocation method")):
        with pytest.raises(ValueError, match=message):
            bad()
