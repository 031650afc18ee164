"""Coriolis matrix and the configuration-space coefficient matrices.

Oracles: Pinocchio's computeCoriolisMatrix (same URDF), identities (C v + g = nonlinear_effects,
dM/dt - 2C skew with dM/dt by CasADi AD of the mirror's CRBA, Christoffel symmetry
C(q, x) y = C(q, y) x), and Craig's closed-form two-link arm (eq. 6.58), written out here.
"""

import casadi as cs
import numpy as np
import pinocchio as pin
import pytest

import pyoptc
import pyoptc.symbolic as ps
from oracles import assert_close, robot_pair
from craig import L1, L2, M2, craig_builder_model

RTOL = 1e-9
ALL = ["ur5", "panda", "kinova", "baxter", "tiago_pro", "solo12", "talos"]
FIXED = ["ur5", "panda", "kinova"]


@pytest.mark.parametrize("name", ALL)
def test_against_pinocchio(name, rng):
    pair = robot_pair(name)
    for _ in range(3):
        q, v, _a = pair.random_state(rng)
        C = pyoptc.coriolis_matrix(pair.model, q, v)
        Cp = pin.computeCoriolisMatrix(pair.pin, pair.data, pair.q_to_pin(q), pair.v_to_pin(v))
        assert_close(C, pair.v_from_pin(Cp, axes=(0, 1)), RTOL, f"{name} C(q, v)")


@pytest.mark.parametrize("name", ALL)
def test_c_v_plus_g_is_nonlinear_effects(name, rng):
    pair = robot_pair(name)
    q, v, _a = pair.random_state(rng)
    C = pyoptc.coriolis_matrix(pair.model, q, v)
    h = pyoptc.nonlinear_effects(pair.model, q, v)
    assert_close(C @ v + pyoptc.gravity(pair.model, q), h, RTOL, f"{name} C v + g")


@pytest.mark.parametrize("name", ["ur5", "panda", "kinova", "baxter", "tiago_pro"])
def test_christoffel_symmetry(name, rng):
    """Gamma_ijk = Gamma_ikj  <=>  C(q, x) y = C(q, y) x (what singles out the Christoffel C).
    Fixed bases only: a floating base's v (base twist in the base frame) is not the derivative of
    coordinates, and the symmetry does not hold there (for Pinocchio's C either)."""
    pair = robot_pair(name)
    q = pair.random_q(rng)
    x, y = rng.normal(size=(2, pair.model.nv))
    Cx, Cy = pyoptc.coriolis_matrix(pair.model, q, x), pyoptc.coriolis_matrix(pair.model, q, y)
    assert_close(Cx @ y, Cy @ x, RTOL, f"{name} C(x) y")
    assert_close(pyoptc.coriolis_matrix(pair.model, q, x + 2 * y), Cx + 2 * Cy, RTOL, f"{name} linear in v")


@pytest.mark.parametrize("name", FIXED)
def test_mdot_minus_2c_skew(name, rng):
    pair = robot_pair(name)
    model, nv = pair.model, pair.model.nv
    qs, vs = cs.SX.sym("q", model.nq), cs.SX.sym("v", nv)
    Mdot = cs.Function("Mdot", [qs, vs], [cs.reshape(cs.jtimes(cs.vec(ps.functions(model).crba(qs)), qs, vs), nv, nv)])
    for _ in range(3):
        q, v, _a = pair.random_state(rng)
        C = pyoptc.coriolis_matrix(model, q, v)
        Md = np.array(Mdot(q, v))
        assert_close(C + C.T, Md, RTOL, f"{name} C + C^T = dM/dt")
        S = Md - 2 * C
        assert_close(S + S.T, np.zeros_like(S), RTOL * max(1.0, np.linalg.norm(Md)), f"{name} skew")


