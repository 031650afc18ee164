"""Joint friction and rotor inertia (Craig, Introduction to Robotics, 3rd ed., sec. 6.12) in the C++ core and the CasADi mirror.

Model: tau = M(q) a + C(q, v) v + g(q) + F(v), with

- F_k(v) = b_k v_k + c_k sign(v_k)             (viscous b = URDF damping, Coulomb c = URDF friction)
- F_k(v) = b_k v_k + c_k tanh(v_k / eps)       when model.coulomb_smoothing = eps > 0
- M(q) = M_links(q) + diag(armature)           (rotor inertia on the diagonal)

friction acts only when model.joint_friction is on (Model.from_urdf(..., joint_friction=True) or
Model.copy_with(joint_friction=True)); armature = 0 and joint_friction = False give back the
plain rigid-body model ("can be switched off").

References: the frictionless model of the same robot (friction terms added by hand), Pinocchio
(model.armature is part of its rnea / aba / crba), and the identities aba(rnea) = a,
aba = M^-1 (tau - h), T = 1/2 v^T M v.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
import pyoptc.symbolic as ps
from oracles import assert_close
from robots import ROBOTS_DIR

PANDA = str(ROBOTS_DIR / "panda_description/urdf/panda.urdf")
SOLO = str(ROBOTS_DIR / "solo_description/robots/solo12.urdf")

# Per-joint coefficients for the 9 Panda coordinates (7 arm joints + 2 prismatic fingers).
B = np.linspace(0.2, 2.0, 9)  # viscous [N m s/rad | N s/m]
C = np.linspace(0.1, 1.0, 9)  # Coulomb [N m | N]
ARM = np.linspace(0.05, 0.45, 9)  # rotor inertia [kg m^2 | kg]
EPS = 0.05  # tanh smoothing [rad/s]


@pytest.fixture(scope="module")
def panda():
    return pyoptc.Model.from_urdf(PANDA)


@pytest.fixture(scope="module")
def solo():
    return pyoptc.Model.from_urdf(SOLO, floating_base=True)


def states(model, rng, n=5):
    """Random (q, v, a); a few velocities exactly zero (sign(0) = 0) and a few tiny ones."""
    out = []
    for i in range(n):
        q = pyoptc.random_configuration(model, rng)
        v = rng.normal(size=model.nv)
        a = rng.normal(size=model.nv)
        if i == 0:
            v[-4:] = 0.0
        if i == 1:
            v[-3:] = [1e-3, -1e-3, 2e-2]  # inside the tanh band
        out.append((q, v, a))
    return out


def coulomb(v, eps):
    return np.tanh(v / eps) if eps > 0 else np.sign(v)


def flat(x):
    """A casadi DM as a flat numpy array."""
    return x.full().ravel()


def joint_mask(model):
    """1 on actuated coordinates, 0 on a free-flyer's 6 (which have no motor)."""
    mask = np.ones(model.nv)
    if model.floating_base:
        mask[:6] = 0.0
    return mask


# ----------------------------------------------------------------------------- URDF and settings

URDF = """<?xml version="1.0"?>
<robot name="fric">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0 0 -0.5"/><mass value="1.0"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.001"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.1 0 0"/><mass value="0.5"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0 0 0"/><mass value="0.2"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="20" velocity="5"/><dynamics damping="0.5" friction="0.25"/></joint>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/><origin xyz="0 0 -1"/>
    <axis xyz="0 0 1"/><dynamics damping="0.125"/></joint>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/><origin xyz="0.2 0 0"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="50" velocity="1"/><dynamics friction="2.0"/></joint>
</robot>"""


