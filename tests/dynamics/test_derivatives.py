"""Analytical derivatives of rnea and aba (pyoptc.rnea_derivatives, pyoptc.aba_derivatives).

Oracles: Pinocchio's computeRNEADerivatives / computeABADerivatives on example-robot-data URDFs
(fixed and floating base, armature included), central finite differences of pyoptc.rnea / aba
with q perturbed on the manifold (the only oracle for friction, which Pinocchio's rnea lacks),
the CasADi mirror's AD, and identities (da_dtau M = 1, da_dx = -M^-1 dtau_dx).
"""

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
from oracles import assert_close, robot_pair
from robots import ROBOTS_DIR

RTOL = 1e-9
PIN_ROBOTS = ["ur5", "panda", "solo12", "talos", "kinova", "baxter"]
PANDA = str(ROBOTS_DIR / "panda_description/urdf/panda.urdf")
SOLO = str(ROBOTS_DIR / "solo_description/robots/solo12.urdf")


def states(model, rng, n=3):
    return [(pyoptc.random_configuration(model, rng), rng.normal(size=model.nv), rng.normal(size=model.nv))
            for _ in range(n)]


def pin_matrix(pair, X):
    return pair.v_from_pin(np.asarray(X), axes=(0, 1))


# --------------------------------------------------------------------------- Pinocchio


@pytest.mark.parametrize("name", PIN_ROBOTS)
def test_rnea_derivatives_vs_pinocchio(name, rng):
    pair = robot_pair(name)
    for q, v, a in states(pair.model, rng):
        qp, vp, ap = pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a)
        dq, dv, _ = pin.computeRNEADerivatives(pair.pin, pair.data, qp, vp, ap)
        got_q, got_v = pyoptc.rnea_derivatives(pair.model, q, v, a)
        assert_close(got_q, pin_matrix(pair, dq), RTOL, f"{name} dtau_dq")
        assert_close(got_v, pin_matrix(pair, dv), RTOL, f"{name} dtau_dv")


@pytest.mark.parametrize("name", PIN_ROBOTS)
def test_aba_derivatives_vs_pinocchio(name, rng):
    pair = robot_pair(name)
    for q, v, tau in states(pair.model, rng):
        qp, vp, tp = pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(tau)
        dq, dv, dtau = pin.computeABADerivatives(pair.pin, pair.data, qp, vp, tp)
        got = pyoptc.aba_derivatives(pair.model, q, v, tau)
        for x, expected, what in zip(got, (dq, dv, dtau), ("da_dq", "da_dv", "da_dtau")):
            assert_close(x, pin_matrix(pair, expected), RTOL, f"{name} {what}")


@pytest.mark.parametrize("name", ["panda", "talos"])
def test_derivatives_external_forces_vs_pinocchio(name, rng):
    pair = robot_pair(name)
    links = pair.link_names()
    for q, v, a in states(pair.model, rng, 2):
        wrenches = {str(k): rng.normal(size=6) for k in rng.choice(links, size=3, replace=False)}
        fext = pair.fext_to_pin(wrenches)
        qp, vp, ap = pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a)
        dq, dv, _ = pin.computeRNEADerivatives(pair.pin, pair.data, qp, vp, ap, fext)
        got_q, got_v = pyoptc.rnea_derivatives(pair.model, q, v, a, fext=wrenches)
        assert_close(got_q, pin_matrix(pair, dq), RTOL, f"{name} dtau_dq fext")
        assert_close(got_v, pin_matrix(pair, dv), RTOL, f"{name} dtau_dv fext")
        dq, dv, dtau = pin.computeABADerivatives(pair.pin, pair.data, qp, vp, ap, fext)
        got = pyoptc.aba_derivatives(pair.model, q, v, a, fext=wrenches)
        for x, expected, what in zip(got, (dq, dv, dtau), ("da_dq", "da_dv", "da_dtau")):
            assert_close(x, pin_matrix(pair, expected), RTOL, f"{name} {what} fext")


def test_armature_vs_pinocchio(rng):
    pair = robot_pair("panda")
    armature = np.linspace(0.05, 0.45, pair.model.nv)
    model = pair.model.copy_with(armature=armature)
    pm = pair.pin.copy()
    pm.armature = pair.v_to_pin(armature)
    pdata = pm.createData()
    for q, v, tau in states(model, rng, 2):
        dq, dv, dtau = pin.computeABADerivatives(pm, pdata, pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(tau))
        got = pyoptc.aba_derivatives(model, q, v, tau)
        for x, expected, what in zip(got, (dq, dv, dtau), ("da_dq", "da_dv", "da_dtau")):
            assert_close(x, pin_matrix(pair, expected), RTOL, f"panda armature {what}")


# --------------------------------------------------------------------------- finite differences


def quaternion_product(a, b):
    """[x y z w] quaternions."""
    av, aw, bv, bw = a[:3], a[3], b[:3], b[3]
    return np.append(aw * bv + bw * av + np.cross(av, bv), aw * bw - av @ bv)


def rotation(quat):
    x, y, z, w = quat / np.linalg.norm(quat)
    return pin.Quaternion(w, x, y, z).matrix()


