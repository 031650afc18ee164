"""The state-deviation cost (Problem.minimize_state_deviation): its tangent deviation is the C++ core's
pyoptc.difference, up to the rotations' exact 2 sin(angle / 2) / angle scaling (and their sign, which the
cost's squares do not see); the planned term equals the
trapezoidal quadrature of |w_q e(q)|^2 + |w_v v|^2 computed from pyoptc.difference at the knots (fixed and
floating base); it pulls the plan toward the reference; it round-trips in the description; bad weights,
references and files are refused by name."""

import casadi as cs
import numpy as np
import pytest

import pyoptc
from ball_joints import models
from pyoptc.ocp import Problem
from pyoptc.ocp.floating_base import Layout
from small_problems import arm, body, hop, quat


def tangent_deviation(model, layout, q_ref, q):
    """The expected e(q) (nv,): pyoptc.difference (C++), each rotation block scaled by 2 sin(t / 2) / t."""
    d = pyoptc.difference(model, q_ref, q)
    for _, j in layout.rotations:
        t = np.linalg.norm(d[j:j + 3])
        d[j:j + 3] *= 2 * np.sin(t / 2) / t if t > 0 else 1.0
    return d


def random_configuration(model, layout, rng):
    q = rng.uniform(-1.0, 1.0, model.nq)
    for i, _ in layout.rotations:  # turns below pi: pyoptc.difference's log is then the shortest turn
        q[i:i + 4] = quat(rng.normal(size=3), rng.uniform(0.0, 3.0))
    return q


@pytest.mark.parametrize("floating", [True, False])
def test_the_deviation_is_the_core_difference(floating):
    model, _ = models(floating)
    layout = Layout(model.nq, model.nv, floating, [i for i in model.quaternion_indices if not floating or i != 3])
    q, q_ref = cs.SX.sym("q", model.nq), cs.SX.sym("q_ref", model.nq)
    deviation = cs.Function("e", [q, q_ref], [layout.deviation(q, q_ref)])
    rng = np.random.default_rng(7)
    for _ in range(20):
        a, b = random_configuration(model, layout, rng), random_configuration(model, layout, rng)
        e, expected = np.asarray(deviation(b, a)).ravel(), tangent_deviation(model, layout, a, b)
        for _, j in layout.rotations:  # a turn beyond pi: the quaternion's vector part points the other way
            if e[j:j + 3] @ expected[j:j + 3] < 0:
                e[j:j + 3] *= -1.0
        np.testing.assert_allclose(e, expected, rtol=0, atol=1e-13)
        flipped = b.copy()
        for i, _ in layout.rotations:
            flipped[i:i + 4] *= -1.0  # the same rotation: the cost (the squares) is the same
        np.testing.assert_allclose(np.abs(np.asarray(deviation(flipped, a)).ravel()), np.abs(e), atol=1e-13)


def trapezoid(t, f):
    return float(np.sum(np.diff(t) * (f[:-1] + f[1:]) / 2))


def planned_term(model, layout, sol, q_ref, w_q, w_v):
    e = np.array([tangent_deviation(model, layout, q_ref, q) for q in sol.q])
    return trapezoid(sol.t, np.sum((w_q * e) ** 2, axis=1) + np.sum((w_v * sol.v) ** 2, axis=1))


def test_the_planned_term_is_the_quadrature_of_the_deviation():
    w_q, w_v, q_ref = np.array([2.0, 0.5]), np.array([0.3, 1.0]), np.array([0.5, -0.2])
    prob = Problem(arm(), N=40, T=1.0).start([0.0, 0.0]).goal([1.0, -0.5]).minimize_effort()
    prob.minimize_state_deviation(4.0, reference=q_ref, configuration_weights=w_q, velocity_weights=w_v)
    sol = prob.solve(method="trapezoidal")
    assert sol.success
    layout = Layout(2, 2, False)
    expected = planned_term(prob.reduced_model, layout, sol, q_ref, w_q, w_v)
    assert sol.cost_terms["state_deviation"] == pytest.approx(expected, rel=1e-9)  # (unweighted)
    assert sol.cost == pytest.approx(sol.cost_terms["effort"] + 4.0 * expected, rel=1e-9)
    plain = Problem(arm(), N=40, T=1.0).start([0.0, 0.0]).goal([1.0, -0.5]).minimize_effort()
    plain = plain.solve(method="trapezoidal")
    assert planned_term(prob.reduced_model, layout, plain, q_ref, w_q, w_v) > 1.05 * expected  # it pulled


