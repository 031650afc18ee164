"""Spherical (ball) joints: q the unit quaternion [qx, qy, qz, qw] of the child in its joint frame, v its
angular velocity in the child frame. The oracle is Pinocchio's JointModelSpherical in the same model
built by code (rnea, aba, crba, their derivatives, frames, integrate / difference, the centroidal
momentum); MuJoCo's ball joints are compared in tests/model/test_mjcf.py.
"""

import pickle

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
from ball_joints import models
from oracles import assert_close, ominus, oplus, pair_of

RTOL = 1e-10


@pytest.fixture(params=[False, True], ids=["fixed", "floating"])
def pair(request):
    model, pm = models(request.param)
    return pair_of(model, pm, "spherical")


def test_structure(pair):
    m = pair.model
    assert m.nq == pair.pin.nq and m.nv == pair.pin.nv
    base = 7 if m.floating_base else 0
    assert m.quaternion_indices == ([3] if m.floating_base else []) + [base, base + 5, base + 9]
    assert m.body_joint_types.count("spherical") == 3
    assert m.joint_names == ["thigh_joint", "shin_joint", "foot_joint", "arm_joint", "hand_joint"]


def test_dynamics_against_pinocchio(pair, rng):
    m, pm, pd = pair.model, pair.pin, pair.data
    for _ in range(4):
        q, v, a = pair.random_state(rng)
        qp, vp, ap = pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a)
        tau = pin.rnea(pm, pd, qp, vp, ap).copy()
        assert_close(pyoptc.rnea(m, q, v, a), pair.v_from_pin(tau), RTOL, "rnea")
        assert_close(pyoptc.aba(m, q, v, pair.v_from_pin(tau)), a, 1e-9, "aba")
        assert_close(pyoptc.aba(m, q, v, v), pair.v_from_pin(pin.aba(pm, pd, qp, vp, pair.v_to_pin(v))), RTOL, "aba")
        M = pin.crba(pm, pd, qp)
        assert_close(pyoptc.crba(m, q), pair.v_from_pin(np.triu(M) + np.triu(M, 1).T, axes=(0, 1)), RTOL, "crba")
        dq, dv, _ = pin.computeRNEADerivatives(pm, pd, qp, vp, ap)
        mq, mv = pyoptc.rnea_derivatives(m, q, v, a)
        assert_close(mq, pair.v_from_pin(dq, axes=(0, 1)), RTOL, "dtau/dq")
        assert_close(mv, pair.v_from_pin(dv, axes=(0, 1)), RTOL, "dtau/dv")
        dq, dv, dtau = pin.computeABADerivatives(pm, pd, qp, vp, ap)
        aq, av, at = pyoptc.aba_derivatives(m, q, v, a)
        assert_close(aq, pair.v_from_pin(dq, axes=(0, 1)), 1e-9, "da/dq")
        assert_close(av, pair.v_from_pin(dv, axes=(0, 1)), 1e-9, "da/dv")
        assert_close(at, pair.v_from_pin(dtau, axes=(0, 1)), 1e-9, "da/dtau")
        pin.forwardKinematics(pm, pd, qp, vp, ap)
        pin.updateFramePlacements(pm, pd)
        pin.computeJointJacobians(pm, pd, qp)
        for link in ("foot", "hand"):
            fid = pm.getFrameId(link)
            assert_close(pyoptc.frame_pose(m, q, link), pd.oMf[fid].homogeneous, 1e-12, f"{link} pose")
            J = pin.getFrameJacobian(pm, pd, fid, pin.LOCAL)
            assert_close(pyoptc.frame_jacobian(m, q, link, "local"), pair.v_from_pin(J, axes=(1,)), RTOL, "J")
            assert_close(pyoptc.frame_acceleration(m, q, v, a, link, "world"),
                         pin.getFrameAcceleration(pm, pd, fid, pin.WORLD).vector, RTOL, f"{link} acceleration")
        A = pin.ccrba(pm, pd, qp, vp)
        if m.floating_base:  # (no link fixed to the world: the same center of mass)
            assert_close(pyoptc.centroidal_momentum_matrix(m, q), pair.v_from_pin(A, axes=(1,)), RTOL, "A_G")