def tangent_line(model, q, dq):
    """q + T(q) dq: the straight line through q whose derivative is that of q (+) dq at 0 (a
    free-flyer base moves by R dq_linear and 1/2 Q (x) (dq_angular, 0)); symmetric about q,
    so central differences along it are second order."""
    out = np.array(q, dtype=float)
    body_types, idx_q, idx_v = model.body_joint_types, model.body_idx_q, model.body_idx_v
    for kind, iq, iv in zip(body_types, idx_q, idx_v):
        if kind == "free_flyer":
            out[iq : iq + 3] += rotation(q[iq + 3 : iq + 7]) @ dq[iv : iv + 3]
            out[iq + 3 : iq + 7] += 0.5 * quaternion_product(q[iq + 3 : iq + 7], np.append(dq[iv + 3 : iv + 6], 0.0))
        else:
            out[iq] += dq[iv]
    return out


def central_differences(f, model, q, v, x, h=1e-6):
    """(df/dq (tangent), df/dv, df/dx) of f(q, v, x) (nv,) by central differences."""
    nv = model.nv
    E = np.eye(nv)
    dq = np.column_stack([(f(tangent_line(model, q, h * e), v, x) - f(tangent_line(model, q, -h * e), v, x)) / (2 * h)
                          for e in E])
    dv = np.column_stack([(f(q, v + h * e, x) - f(q, v - h * e, x)) / (2 * h) for e in E])
    dx = np.column_stack([(f(q, v, x + h * e) - f(q, v, x - h * e)) / (2 * h) for e in E])
    return dq, dv, dx


FD_RTOL = 1e-6  # central differences, h = 1e-6: truncation ~h^2 |f'''|, round-off ~1e-16 |f| / h


@pytest.fixture(scope="module")
def friction_models():
    panda = pyoptc.Model.from_urdf(PANDA)
    solo = pyoptc.Model.from_urdf(SOLO, floating_base=True)
    n, s = panda.nv, solo.nv
    return {
        "panda viscous+coulomb": panda.copy_with(damping=np.linspace(0.2, 2, n), friction=np.linspace(0.1, 1, n),
                                                 armature=np.linspace(0.05, 0.45, n), joint_friction=True),
        "panda smooth coulomb": panda.copy_with(damping=np.linspace(0.2, 2, n), friction=np.linspace(0.1, 1, n),
                                                armature=0.1, joint_friction=True, coulomb_smoothing=0.5),
        "solo12 floating, friction": solo.copy_with(damping=0.3, friction=0.2, armature=0.01, joint_friction=True,
                                                    coulomb_smoothing=0.8),
    }


@pytest.mark.parametrize("which", ["panda viscous+coulomb", "panda smooth coulomb", "solo12 floating, friction"])
def test_against_finite_differences(friction_models, which, rng):
    model = friction_models[which]
    for q, v, a in states(model, rng, 2):
        v = np.where(np.abs(v) < 0.05, 0.5, v)  # away from the Coulomb step at v = 0
        fq, fv, fa = central_differences(lambda q, v, a: pyoptc.rnea(model, q, v, a), model, q, v, a)
        dq, dv = pyoptc.rnea_derivatives(model, q, v, a)
        assert_close(dq, fq, FD_RTOL, f"{which} dtau_dq")
        assert_close(dv, fv, FD_RTOL, f"{which} dtau_dv")
        assert_close(pyoptc.crba(model, q), fa, FD_RTOL, f"{which} dtau_da = M")
        tau = a
        fq, fv, ft = central_differences(lambda q, v, t: pyoptc.aba(model, q, v, t), model, q, v, tau)
        for x, expected, what in zip(pyoptc.aba_derivatives(model, q, v, tau), (fq, fv, ft),
                                     ("da_dq", "da_dv", "da_dtau")):
            assert_close(x, expected, FD_RTOL, f"{which} {what}")


def test_coulomb_step_counts_zero(friction_models, rng):
    """With the exact sign law, d/dv of c sign(v) is 0 (also at v = 0): only the viscous b remains."""
    model = friction_models["panda viscous+coulomb"]
    plain = model.copy_with(joint_friction=False)
    q, v, a = states(model, rng, 1)[0]
    v[:3] = 0.0
    _, dv = pyoptc.rnea_derivatives(model, q, v, a)
    _, dv0 = pyoptc.rnea_derivatives(plain, q, v, a)
    assert_close(dv - dv0, np.diag(model.damping), 1e-12, "friction part of dtau_dv")


# --------------------------------------------------------------------------- identities, batches


@pytest.mark.parametrize("name", ["panda", "talos"])
def test_aba_derivatives_identities(name, rng):
    """da_dtau = M^-1 and da_dx = -M^-1 dtau_dx at a = aba(q, v, tau)."""
    model = robot_pair(name).model
    q, v, tau = states(model, rng, 1)[0]
    a = pyoptc.aba(model, q, v, tau)
    M = pyoptc.crba(model, q)
    dq, dv = pyoptc.rnea_derivatives(model, q, v, a)
    da_dq, da_dv, da_dtau = pyoptc.aba_derivatives(model, q, v, tau)
    assert_close(da_dtau @ M, np.eye(model.nv), 1e-9, f"{name} M^-1 M")
    assert_close(M @ da_dq, -dq, 1e-9, f"{name} M da_dq")
    assert_close(M @ da_dv, -dv, 1e-9, f"{name} M da_dv")