def test_urdf_dynamics_tags_are_read():
    m = pyoptc.Model.from_urdf(URDF)
    assert m.joint_names == ["j1", "j2", "j3"]
    np.testing.assert_array_equal(m.damping, [0.5, 0.125, 0.0])
    np.testing.assert_array_equal(m.friction, [0.25, 0.0, 2.0])
    np.testing.assert_array_equal(m.armature, np.zeros(3))
    assert m.joint_friction is False  # off by default
    mf = pyoptc.Model.from_urdf(URDF, joint_friction=True)
    assert mf.joint_friction is True
    np.testing.assert_array_equal(mf.damping, m.damping)
    np.testing.assert_array_equal(mf.friction, m.friction)
    # the URDF coefficients act in rnea: tau_f - tau = b v + c sign(v)
    q, v, a = np.array([0.3, -0.2, 0.1]), np.array([0.7, -1.5, -0.4]), np.array([0.2, 0.1, -0.3])
    expected = m.damping * v + m.friction * np.sign(v)
    np.testing.assert_allclose(pyoptc.rnea(mf, q, v, a) - pyoptc.rnea(m, q, v, a), expected, rtol=0, atol=1e-13)


def test_urdf_friction_matches_pinocchio_reading(panda):
    pm = pin.buildModelFromUrdf(PANDA)
    np.testing.assert_array_equal(panda.damping, pm.damping)
    np.testing.assert_array_equal(panda.friction, pm.friction)


def test_copy_with_sets_and_leaves_original_alone(panda):
    m = panda.copy_with(damping=B, friction=C, armature=ARM, joint_friction=True, coulomb_smoothing=EPS)
    np.testing.assert_array_equal(m.damping, B)
    np.testing.assert_array_equal(m.friction, C)
    np.testing.assert_array_equal(m.armature, ARM)
    assert m.joint_friction and m.coulomb_smoothing == EPS
    # the original is immutable
    assert not panda.joint_friction and panda.coulomb_smoothing == 0.0
    np.testing.assert_array_equal(panda.armature, np.zeros(9))
    np.testing.assert_array_equal(panda.friction, np.zeros(9))
    # a scalar sets every joint
    np.testing.assert_array_equal(panda.copy_with(armature=0.1).armature, np.full(9, 0.1))
    np.testing.assert_array_equal(panda.copy_with(damping=2).damping, np.full(9, 2.0))


@pytest.mark.parametrize(
    "kwargs, fragment",
    [
        (dict(damping=-1.0), "damping"),
        (dict(friction=np.full(9, -0.1)), "friction"),
        (dict(armature=np.full(9, np.nan)), "armature"),
        (dict(armature=np.ones(3)), "armature"),
        (dict(coulomb_smoothing=-0.1), "coulomb_smoothing"),
        (dict(coulomb_smoothing=np.inf), "coulomb_smoothing"),
    ],
)
def test_copy_with_bad_values(panda, kwargs, fragment):
    with pytest.raises(ValueError, match=fragment):
        panda.copy_with(**kwargs)


# ----------------------------------------------------------------------------- RNEA


@pytest.mark.parametrize("eps", [0.0, EPS], ids=["sign", "tanh"])
def test_rnea_adds_viscous_and_coulomb(panda, eps, rng):
    mf = panda.copy_with(damping=B, friction=C, joint_friction=True, coulomb_smoothing=eps)
    for q, v, a in states(panda, rng):
        expected = pyoptc.rnea(panda, q, v, a) + B * v + C * coulomb(v, eps)
        assert_close(pyoptc.rnea(mf, q, v, a), expected, 1e-13, "rnea with friction")
    # batched evaluation agrees
    Q, V, A = (np.array(x) for x in zip(*states(panda, rng)))
    expected = pyoptc.rnea(panda, Q, V, A) + B * V + C * coulomb(V, eps)
    assert_close(pyoptc.rnea(mf, Q, V, A), expected, 1e-13, "batched rnea with friction")


def test_sign_at_zero_velocity_is_zero(panda, rng):
    mf = panda.copy_with(friction=C, joint_friction=True)
    q = pyoptc.random_configuration(panda, rng)
    a = rng.normal(size=9)
    zero = np.zeros(9)
    assert_close(pyoptc.rnea(mf, q, zero, a), pyoptc.rnea(panda, q, zero, a), 1e-14, "sign(0) = 0")
    # gravity has v = 0: no friction in it
    assert_close(pyoptc.gravity(mf, q), pyoptc.gravity(panda, q), 1e-14, "gravity with friction on")


