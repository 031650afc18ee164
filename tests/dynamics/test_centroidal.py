"""The center-of-mass Jacobian and the centroidal momentum against Pinocchio (jacobianCenterOfMass,
ccrba, dccrba, computeCentroidalMomentumTimeVariation) and identities (d com/dt = J_com v by finite
differences, h = A v, the linear rows of A = total mass x J_com, d h/dt = A a + dA/dt v by finite
differences).

pyoptc's center of mass counts every link, the ones fixed to the world included; Pinocchio's leaves
out the inertia it keeps on the universe (model.inertias[0]). On a fixed base the expected values are
Pinocchio's moved to pyoptc's center of mass, from Pinocchio's own numbers: c = (M c_pin + m0 c0) /
(M + m0), the angular rows about c = about c_pin - (c - c_pin) x linear rows.
"""

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
from oracles import assert_close, robot_pair

ROBOTS = ["ur5", "panda", "solo12", "talos"]
RTOL = 1e-10


def pinocchio_values(P, q, v, a):
    """Pinocchio's J_com, A_G, dA_G, dh_G/dt, moved to pyoptc's center of mass (see the module doc)."""
    pm, pd = P.pin, P.data
    qp, vp, ap = P.q_to_pin(q), P.v_to_pin(v), P.v_to_pin(a)
    A = P.v_from_pin(pin.ccrba(pm, pd, qp, vp), axes=(1,))
    c_pin, M = pd.com[0].copy(), pin.computeTotalMass(pm)
    dA = P.v_from_pin(pin.dccrba(pm, pd, qp, vp), axes=(1,))
    rate = pin.computeCentroidalMomentumTimeVariation(pm, pd, qp, vp, ap).vector.copy()
    J = P.v_from_pin(pin.jacobianCenterOfMass(pm, pd, qp), axes=(1,))
    m0, c0 = pm.inertias[0].mass, np.array(pm.inertias[0].lever)
    c = (M * c_pin + m0 * c0) / (M + m0)

    def moved(x):  # rows [linear; angular about c_pin] -> about c
        x = np.array(x, dtype=float)
        x[3:] -= np.cross(c - c_pin, x[:3], axis=0)
        return x

    return dict(J=J * M / (M + m0), A=moved(A), dA=moved(dA), rate=moved(rate), mass=M + m0)


@pytest.mark.parametrize("robot", ROBOTS)
def test_against_pinocchio(robot, rng):
    P = robot_pair(robot)
    m = P.model
    for _ in range(3):
        q, v, a = P.random_state(rng)
        ref = pinocchio_values(P, q, v, a)
        assert_close(m.total_mass, ref["mass"], 1e-12, "total mass")
        assert_close(pyoptc.com_jacobian(m, q), ref["J"], RTOL, f"{robot} com_jacobian")
        assert_close(pyoptc.centroidal_momentum_matrix(m, q), ref["A"], RTOL, f"{robot} A_G")
        assert_close(pyoptc.centroidal_momentum(m, q, v), ref["A"] @ v, RTOL, f"{robot} h_G")
        assert_close(pyoptc.centroidal_momentum_rate(m, q, v, a), ref["rate"], RTOL, f"{robot} dh_G/dt")
        assert_close(pyoptc.centroidal_momentum_rate(m, q, v), ref["dA"] @ v, RTOL, f"{robot} dA_G/dt v")


@pytest.mark.parametrize("robot", ["panda", "solo12"])
def test_identities(robot, rng):
    P = robot_pair(robot)
    m = P.model
    q, v, a = P.random_state(rng)
    A = pyoptc.centroidal_momentum_matrix(m, q)
    J = pyoptc.com_jacobian(m, q)
    assert_close(A[:3], m.total_mass * J, 1e-12, "linear momentum = mass x com velocity")
    h = 1e-6
    qp, qm = pyoptc.integrate(m, q, h * v), pyoptc.integrate(m, q, -h * v)
    fd = (pyoptc.center_of_mass(m, qp) - pyoptc.center_of_mass(m, qm)) / (2 * h)
    assert_close(fd, J @ v, 1e-7, "d com/dt")
    if not m.floating_base:  # (for a base moving on the group, q(t) = q (+) v t has a velocity != v off t = 0)
        traj = lambda t: (pyoptc.integrate(m, q, v * t + a * t * t / 2), v + a * t)  # noqa: E731
        fd = (pyoptc.centroidal_momentum(m, *traj(h)) - pyoptc.centroidal_momentum(m, *traj(-h))) / (2 * h)
        assert_close(fd, pyoptc.centroidal_momentum_rate(m, q, v, a), 1e-6, "d h_G/dt")


def test_free_body_momentum_is_conserved(rng):
    """A floating robot with no gravity and no joint torque: h_G is constant, so its rate at the
    forward-dynamics acceleration vanishes (Newton and Euler for the whole robot)."""
    m = robot_pair("solo12").model.copy_with(gravity=[0, 0, 0])
    q, v = pyoptc.random_configuration(m, rng), rng.normal(size=m.nv)
    a = pyoptc.aba(m, q, v, np.zeros(m.nv))
    rate = pyoptc.centroidal_momentum_rate(m, q, v, a)
    assert np.abs(rate).max() < 1e-10 * max(1.0, np.abs(pyoptc.centroidal_momentum_rate(m, q, v)).max())


def test_batches_and_massless():
    P = robot_pair("panda")
    rng = np.random.default_rng(3)
    Q = np.stack([P.random_q(rng) for _ in range(4)])
    V = rng.normal(size=(4, P.model.nv))
    for f, args, shape in ((pyoptc.com_jacobian, (Q,), (3, P.model.nv)),
                           (pyoptc.centroidal_momentum_matrix, (Q,), (6, P.model.nv)),
                           (pyoptc.centroidal_momentum, (Q, V), (6,)),
                           (pyoptc.centroidal_momentum_rate, (Q, V, V), (6,))):
        out = f(P.model, *args)
        assert out.shape == (4,) + shape
        for i in range(4):
            np.testing.assert_array_equal(out[i], f(P.model, *(x[i] for x in args)))
    b = pyoptc.ModelBuilder()
    b.add_link("l", "base", joint="revolute", axis=[0, 0, 1])
    massless = b.build()
    assert np.all(pyoptc.com_jacobian(massless, [0.3]) == 0)
