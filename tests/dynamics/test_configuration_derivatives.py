"""pyoptc.integrate_derivatives / difference_derivatives: the Jacobians of q (+) d and of its inverse in the tangent
spaces (Pinocchio's dIntegrate / dDifference, ARG0 and ARG1). Oracles: Pinocchio where the two manifolds are the
same (1-dof joints, continuous ones included, and ball joints; a free flyer's rotation rows when its tangent turns
without translating: Pinocchio's base is SE(3), pyoptc's R^3 x SO(3)); central differences through the numpy
manifold of oracles.py (oplus / ominus, written independently of pyoptc); and identities (the two Jacobians of a
round trip are inverses, d = 0 gives identities)."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
from ball_joints import models as ball_joint_models
from oracles import assert_close, ominus, oplus, pair_of, robot_pair
from urdfs import MIMIC_SLIDERS

ARG0, ARG1 = pin.ArgumentPosition.ARG0, pin.ArgumentPosition.ARG1


def spherical_pair(floating):
    return pair_of(*ball_joint_models(floating), "spherical")


def pairs():
    """(id, pair): fixed-base arms (the Kinova's continuous joints), robots on a free flyer, ball joints."""
    return [("ur5", robot_pair("ur5")), ("kinova", robot_pair("kinova")), ("solo12", robot_pair("solo12")),
            ("talos", robot_pair("talos")), ("balls", spherical_pair(False)), ("balls_floating", spherical_pair(True))]


def tangent(model, rng, angle=None):
    """A random tangent (nv,); every rotation vector in it (base, ball joints) scaled to |w| = angle if given."""
    d = rng.normal(size=model.nv)
    for kind, iv in zip(model.body_joint_types, model.body_idx_v):
        kv = iv + 3 if kind == "free_flyer" else iv if kind == "spherical" else None
        if kv is not None and angle is not None:
            d[kv: kv + 3] *= angle / np.linalg.norm(d[kv: kv + 3])
    return d


def central(f, nv, h=1e-6):
    """(nv, nv): column j = (f(h e_j) - f(-h e_j)) / 2h."""
    return np.array([(f(h * e) - f(-h * e)) / (2 * h) for e in np.eye(nv)]).T


def numpy_jacobians(model, q0, d):
    """The four Jacobians by central differences on the numpy manifold: q1 = q0 (+) d, perturbations in the
    tangent spaces (charts ominus(., q1) and ominus(., q0) at their base points)."""
    q1 = oplus(model, q0, d)
    d0 = ominus(model, q1, q0)
    nv = model.nv
    return (central(lambda e: ominus(model, oplus(model, oplus(model, q0, e), d), q1), nv),
            central(lambda e: ominus(model, oplus(model, q0, d + e), q1), nv),
            central(lambda e: ominus(model, q1, oplus(model, q0, e)) - d0, nv),
            central(lambda e: ominus(model, oplus(model, q1, e), q0) - d0, nv))


def pin_jacobians(pair, q0, d):
    """Pinocchio's dIntegrate (ARG0, ARG1) at (q0, d) and dDifference (ARG0, ARG1) at (q0, q0 (+) d), pyoptc order."""
    qp, dp = pair.q_to_pin(q0), pair.v_to_pin(d)
    q1 = pin.integrate(pair.pin, qp, dp)
    out = [pin.dIntegrate(pair.pin, qp, dp, ARG0), pin.dIntegrate(pair.pin, qp, dp, ARG1),
           pin.dDifference(pair.pin, qp, q1, ARG0), pin.dDifference(pair.pin, qp, q1, ARG1)]
    return [pair.v_from_pin(x, axes=(0, 1)) for x in out]


def ours(model, q0, d):
    q1 = pyoptc.integrate(model, q0, d)
    return pyoptc.integrate_derivatives(model, q0, d) + pyoptc.difference_derivatives(model, q0, q1)


NAMES = ("dq_dq", "dq_dd", "dd_dq0", "dd_dq1")


@pytest.mark.parametrize("index", range(6), ids=[name for name, _ in pairs()])
@pytest.mark.parametrize("angle", [None, 1e-12, np.pi - 1e-6], ids=["random", "tiny", "near_pi"])
def test_equal_pinocchio_where_the_manifolds_agree(index, angle, rng):
    """Everything on fixed-base models (continuous and ball joints); on a free flyer, all but its 6 x 6 block, and
    its rotation rows when the base tangent is a pure rotation (where SE(3)'s and R^3 x SO(3)'s rotation rows agree)."""
    name, pair = pairs()[index]
    model = pair.model
    for _ in range(3):
        q0, d = pair.random_q(rng), tangent(model, rng, angle)
        if model.floating_base:
            d[0:3] = 0.0
        got, expected = ours(model, q0, d), pin_jacobians(pair, q0, d)
        for x, y, what in zip(got, expected, NAMES):
            assert x.shape == (model.nv, model.nv) and x.flags.c_contiguous
            if model.floating_base:
                x, y = x.copy(), y.copy()
                x[0:3, 0:3] = y[0:3, 0:3] = 0.0  # (the translation rows of the two conventions: next test)
            assert_close(x, y, 1e-12, f"{name} {what}")


@pytest.mark.parametrize("index", [2, 3, 5], ids=["solo12", "talos", "balls_floating"])
@pytest.mark.parametrize("angle", [None, 1e-12, 1e-5, 2.0, np.pi - 1e-4], ids=["random", "tiny", "series_edge", "large",
                                                                              "near_pi"])
def test_equal_central_differences_on_the_numpy_manifold(index, angle, rng):
    """Free flyers with translation and rotation together (the blocks Pinocchio does not share), the series
    branches of the SO(3) Jacobians (|w| = 1e-12, just above their 1e-4 switch) and turns near pi."""
    name, pair = pairs()[index]
    model = pair.model
    for _ in range(2):
        q0, d = pair.random_q(rng), tangent(model, rng, angle)
        for x, y, what in zip(ours(model, q0, d), numpy_jacobians(model, q0, d), NAMES):
            assert_close(x, y, 1e-8, f"{name} |w| {angle} {what}")


@pytest.mark.parametrize("index", range(6), ids=[name for name, _ in pairs()])
def test_round_trip_jacobians_are_inverses_and_zero_gives_identities(index, rng):
    """difference(q0, q0 (+) d) = d: dd_dq1 dq_dd = I (|w| < pi); d = 0: dq_dq = dq_dd = dd_dq1 = I, dd_dq0 = -I."""
    _, pair = pairs()[index]
    model, I = pair.model, np.eye(pair.model.nv)
    for angle in (None, 1e-9, 3.0):
        q0, d = pair.random_q(rng), tangent(model, rng, angle)
        _, dq_dd = pyoptc.integrate_derivatives(model, q0, d)
        _, dd_dq1 = pyoptc.difference_derivatives(model, q0, pyoptc.integrate(model, q0, d))
        assert_close(dd_dq1 @ dq_dd, I, 1e-12, "dd_dq1 dq_dd")
    q0 = pair.random_q(rng)
    dq_dq, dq_dd = pyoptc.integrate_derivatives(model, q0, np.zeros(model.nv))
    assert np.array_equal(dq_dq, I) and np.array_equal(dq_dd, I)
    dd_dq0, dd_dq1 = pyoptc.difference_derivatives(model, q0, q0)
    assert_close(dd_dq0, -I, 1e-15, "dd_dq0 at q1 = q0")
    assert_close(dd_dq1, I, 1e-15, "dd_dq1 at q1 = q0")


def test_huge_rotation_vectors_give_the_limit_of_the_right_jacobian(rng):
    """|w| = 1e120 .. 1e300 (finite: as integrate): Jr(w) = I - (1 - cos t) / t^2 [w]x + (t - sin t) / t^3 [w]x^2
    tends to I + [n]x^2 = n n^T (n = w / |w|) as t grows, to 1 / t."""
    model = robot_pair("solo12").model
    q0 = pyoptc.random_configuration(model, rng)
    n = np.array([2.0, -1.0, 2.0]) / 3.0
    for t in (1e120, 1e200, 1e300):
        d = np.zeros(model.nv)
        d[3:6] = t * n
        _, dq_dd = pyoptc.integrate_derivatives(model, q0, d)
        assert_close(dq_dd[3:6, 3:6], np.outer(n, n), 1e-15, f"Jr at |w| = {t}")


def test_batches_out_arrays_and_non_unit_quaternions(rng):
    pair = robot_pair("solo12")
    model = pair.model
    Q = np.array([pair.random_q(rng) for _ in range(4)])
    D = rng.normal(size=(4, model.nv))
    Q1 = pyoptc.integrate(model, Q, D)
    A, B = pyoptc.integrate_derivatives(model, Q, D)
    C, E = pyoptc.difference_derivatives(model, Q, Q1)
    assert A.shape == (4, model.nv, model.nv)
    scaled = Q.copy()
    scaled[:, 3:7] *= -2.5  # (the same orientations)
    for i in range(4):
        a, b = pyoptc.integrate_derivatives(model, Q[i], D[i])
        c, e = pyoptc.difference_derivatives(model, Q[i], Q1[i])
        assert all(np.array_equal(x[i], y) for x, y in zip((A, B, C, E), (a, b, c, e)))
        c2, e2 = pyoptc.difference_derivatives(model, scaled[i], Q1[i])
        assert_close(c2, c, 1e-14, "dd_dq0, quaternion scaled")
        assert_close(e2, e, 1e-14, "dd_dq1, quaternion scaled")
    out = (np.empty((4, model.nv, model.nv)), np.empty((4, model.nv, model.nv)))
    assert pyoptc.integrate_derivatives(model, Q, D, out=out) is out
    assert np.array_equal(out[0], A) and np.array_equal(out[1], B)


def test_a_model_with_mimic_joints_moves_its_independent_coordinates(rng):
    """Central differences of pyoptc's own integrate / difference (oracles.oplus does not expand mimic joints)."""
    model = pyoptc.Model.from_urdf(MIMIC_SLIDERS, mimic=True, floating_base=True)
    q0, d = pyoptc.random_configuration(model, rng), rng.normal(size=model.nv)
    q1 = pyoptc.integrate(model, q0, d)
    plus, minus = (lambda q, e: pyoptc.integrate(model, q, e)), (lambda a, b: pyoptc.difference(model, a, b))
    nv = model.nv
    expected = (central(lambda e: minus(q1, plus(plus(q0, e), d)), nv),
                central(lambda e: minus(q1, plus(q0, d + e)), nv),
                central(lambda e: minus(plus(q0, e), q1) - d, nv), central(lambda e: minus(q0, plus(q1, e)) - d, nv))
    for x, y, what in zip(ours(model, q0, d), expected, NAMES):
        assert_close(x, y, 1e-8, f"mimic {what}")


def test_bad_arguments_are_named():
    model = robot_pair("solo12").model
    q = pyoptc.random_configuration(model, np.random.default_rng(4))
    zero, nan = q.copy(), q.copy()
    zero[3:7] = 0.0
    nan[8] = np.nan
    with pytest.raises(ValueError, match="quaternion"):
        pyoptc.integrate_derivatives(model, zero, np.zeros(model.nv))
    with pytest.raises(ValueError, match="quaternion"):
        pyoptc.difference_derivatives(model, q, zero)
    with pytest.raises(ValueError, match=r"d has shape \(19,\), expected \(18,\)"):
        pyoptc.integrate_derivatives(model, q, np.zeros(model.nq))
    with pytest.raises(ValueError, match="q1"):
        pyoptc.difference_derivatives(model, q, q[:-1])
    with pytest.raises(ValueError, match="non-finite"):
        pyoptc.integrate_derivatives(model, nan, np.zeros(model.nv))
    with pytest.raises(ValueError, match="non-finite"):
        pyoptc.difference_derivatives(model, q, nan)
    with pytest.raises(ValueError, match="out must be a tuple of 2"):
        pyoptc.integrate_derivatives(model, q, np.zeros(model.nv), out=np.empty((18, 18)))