def test_tanh_variant_is_smooth_and_tends_to_sign(panda, rng):
    q = pyoptc.random_configuration(panda, rng)
    v = np.array([1e-4, -1e-4, 0.0, 1.0, -1.0, 0.5, -0.5, 2.0, -2.0])
    a = np.zeros(9)
    base = pyoptc.rnea(panda, q, v, a)
    for eps in (1e-1, 1e-2, 1e-3):
        m = panda.copy_with(damping=0.0, friction=C, joint_friction=True, coulomb_smoothing=eps)
        np.testing.assert_allclose(pyoptc.rnea(m, q, v, a) - base, C * np.tanh(v / eps), rtol=0, atol=1e-13)
    # eps -> 0 (far from v = 0) approaches the exact sign
    m = panda.copy_with(damping=0.0, friction=C, joint_friction=True, coulomb_smoothing=1e-6)
    exact = panda.copy_with(damping=0.0, friction=C, joint_friction=True)
    far = np.abs(v) > 0.1
    np.testing.assert_allclose(pyoptc.rnea(m, q, v, a)[far], pyoptc.rnea(exact, q, v, a)[far], rtol=0, atol=1e-12)


def test_rnea_armature_adds_rotor_inertia_times_acceleration(panda, rng):
    ma = panda.copy_with(armature=ARM)
    for q, v, a in states(panda, rng):
        assert_close(pyoptc.rnea(ma, q, v, a), pyoptc.rnea(panda, q, v, a) + ARM * a, 1e-13, "rnea with armature")


def test_switched_off(panda, rng):
    """joint_friction=False ignores damping / friction; armature=0 is the rigid-body model."""
    on = panda.copy_with(damping=B, friction=C, armature=ARM, joint_friction=True)
    off = on.copy_with(joint_friction=False, armature=0.0)
    plain_urdf = pyoptc.Model.from_urdf(PANDA)  # URDF damping 0.003 / 0.3 present but not applied
    for q, v, a in states(panda, rng, 3):
        ref = pyoptc.rnea(panda, q, v, a)
        assert_close(pyoptc.rnea(off, q, v, a), ref, 1e-15, "rnea switched off")
        assert_close(pyoptc.rnea(plain_urdf, q, v, a), ref, 1e-15, "rnea, URDF damping not applied by default")
        assert_close(pyoptc.aba(off, q, v, ref), pyoptc.aba(panda, q, v, ref), 1e-15, "aba switched off")
        assert not np.allclose(pyoptc.rnea(on, q, v, a), ref)
    assert_close(pyoptc.crba(off, q), pyoptc.crba(panda, q), 1e-15, "crba switched off")
    assert pyoptc.kinetic_energy(off, q, v) == pytest.approx(pyoptc.kinetic_energy(panda, q, v), rel=1e-15)


# ----------------------------------------------------------------------------- ABA, CRBA, energy


@pytest.mark.parametrize("eps", [0.0, EPS], ids=["sign", "tanh"])
def test_aba_inverts_rnea_with_friction_and_armature(panda, eps, rng):
    m = panda.copy_with(damping=B, friction=C, armature=ARM, joint_friction=True, coulomb_smoothing=eps)
    for q, v, a in states(panda, rng):
        tau = pyoptc.rnea(m, q, v, a)
        assert_close(pyoptc.aba(m, q, v, tau), a, 1e-10, "aba(rnea(a)) with friction + armature")
        # aba = M^-1 (tau - h) with M including armature and h = rnea(q, v, 0) including friction
        M, h = pyoptc.crba(m, q), pyoptc.nonlinear_effects(m, q, v)
        assert_close(h, pyoptc.rnea(m, q, v, np.zeros(9)), 1e-14, "h = rnea(q, v, 0)")
        assert_close(h, pyoptc.nonlinear_effects(panda, q, v) + B * v + C * coulomb(v, eps), 1e-13, "h + F(v)")
        assert_close(pyoptc.aba(m, q, v, tau), np.linalg.solve(M, tau - h), 1e-9, "aba = M^-1 (tau - h)")
        assert_close(M @ a + h, tau, 1e-12, "M a + h = rnea")


