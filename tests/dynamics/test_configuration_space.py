"""pyoptc.integrate (q (+) d) and pyoptc.difference (its inverse): the tangent-space convention of
rnea_derivatives / aba_derivatives. Oracles: Pinocchio's integrate / difference (exact where the two
conventions coincide: a fixed base, or a base tangent that is a pure translation or a pure rotation),
the quaternion algebra written independently in test_simulation_sensitivities.oplus, round trips, and
central differences of aba on robots of example-robot-data."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
from oracles import robot_pair
from oracles import oplus


def tangent(pair, rng, part=None):
    """A random tangent (nv,); with a floating base, part "linear" or "angular" zeroes the other half."""
    d = rng.normal(size=pair.model.nv)
    if pair.floating and part == "linear":
        d[3:6] = 0.0
    elif pair.floating and part == "angular":
        d[0:3] = 0.0
    return d


@pytest.mark.parametrize("name", ["ur5", "kinova", "solo12", "talos"])
@pytest.mark.parametrize("part", ["linear", "angular"])
def test_integrate_and_difference_match_pinocchio(name, part, rng):
    pair = robot_pair(name)
    for _ in range(5):
        q, d = pair.random_q(rng), tangent(pair, rng, part)
        q1 = pyoptc.integrate(pair.model, q, d)
        expected = pin.integrate(pair.pin, pair.q_to_pin(q), pair.v_to_pin(d))
        # (compared on the manifold: a quaternion and its negative are one orientation)
        assert np.abs(pin.difference(pair.pin, expected, pair.q_to_pin(q1))).max() < 1e-12
        np.testing.assert_allclose(pyoptc.difference(pair.model, q, q1), pair.v_from_pin(
            pin.difference(pair.pin, pair.q_to_pin(q), expected)), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", ["solo12", "panda"])
def test_integrate_is_the_independent_oplus_and_difference_inverts_it(name, rng):
    model = robot_pair(name).model
    q = np.array([pyoptc.random_configuration(model, rng) for _ in range(6)])
    d = rng.normal(size=(6, model.nv))
    if model.floating_base:  # |d_ang| < pi: the shorter way round, which difference returns
        d[:, 3:6] *= 3.0 / np.linalg.norm(d[:, 3:6], axis=1, keepdims=True)
    scaled = q.copy()
    if model.floating_base:
        scaled[:, 3:7] *= 2.5  # (any non-zero quaternion length: the result is the unit one's)
    q1 = pyoptc.integrate(model, scaled, d)  # batched
    for i in range(6):
        np.testing.assert_allclose(q1[i], oplus(model, q[i], d[i]), rtol=0, atol=1e-14)
    np.testing.assert_allclose(pyoptc.difference(model, q, q1), d, rtol=0, atol=1e-13)
    back = pyoptc.integrate(model, q, pyoptc.difference(model, q, q1[::-1]))
    assert np.abs(pyoptc.difference(model, back, q1[::-1])).max() < 1e-13


def test_tiny_and_half_turn_rotations():
    model = robot_pair("solo12").model
    q = pyoptc.random_configuration(model, np.random.default_rng(3))
    for angle in (1e-12, 1e-6, 1e-3, np.pi - 1e-9):
        d = np.zeros(model.nv)
        d[3:6] = angle * np.array([2.0, -1.0, 2.0]) / 3.0
        # (a unit quaternion holds an orientation to ~1e-16 rad: that is the absolute round-off)
        np.testing.assert_allclose(pyoptc.difference(model, q, pyoptc.integrate(model, q, d)), d, rtol=1e-9, atol=1e-15)
    # a turn by more than pi comes back as the shorter turn the other way
    d = np.zeros(model.nv)
    d[5] = 1.5 * np.pi
    assert pyoptc.difference(model, q, pyoptc.integrate(model, q, d))[5] == pytest.approx(-0.5 * np.pi, abs=1e-12)
    d[3:6] = [1e200, -1e200, 3e199]  # (finite: the angle is formed without overflow)
    assert np.all(np.isfinite(pyoptc.integrate(model, q, d)))
    q2 = q.copy()
    q2[3:7] *= -1.0  # the same orientation
    assert np.abs(pyoptc.difference(model, q, q2)).max() < 1e-15


def test_bad_arguments_are_named():
    model = robot_pair("solo12").model
    q = pyoptc.random_configuration(model, np.random.default_rng(4))
    zero = q.copy()
    zero[3:7] = 0.0
    with pytest.raises(ValueError, match="quaternion"):
        pyoptc.integrate(model, zero, np.zeros(model.nv))
    with pytest.raises(ValueError, match="q1"):
        pyoptc.difference(model, q, q[:-1])
    with pytest.raises(ValueError, match=r"d has shape \(19,\), expected \(18,\)"):
        pyoptc.integrate(model, q, np.zeros(model.nq))
    out = np.empty(model.nq)
    assert pyoptc.integrate(model, q, np.zeros(model.nv), out=out) is out
    np.testing.assert_allclose(out[7:], q[7:], rtol=0, atol=0)


@pytest.mark.parametrize("rel, floating", [("icub_description/robots/icub.urdf", True),
                                           ("allegro_hand_description/urdf/allegro_left_hand.urdf", False)])
def test_aba_derivatives_are_central_differences_along_integrate(rel, floating):
    """On robots the other derivative tests do not load: iCub (unaligned axes, cond(M) ~ 1e7 here) and the
    Allegro hand, with viscous and smoothed Coulomb friction and armature; q moved along integrate."""
    import warnings

    from robots import ROBOTS_DIR

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (their inertias are repaired, with a warning per link)
        model = pyoptc.Model.from_urdf(str(ROBOTS_DIR / rel), floating_base=floating, repair_inertia=True)
    joints = np.r_[np.zeros(6 if floating else 0), np.ones(model.nv - (6 if floating else 0))]
    model = model.copy_with(joint_friction=True, damping=0.3 * joints, friction=0.2 * joints, coulomb_smoothing=0.5,
                            armature=0.05 * joints)
    rng = np.random.default_rng(5)
    q, v, tau = pyoptc.random_configuration(model, rng), rng.normal(size=model.nv), rng.normal(size=model.nv)
    da_dq, da_dv, _ = pyoptc.aba_derivatives(model, q, v, tau)
    eps, E = 1e-6, np.eye(model.nv)
    fd_q = np.array([pyoptc.aba(model, pyoptc.integrate(model, q, eps * e), v, tau)
                     - pyoptc.aba(model, pyoptc.integrate(model, q, -eps * e), v, tau) for e in E]).T / (2 * eps)
    fd_v = np.array([pyoptc.aba(model, q, v + eps * e, tau) - pyoptc.aba(model, q, v - eps * e, tau) for e in E]).T / (2 * eps)
    assert np.abs(da_dq - fd_q).max() < 1e-5 * np.abs(da_dq).max()
    assert np.abs(da_dv - fd_v).max() < 1e-5 * np.abs(da_dv).max()


def test_the_casadi_twin_and_its_derivatives_through_the_series_branches():
    """fns.integrate / fns.difference equal the C++ ones, and CasADi's AD through them is finite at
    d = 0 (where sqrt(|d|^2) has no derivative: the series branches must carry it): the Jacobian of
    q (+) d at d = 0 is that of central differences of pyoptc.integrate, and that of
    difference(q, q (+) d) is the identity."""
    import casadi as cs

    model = robot_pair("solo12").model
    fns = pyoptc.symbolic.functions(model)
    rng = np.random.default_rng(6)
    q, d = pyoptc.random_configuration(model, rng, unit_quaternion=False), rng.normal(size=model.nv)
    np.testing.assert_allclose(np.ravel(fns.integrate(q, d)), pyoptc.integrate(model, q, d), rtol=0, atol=1e-15)
    q1 = pyoptc.integrate(model, q, d)
    np.testing.assert_allclose(np.ravel(fns.difference(q, q1)), pyoptc.difference(model, q, q1), rtol=0, atol=1e-14)
    x = cs.SX.sym("d", model.nv)
    E = np.array(cs.Function("E", [x], [cs.jacobian(fns.integrate(q, x), x)])(np.zeros(model.nv)))
    eps = 1e-6
    fd = np.array([pyoptc.integrate(model, q, eps * e) - pyoptc.integrate(model, q, -eps * e)
                   for e in np.eye(model.nv)]).T / (2 * eps)
    assert np.all(np.isfinite(E)) and np.abs(E - fd).max() < 1e-9
    I = np.array(cs.Function("I", [x], [cs.jacobian(fns.difference(q, fns.integrate(q, x)), x)])(np.zeros(model.nv)))
    np.testing.assert_allclose(I, np.eye(model.nv), rtol=0, atol=1e-12)