def test_the_configuration_manifold(pair, rng):
    m, pm = pair.model, pair.pin
    q, d, _ = pair.random_state(rng)
    q1 = pyoptc.integrate(m, q, d)
    assert_close(q1, oplus(m, q, d), 1e-14, "integrate = oplus")
    for k in m.quaternion_indices:
        assert abs(np.linalg.norm(q1[k: k + 4]) - 1.0) < 1e-15
    assert_close(pyoptc.difference(m, q, q1), d, 1e-12, "difference inverts integrate")
    q2 = pair.random_q(rng)
    assert_close(ominus(m, q2, q), pyoptc.difference(m, q, q2), 1e-12, "ominus")
    if not m.floating_base:  # (Pinocchio's free flyer couples position and rotation through SE(3)'s exp and log)
        assert_close(pyoptc.difference(m, q, q2),
                     pair.v_from_pin(pin.difference(pm, pair.q_to_pin(q), pair.q_to_pin(q2))), 1e-12,
                     "difference = Pinocchio's")
        assert_close(pair.q_to_pin(q1), pin.integrate(pm, pair.q_to_pin(q), pair.v_to_pin(d)), 1e-12,
                     "integrate = Pinocchio's")


def test_simulation_conserves_energy_and_the_twin_agrees(pair, rng):
    m = pair.model.copy_with(gravity=[0, 0, 0] if pair.model.floating_base else [0, 0, -9.81])
    q, v, _ = pair.random_state(rng)
    run = pyoptc.simulate(m, q, 0.5 * v, dt=5e-4, steps=400)
    drift = np.abs(run.energy - run.energy[0]).max() / abs(run.energy[0])
    assert drift < 1e-7, drift
    for k in m.quaternion_indices:
        assert np.allclose(np.linalg.norm(run.q[:, k: k + 4], axis=1), 1.0, atol=1e-15)
    report = pyoptc.crosscheck(pair.model, samples=2, seed=4)
    assert report.passed, str(report)
    assert report["euler_lagrange vs rnea"].skipped


def test_state_locking_and_control(pair, rng):
    m = pair.model
    q, v, a = pair.random_state(rng)
    for copy in (pickle.loads(pickle.dumps(m)), pyoptc.Model.from_state(m.to_state())):
        np.testing.assert_array_equal(pyoptc.rnea(copy, q, v, a), pyoptc.rnea(m, q, v, a))
    base = 7 if m.floating_base else 0
    quat = q[base: base + 4]
    locked = pyoptc.lock_joints(m, {"thigh_joint": quat})
    assert locked.nv == m.nv - 3 and "thigh_joint" not in locked.joint_names
    q_locked = np.delete(q, np.s_[base: base + 4])
    assert_close(pyoptc.frame_pose(locked, q_locked, "foot"), pyoptc.frame_pose(m, q, "foot"), 1e-12, "locked")
    with pytest.raises(ValueError, match="lock it at a quaternion"):
        pyoptc.lock_joints(m, {"thigh_joint": 0.3})
    if not m.floating_base:  # a PD controller's error on a ball joint is the rotation vector of Q^-1 Q_ref
        from pyoptc.control import PD
        q_ref = pair.random_q(rng)
        ctrl = PD(m, q_ref, np.zeros(m.nv), kp=2.0, kd=0.0)
        run = pyoptc.simulate(m.copy_with(gravity=[0, 0, 0]), q, np.zeros(m.nv), dt=1e-3, steps=1, controller=ctrl)
        assert_close(run.tau[0], 2.0 * pyoptc.difference(m, q, q_ref), 1e-12, "PD on the tangent error")


def test_builder_refuses_limits_on_a_ball_joint():
    b = pyoptc.ModelBuilder()
    with pytest.raises(ValueError, match="spherical joint has no position limits"):
        b.add_link("l", "base", joint="spherical", lower=-1, upper=1, mass=1.0, inertia=np.eye(3))
    b.add_link("l", "base", joint="ball", mass=1.0, inertia=np.eye(3) * 1e-2, effort=5.0, damping=0.1)
    m = b.build()
    np.testing.assert_array_equal(m.effort_limit, [5, 5, 5])
    np.testing.assert_array_equal(m.damping, [0.1, 0.1, 0.1])
    with pytest.raises(ValueError, match="ball joint's quaternion q\\[0:4\\]"):
        pyoptc.rnea(m, np.zeros(4), np.zeros(3), np.zeros(3))