def test_crba_has_armature_on_the_diagonal(panda, rng):
    ma = panda.copy_with(armature=ARM, damping=B, friction=C, joint_friction=True)  # friction: no effect on M
    for q, _, _ in states(panda, rng, 3):
        assert_close(pyoptc.crba(ma, q) - pyoptc.crba(panda, q), np.diag(ARM), 1e-14, "crba armature")
    Q = np.array([s[0] for s in states(panda, rng, 4)])
    assert_close(pyoptc.crba(ma, Q) - pyoptc.crba(panda, Q), np.broadcast_to(np.diag(ARM), (4, 9, 9)), 1e-14, "batched")


def test_kinetic_energy_includes_rotors(panda, rng):
    ma = panda.copy_with(armature=ARM)
    for q, v, _ in states(panda, rng, 3):
        T = pyoptc.kinetic_energy(ma, q, v)
        assert T == pytest.approx(pyoptc.kinetic_energy(panda, q, v) + 0.5 * ARM @ (v * v), rel=1e-13)
        assert T == pytest.approx(0.5 * v @ pyoptc.crba(ma, q) @ v, rel=1e-13)
        assert pyoptc.potential_energy(ma, q) == pytest.approx(pyoptc.potential_energy(panda, q), rel=1e-15)


def test_armature_matches_pinocchio(panda, rng):
    """Pinocchio's model.armature enters its rnea / aba / crba the same way (independent oracle)."""
    pm = pin.buildModelFromUrdf(PANDA)
    assert [pm.names[i] for i in range(1, pm.njoints)] == panda.joint_names  # same order, nq = nv
    pm.armature = ARM
    pd = pm.createData()
    ma = panda.copy_with(armature=ARM)
    for q, v, a in states(panda, rng, 3):
        assert_close(pyoptc.rnea(ma, q, v, a), pin.rnea(pm, pd, q, v, a), 1e-11, "rnea vs pin")
        assert_close(pyoptc.aba(ma, q, v, a), pin.aba(pm, pd, q, v, a), 1e-11, "aba vs pin")
        M = pin.crba(pm, pd, q)
        assert_close(pyoptc.crba(ma, q), np.triu(M) + np.triu(M, 1).T, 1e-12, "crba vs pin")


def test_floating_base_motors_only_on_joints(solo, rng):
    """copy_with on a floating base: the free-flyer's 6 coordinates get no armature or friction."""
    nv, mask = solo.nv, joint_mask(solo)
    b, c, arm = np.full(nv, 0.3), np.full(nv, 0.2), np.full(nv, 0.01)
    m = solo.copy_with(damping=b, friction=c, armature=arm, joint_friction=True)
    np.testing.assert_array_equal(m.armature, arm * mask)
    np.testing.assert_array_equal(m.damping, b * mask)
    np.testing.assert_array_equal(m.friction, c * mask)
    for q, v, a in states(solo, rng, 3):
        expected = pyoptc.rnea(solo, q, v, a) + mask * (b * v + c * np.sign(v) + arm * a)
        assert_close(pyoptc.rnea(m, q, v, a), expected, 1e-12, "floating-base rnea with friction")
        assert_close(pyoptc.aba(m, q, v, pyoptc.rnea(m, q, v, a)), a, 1e-9, "floating-base aba(rnea)")
        assert_close(pyoptc.crba(m, q) - pyoptc.crba(solo, q), np.diag(arm * mask), 1e-14, "floating crba")
        T = pyoptc.kinetic_energy(m, q, v)
        assert T == pytest.approx(0.5 * v @ pyoptc.crba(m, q) @ v, rel=1e-12)


# ----------------------------------------------------------------------------- CasADi mirror


@pytest.fixture(scope="module", params=[0.0, EPS], ids=["sign", "tanh"])
def panda_friction(request, panda):
    m = panda.copy_with(damping=B, friction=C, armature=ARM, joint_friction=True, coulomb_smoothing=request.param)
    return m, ps.functions(m)