@pytest.mark.filterwarnings("ignore:the collocation error")  # (the coarse hop: the term is what is checked)
def test_a_floating_base_plan_reports_the_core_deviation():
    """A hop (free flyer and a prismatic leg, contacts): the term at the solution equals its quadrature from
    pyoptc.difference, with the rotation weighted per axis."""
    from small_problems import hopper

    prob = hop(hopper(), N=40)
    q_ref = prob.q0.copy()
    q_ref[3:7] = quat([0.3, -1.0, 0.2], 0.2)  # a turned reference: the rotation part is not zero
    w_q = np.array([0.5, 1.0, 2.0, 3.0, 1.0, 0.5, 1.5])
    w_v = np.full(prob.nv, 0.1)
    prob.minimize_state_deviation(0.01, reference=q_ref, configuration_weights=w_q, velocity_weights=w_v)
    sol = prob.solve(method="trapezoidal")
    assert sol.success, sol.message
    layout = Layout(prob.nq, prob.nv, True)
    expected = planned_term(prob.reduced_model, layout, sol, q_ref, w_q, w_v)
    assert sol.cost_terms["state_deviation"] == pytest.approx(expected, rel=1e-8)


def test_it_round_trips_in_the_description():
    prob = Problem(body(), N=8, T=1.0).start(np.r_[0, 0, 1.0, 0, 0, 0, 1]).minimize_effort()
    prob.minimize_state_deviation(2.5, configuration_weights=np.arange(6.0), velocity_weights=0.5)
    d = prob.to_dict()
    again = Problem.from_dict(d)
    assert again.to_dict() == d
    assert d["costs"]["state_deviation"] == 2.5
    np.testing.assert_array_equal(again.state_reference.configuration_weights, np.arange(6.0))
    np.testing.assert_array_equal(again.state_reference.velocity_weights, np.full(6, 0.5))
    np.testing.assert_array_equal(again.state_reference.q, prob.q0)


def test_bad_input_is_refused_by_name():
    prob = Problem(arm(), N=8, T=1.0)
    with pytest.raises(ValueError, match="reference=.*prob.start"):
        prob.minimize_state_deviation()
    prob.start([0.0, 0.0])
    for kwargs, match in (({"configuration_weights": [1.0, -1.0]}, "configuration_weights: negative"),
                          ({"velocity_weights": [1.0, np.inf]}, "velocity_weights: entries must be finite"),
                          ({"reference": [1e200, 0.0]}, "reference: entries must be finite and at most 1e"),
                          ({"configuration_weights": [1e10, 0.0]}, "configuration_weights: entries must be"),
                          ({"velocity_weights": [1.0, 2.0, 3.0]}, "velocity_weights: expected a scalar or size 2"),
                          ({"reference": [0.0]}, "reference: expected size 2"),
                          ({"reference": [0.0, np.nan]}, "reference: non-finite")):
        with pytest.raises(ValueError, match=match):
            prob.minimize_state_deviation(**kwargs)
    with pytest.raises(ValueError, match="weight must be finite and >= 0"):
        prob.minimize_state_deviation(-1.0)
    floating = Problem(body(), N=8, T=1.0).start(np.r_[0, 0, 1.0, 0, 0, 0, 1])
    with pytest.raises(ValueError, match="quaternion .* unit norm"):
        floating.minimize_state_deviation(reference=np.r_[0, 0, 1.0, 0, 0, 0, 2])


def test_a_file_is_checked_as_the_api():
    prob = Problem(arm(), N=8, T=1.0).start([0.0, 0.0]).goal([1.0, 0.0]).minimize_state_deviation()
    good = prob.to_dict()
    cases = [
        (lambda d: d.pop("state_reference"), "needs state_reference"),
        (lambda d: d["state_reference"].update(extra=1), "unknown key"),
        (lambda d: d["state_reference"].update(q=[0.0]), "reference: expected size 2"),
        (lambda d: d["state_reference"].update(velocity_weights=["-inf", 1.0]), "velocity_weights: negative"),
        (lambda d: d["state_reference"].update(configuration_weights=[[1.0], 2.0]), "not a list of numbers"),
    ]
    for change, match in cases:
        d = prob.to_dict()
        change(d)
        with pytest.raises(ValueError, match=match):
            Problem.from_dict(d)
    assert Problem.from_dict(good).to_dict() == good
