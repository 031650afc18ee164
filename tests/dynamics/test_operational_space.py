"""Operational-space dynamics F = Mx xdd + Vx + Gx.

Oracles: forward dynamics (apply tau = J^T F in aba, measure the frame's classical acceleration
with Pinocchio), Pinocchio's frame Jacobian and classical acceleration, Craig's two-link arm
(eq. 6.58 and its Jacobian, written out here) with Craig's Mx = J^-T M J^-1 etc.
"""

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
from oracles import assert_close, robot_pair
from craig import G, L1, L2, M1, M2, craig_model_with_tip

RTOL = 1e-9
LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
CASES = [("ur5", "tool0", "full"), ("panda", "panda_hand", "full"), ("panda", "panda_link7", "position"),
         ("kinova", "j2s6s200_end_effector", "full")]


def pin_classical_acceleration(pair, frame, q, v, a, reference=LWA):
    pm, pd = pair.pin, pair.data
    pin.forwardKinematics(pm, pd, pair.q_to_pin(q), pair.v_to_pin(v), pair.v_to_pin(a))
    pin.updateFramePlacements(pm, pd)
    return pin.getFrameClassicalAcceleration(pm, pd, pair.frame_id(frame), reference).vector


@pytest.mark.parametrize("name,frame,part", CASES)
def test_force_gives_acceleration(name, frame, part, rng):
    """tau = J^T F in aba produces the classical acceleration xdd with F = Mx xdd + Vx + Gx."""
    pair = robot_pair(name)
    rows = slice(0, 6) if part == "full" else slice(0, 3)
    for _ in range(3):
        q, v, _a = pair.random_state(rng)
        os_ = pyoptc.operational_space(pair.model, q, v, frame, part=part)
        m = os_.Mx.shape[0]
        F = rng.normal(size=m) * 10
        a = pyoptc.aba(pair.model, q, v, os_.J.T @ F)
        xdd = pin_classical_acceleration(pair, frame, q, v, a)[rows]
        assert_close(os_.Mx @ xdd + os_.Vx + os_.Gx, F, RTOL, f"{name} F")
        assert_close(os_.Mx, os_.Mx.T, 1e-14, "Mx symmetric")


@pytest.mark.parametrize("name,frame,part", CASES)
def test_jacobian_and_jdot_v_against_pinocchio(name, frame, part, rng):
    pair = robot_pair(name)
    rows = slice(0, 6) if part == "full" else slice(0, 3)
    q, v, _a = pair.random_state(rng)
    os_ = pyoptc.operational_space(pair.model, q, v, frame, part=part)
    pin.computeJointJacobians(pair.pin, pair.data, pair.q_to_pin(q))
    pin.updateFramePlacements(pair.pin, pair.data)
    Jp = pin.getFrameJacobian(pair.pin, pair.data, pair.frame_id(frame), LWA)
    assert_close(os_.J, pair.v_from_pin(Jp, axes=(1,))[rows], RTOL, "J")
    zero = np.zeros(pair.model.nv)
    assert_close(os_.Jdot_v, pin_classical_acceleration(pair, frame, q, v, zero)[rows], RTOL, "Jdot v")


def test_local_reference(rng):
    pair = robot_pair("ur5")
    q, v, _a = pair.random_state(rng)
    os_ = pyoptc.operational_space(pair.model, q, v, "tool0", reference="local")
    F = rng.normal(size=6)
    a = pyoptc.aba(pair.model, q, v, os_.J.T @ F)
    xdd = pin_classical_acceleration(pair, "tool0", q, v, a, pin.ReferenceFrame.LOCAL)
    assert_close(os_.Mx @ xdd + os_.Vx + os_.Gx, F, RTOL, "local F")