def test_symbolic_mirror_agrees_with_cpp(panda_friction, rng):
    m, fns = panda_friction
    assert fns.model.joint_friction and fns.model.coulomb_smoothing == m.coulomb_smoothing
    for q, v, a in states(m, rng, 4):
        tau = pyoptc.rnea(m, q, v, a)
        assert_close(flat(fns.rnea(q, v, a)), tau, 1e-9, "symbolic rnea")
        assert_close(flat(fns.aba(q, v, tau)), pyoptc.aba(m, q, v, tau), 1e-9, "symbolic aba")
        assert_close(fns.crba(q).full(), pyoptc.crba(m, q), 1e-9, "symbolic crba")
        assert_close(flat(fns.nonlinear_effects(q, v)), pyoptc.nonlinear_effects(m, q, v), 1e-9, "symbolic h")
        assert_close(flat(fns.gravity(q)), pyoptc.gravity(m, q), 1e-9, "symbolic g")
        assert float(fns.kinetic_energy(q, v)) == pytest.approx(pyoptc.kinetic_energy(m, q, v), rel=1e-9)
        # AD of the Lagrangian (with armature in T) plus friction equals rnea
        assert_close(flat(fns.euler_lagrange(q, v, a)), tau, 1e-9, "euler_lagrange with friction")
        # the plain functions, numpy in -> numpy out
        assert_close(ps.rnea(m, q, v, a), tau, 1e-9, "ps.rnea")
        assert_close(ps.aba(m, q, v, tau), a, 1e-9, "ps.aba")
        assert_close(ps.crba(m, q), pyoptc.crba(m, q), 1e-9, "ps.crba")


def test_symbolic_mirror_on_sx_and_mx(panda_friction, rng):
    import casadi as cs

    m, fns = panda_friction
    q, v, a = states(m, rng, 1)[0]
    v[:3] = [0.5, -0.02, 0.01]
    for sym in (cs.SX, cs.MX):
        Q, V, A = sym.sym("q", 9), sym.sym("v", 9), sym.sym("a", 9)
        f = cs.Function("f", [Q, V, A], [ps.rnea(m, Q, V, A), ps.aba(m, Q, V, A)])
        tau, acc = (flat(x) for x in f(q, v, a))
        assert_close(tau, pyoptc.rnea(m, q, v, a), 1e-9, f"{sym.__name__} rnea")
        assert_close(acc, pyoptc.aba(m, q, v, a), 1e-9, f"{sym.__name__} aba")
    # smooth variant: d tau / d v = (rigid-body part) + diag(b + c / eps (1 - tanh(v / eps)^2))
    if m.coulomb_smoothing > 0:
        eps = m.coulomb_smoothing
        plain = m.copy_with(joint_friction=False, armature=0.0)
        J = dtau_dv(m, q, v, a) - dtau_dv(plain, q, v, a)
        assert_close(J, np.diag(B + C / eps * (1 - np.tanh(v / eps) ** 2)), 1e-9, "d tau / d v")


def dtau_dv(model, q, v, a):
    import casadi as cs

    V = cs.SX.sym("v", model.nv)
    return cs.Function("J", [V], [cs.jacobian(ps.rnea(model, q, V, a), V)])(v).full()


def test_symbolic_mirror_floating_base(solo, rng):
    nv = solo.nv
    m = solo.copy_with(damping=np.full(nv, 0.3), friction=np.full(nv, 0.2), armature=np.full(nv, 0.01),
                       joint_friction=True, coulomb_smoothing=0.02)
    fns = ps.functions(m)
    for q, v, a in states(m, rng, 3):
        tau = pyoptc.rnea(m, q, v, a)
        assert_close(flat(fns.rnea(q, v, a)), tau, 1e-9, "floating symbolic rnea")
        assert_close(flat(fns.aba(q, v, tau)), pyoptc.aba(m, q, v, tau), 1e-9, "floating symbolic aba")
        assert_close(fns.crba(q).full(), pyoptc.crba(m, q), 1e-9, "floating symbolic crba")
        assert float(fns.kinetic_energy(q, v)) == pytest.approx(pyoptc.kinetic_energy(m, q, v), rel=1e-9)


def test_crosscheck_passes_with_friction_and_armature(panda):
    m = panda.copy_with(damping=B, friction=C, armature=ARM, joint_friction=True, coulomb_smoothing=EPS)
    report = pyoptc.crosscheck(m, samples=3, seed=1, tol=1e-9)
    assert report.passed, str(report)