def test_friction_and_armature_are_not_in_c(rng):
    pair = robot_pair("panda")
    nv = pair.model.nv
    b, c = rng.uniform(0.1, 1, nv), rng.uniform(0.1, 1, nv)
    rough = pair.model.copy_with(damping=b, friction=c, joint_friction=True, armature=0.3)
    q, v, _a = pair.random_state(rng)
    C = pyoptc.coriolis_matrix(rough, q, v)
    assert_close(C, pyoptc.coriolis_matrix(pair.model, q, v), RTOL, "friction / armature change C")
    h = pyoptc.nonlinear_effects(rough, q, v)
    assert_close(C @ v + pyoptc.gravity(rough, q) + b * v + c * np.sign(v), h, RTOL, "h with friction")


def test_batched(rng):
    pair = robot_pair("solo12")
    Q = np.array([pair.random_q(rng) for _ in range(5)])
    V = rng.normal(size=(5, pair.model.nv))
    out = pyoptc.coriolis_matrix(pair.model, Q, V)
    assert out.shape == (5, pair.model.nv, pair.model.nv)
    for i in range(5):
        assert_close(out[i], pyoptc.coriolis_matrix(pair.model, Q[i], V[i]), 0.0, f"row {i}")
    B = pyoptc.coriolis_coefficients(pair.model, Q)
    assert B.shape == (5, pair.model.nv, pair.model.nv * (pair.model.nv - 1) // 2)
    assert_close(B[3], pyoptc.coriolis_coefficients(pair.model, Q[3]), 0.0, "B row 3")
    Cc = pyoptc.centrifugal_coefficients(pair.model, Q)
    assert_close(Cc[2], pyoptc.centrifugal_coefficients(pair.model, Q[2]), 0.0, "Cc row 2")


def test_bad_input():
    model = craig_builder_model()
    with pytest.raises(ValueError, match="v"):
        pyoptc.coriolis_matrix(model, [0.0, 0.0], [1.0])
    with pytest.raises(ValueError):
        pyoptc.coriolis_matrix(model, [0.0, np.nan], [1.0, 0.0])
    with pytest.raises(ValueError):
        pyoptc.coriolis_coefficients(model, np.zeros(3))


# --------------------------------------------------------------------------- B and Cc


def velocity_products(v):
    """[v0 v1, v0 v2, ..., v1 v2, ...] (row-major upper triangle), written out independently."""
    n = len(v)
    return np.array([v[j] * v[k] for j in range(n) for k in range(j + 1, n)])


def test_craig_two_link_coefficients():
    """Craig eq. 6.58: V = [-m2 l1 l2 s2 v2^2 - 2 m2 l1 l2 s2 v1 v2, m2 l1 l2 s2 v1^2], so
    B = [[-2 m2 l1 l2 s2], [0]] and Cc = [[0, -m2 l1 l2 s2], [m2 l1 l2 s2, 0]]."""
    model = craig_builder_model()
    for t2 in (-2.1, -0.3, 0.0, 0.8, 2.9):
        q = np.array([0.4, t2])
        k = M2 * L1 * L2 * np.sin(t2)
        assert_close(pyoptc.coriolis_coefficients(model, q), [[-2 * k], [0.0]], 1e-12, f"B at {q}")
        assert_close(pyoptc.centrifugal_coefficients(model, q), [[0.0, -k], [k, 0.0]], 1e-12, f"Cc at {q}")


def test_coefficients_identity_panda(rng):
    pair = robot_pair("panda")
    model = pair.model
    for _ in range(5):
        q, v, _a = pair.random_state(rng)
        B = pyoptc.coriolis_coefficients(model, q)
        Cc = pyoptc.centrifugal_coefficients(model, q)
        Cv = pyoptc.nonlinear_effects(model, q, v) - pyoptc.gravity(model, q)
        assert_close(B @ velocity_products(v) + Cc @ v**2, Cv, RTOL, "B[vv] + Cc[v^2] = C v")
        assert_close(pyoptc.coriolis_matrix(model, q, v) @ v, Cv, RTOL, "C v")


def test_craig_with_gravity_unused():
    """The coefficients depend on q only: gravity does not enter them."""
    model = craig_builder_model()
    g0 = model.copy_with(gravity=[0, 0, 0])
    q = np.array([0.3, 1.1])
    assert_close(pyoptc.coriolis_coefficients(g0, q), pyoptc.coriolis_coefficients(model, q), 0.0, "B vs gravity")