def craig_planar(q, v):
    """Craig's two-link arm in frame 0, task x = (x, y) of the tip: M, V, G of eq. 6.58, J, Jdot."""
    (t1, t2), (d1, d2) = q, v
    s1, c1, s2, c2 = np.sin(t1), np.cos(t1), np.sin(t2), np.cos(t2)
    s12, c12 = np.sin(t1 + t2), np.cos(t1 + t2)
    m12 = M2 * L2**2 + M2 * L1 * L2 * c2
    M = np.array([[m12 + M2 * L1 * L2 * c2 + (M1 + M2) * L1**2, m12], [m12, M2 * L2**2]])
    V = np.array([-M2 * L1 * L2 * s2 * d2**2 - 2 * M2 * L1 * L2 * s2 * d1 * d2, M2 * L1 * L2 * s2 * d1**2])
    Gv = np.array([M2 * L2 * G * c12 + (M1 + M2) * L1 * G * c1, M2 * L2 * G * c12])
    J = np.array([[-L1 * s1 - L2 * s12, -L2 * s12], [L1 * c1 + L2 * c12, L2 * c12]])
    Jdot = np.array([[-L1 * c1 * d1 - L2 * c12 * (d1 + d2), -L2 * c12 * (d1 + d2)],
                     [-L1 * s1 * d1 - L2 * s12 * (d1 + d2), -L2 * s12 * (d1 + d2)]])
    return M, V, Gv, J, Jdot


def test_craig_two_link_closed_form():
    model = craig_model_with_tip()
    rng = np.random.default_rng(3)
    for _ in range(6):
        q = np.array([rng.uniform(-np.pi, np.pi), rng.choice([-1, 1]) * rng.uniform(0.3, 2.8)])
        v = rng.normal(size=2) * 2
        M, V, Gv, J, Jdot = craig_planar(q, v)
        Jinv_T = np.linalg.inv(J).T
        Mx = Jinv_T @ M @ np.linalg.inv(J)                            # Craig: J^-T M J^-1
        Vx = Jinv_T @ (V - M @ np.linalg.solve(J, Jdot @ v))          # J^-T (V - M J^-1 Jdot qd)
        Gx = Jinv_T @ Gv                                              # J^-T G
        os_ = pyoptc.operational_space(model, q, v, "tip", part=[0, 1])
        assert_close(os_.J, J, 1e-12, "J")
        assert_close(os_.Jdot_v, Jdot @ v, 1e-12, "Jdot v")
        assert_close(os_.Mx, Mx, RTOL, "Mx")
        assert_close(os_.Vx, Vx, RTOL, "Vx")
        assert_close(os_.Gx, Gx, RTOL, "Gx")


def test_singular_configuration():
    model = craig_model_with_tip()
    q, v = np.array([0.3, 0.0]), np.array([0.1, 0.2])  # arm stretched: J has rank 1
    with pytest.raises(ValueError, match=r"'tip'.*condition number"):
        pyoptc.operational_space(model, q, v, "tip", part=[0, 1])
    with pytest.raises(ValueError, match="damping"):
        pyoptc.operational_space(model, q, v, "tip")  # 6 task rows, 2 joints
    lam = 0.05
    os_ = pyoptc.operational_space(model, q, v, "tip", part=[0, 1], damping=lam)
    M, _V, _G, J, _Jd = craig_planar(q, v)
    expected = np.linalg.inv(J @ np.linalg.solve(M, J.T) + lam**2 * np.eye(2))
    assert_close(os_.Mx, expected, RTOL, "damped Mx")
    assert np.isinf(os_.condition) or os_.condition > 1e12


def test_bad_arguments():
    model = craig_model_with_tip()
    q, v = np.array([0.3, 1.0]), np.zeros(2)
    with pytest.raises(ValueError, match="nope"):
        pyoptc.operational_space(model, q, v, "nope")
    with pytest.raises(ValueError, match="reference"):
        pyoptc.operational_space(model, q, v, "tip", reference="world")
    with pytest.raises(ValueError, match="part"):
        pyoptc.operational_space(model, q, v, "tip", part="orientation")
    with pytest.raises(ValueError, match="row 7"):
        pyoptc.operational_space(model, q, v, "tip", part=[0, 7])
    with pytest.raises(ValueError, match="damping"):
        pyoptc.operational_space(model, q, v, "tip", part=[0, 1], damping=-1.0)