def test_batched_equals_per_state(rng):
    model = robot_pair("solo12").model
    S = states(model, rng, 4)
    Q, V, A = (np.array(x) for x in zip(*S))
    bq, bv = pyoptc.rnea_derivatives(model, Q, V, A)
    aq, av, at = pyoptc.aba_derivatives(model, Q, V, A)
    assert bq.shape == bv.shape == aq.shape == (4, model.nv, model.nv)
    for i, (q, v, a) in enumerate(S):
        for x, y in zip((bq[i], bv[i]), pyoptc.rnea_derivatives(model, q, v, a)):
            np.testing.assert_array_equal(x, y)
        for x, y in zip((aq[i], av[i], at[i]), pyoptc.aba_derivatives(model, q, v, a)):
            np.testing.assert_array_equal(x, y)
    # a 1-D argument repeats along the batch
    bq1, _ = pyoptc.rnea_derivatives(model, Q, V[0], A[0])
    np.testing.assert_array_equal(bq1[2], pyoptc.rnea_derivatives(model, Q[2], V[0], A[0])[0])


def test_outputs_are_fresh_c_arrays(rng):
    model = robot_pair("ur5").model
    q, v, a = states(model, rng, 1)[0]
    dq, dv = pyoptc.rnea_derivatives(model, q, v, a)
    assert dq.flags.c_contiguous and dv.flags.c_contiguous and dq.dtype == np.float64
    assert not np.shares_memory(dq, dv)


def test_bad_input():
    model = robot_pair("ur5").model
    nv = model.nv
    z = np.zeros(nv)
    with pytest.raises(ValueError, match="q"):
        pyoptc.rnea_derivatives(model, np.zeros(nv + 1), z, z)
    with pytest.raises(ValueError, match="tau"):
        pyoptc.aba_derivatives(model, z, z, np.zeros(2))
    with pytest.raises(ValueError):
        pyoptc.rnea_derivatives(model, np.zeros((3, nv)), np.zeros((2, nv)), z)  # batch sizes differ
    with pytest.raises(ValueError):
        pyoptc.aba_derivatives(model, np.full(nv, np.nan), z, z)
    with pytest.raises(ValueError, match="nope"):
        pyoptc.rnea_derivatives(model, z, z, z, fext={"nope": np.zeros(6)})
    with pytest.raises(ValueError, match="fext"):
        pyoptc.aba_derivatives(model, z, z, z, fext=[1, 2])
    floating = robot_pair("solo12").model
    with pytest.raises(ValueError, match="quaternion"):
        pyoptc.aba_derivatives(floating, np.zeros(floating.nq), np.zeros(floating.nv), np.zeros(floating.nv))


def test_singular_mass_matrix_refused():
    """A massless floating root whose one child spins about its own axis: M(q) is singular."""
    b = pyoptc.ModelBuilder("root", mass=0.0, inertia=np.zeros((3, 3)))
    b.add_link("arm", parent="root", joint="revolute", axis=[0, 0, 1], xyz=[0.2, 0, 0], mass=2.0,
               com=[0.3, 0.1, 0], inertia=np.diag([0.01, 0.02, 0.03]))
    model = b.build(floating_base=True)
    q = np.r_[0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 1.0, 0.4]
    with pytest.raises(ValueError, match="singular mass matrix"):
        pyoptc.aba_derivatives(model, q, np.zeros(model.nv), np.ones(model.nv))


# --------------------------------------------------------------------------- CasADi mirror (AD)


@pytest.mark.parametrize("name", ["panda", "solo12"])
def test_casadi_ad_matches(name, rng):
    """fns.rnea_derivatives / aba_derivatives: casadi.jacobian of the symbolic rnea / aba, d/dq
    through the tangent map; a non-unit base quaternion (normalized by both sides) included."""
    import pyoptc.symbolic as ps

    model = robot_pair(name).model
    fns = ps.functions(model)
    assert fns.rnea_derivatives.name() == "rnea_derivatives"
    assert fns.aba_derivatives.name_out() == ["da_dq", "da_dv", "da_dtau"]
    for q, v, a in states(model, rng, 2):
        if model.floating_base:
            q[3:7] *= 1.7
        for got, expected, what in zip(fns.rnea_derivatives(q, v, a), pyoptc.rnea_derivatives(model, q, v, a),
                                       ("dtau_dq", "dtau_dv")):
            assert_close(np.array(got), expected, RTOL, f"{name} casadi {what}")
        for got, expected, what in zip(fns.aba_derivatives(q, v, a), pyoptc.aba_derivatives(model, q, v, a),
                                       ("da_dq", "da_dv", "da_dtau")):
            assert_close(np.array(got), expected, RTOL, f"{name} casadi {what}")
