"""Torque decomposition (pyoptc.torque_decomposition).

Oracles: Pinocchio (gravity, CRBA, Coriolis matrix of the same URDF), rnea (the parts must sum to
it), the friction law b v + c sign(v) written out here, and the simulator's own torques.
"""

import csv

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
from oracles import assert_close, robot_pair
from craig import craig_builder_model

RTOL = 1e-9


def states(pair, rng, n=6):
    Q = np.array([pair.random_q(rng) for _ in range(n)])
    return Q, rng.normal(size=(n, pair.model.nv)), rng.normal(size=(n, pair.model.nv))


@pytest.mark.parametrize("name", ["panda", "ur5", "solo12"])
def test_parts_against_pinocchio_and_sum(name, rng):
    pair = robot_pair(name)
    Q, V, A = states(pair, rng)
    d = pyoptc.torque_decomposition(pair.model, Q, V, A)
    assert d.gravity.shape == (len(Q), pair.model.nv)
    for i in range(len(Q)):
        qp, vp, ap = pair.q_to_pin(Q[i]), pair.v_to_pin(V[i]), pair.v_to_pin(A[i])
        g = pin.computeGeneralizedGravity(pair.pin, pair.data, qp)
        M = pin.crba(pair.pin, pair.data, qp)
        M = np.triu(M) + np.triu(M, 1).T
        C = pin.computeCoriolisMatrix(pair.pin, pair.data, qp, vp)
        assert_close(d.gravity[i], pair.v_from_pin(g), RTOL, "gravity")
        assert_close(d.inertial[i], pair.v_from_pin(M @ ap), RTOL, "inertial")
        assert_close(d.coriolis[i], pair.v_from_pin(C @ vp), RTOL, "coriolis")
        assert_close(d.total[i], pair.v_from_pin(pin.rnea(pair.pin, pair.data, qp, vp, ap)), RTOL, "total")
    parts = d.gravity + d.inertial + d.coriolis + d.friction + d.armature
    assert_close(parts, pyoptc.rnea(pair.model, Q, V, A), RTOL, "sum of parts")
    assert np.all(d.friction == 0) and np.all(d.armature == 0)


def test_friction_and_armature_parts(rng):
    pair = robot_pair("panda")
    nv = pair.model.nv
    b, c, arm = rng.uniform(0.1, 2, nv), rng.uniform(0.1, 2, nv), rng.uniform(0.01, 0.5, nv)
    rough = pair.model.copy_with(damping=b, friction=c, armature=arm, joint_friction=True)
    Q, V, A = states(pair, rng)
    d = pyoptc.torque_decomposition(rough, Q, V, A)
    assert_close(d.friction, b * V + c * np.sign(V), RTOL, "friction = b v + c sign(v)")
    assert_close(d.armature, arm * A, RTOL, "armature")
    smooth = rough.copy_with(coulomb_smoothing=0.05)
    ds = pyoptc.torque_decomposition(smooth, Q, V, A)
    assert_close(ds.friction, b * V + c * np.tanh(V / 0.05), RTOL, "smooth Coulomb")
    assert_close(d.inertial, pyoptc.torque_decomposition(pair.model, Q, V, A).inertial, RTOL, "rigid M a")
    parts = d.gravity + d.inertial + d.coriolis + d.friction + d.armature
    assert_close(parts, pyoptc.rnea(rough, Q, V, A), RTOL, "sum of parts with friction")
    assert_close(d.total, pyoptc.rnea(rough, Q, V, A), 0.0, "total")


def test_single_state_and_trajectory_objects(rng, tmp_path):
    model = craig_builder_model()
    one = pyoptc.torque_decomposition(model, [0.2, 0.4], [1.0, -1.0], [0.5, 0.1])
    assert one.gravity.shape == (2,) and one.t is None
    assert_close(one.total, pyoptc.rnea(model, [0.2, 0.4], [1.0, -1.0], [0.5, 0.1]), 0.0, "one state")

    sim = pyoptc.simulate(model, [0.3, -0.2], [0.0, 0.0], dt=1e-3, steps=200, torque=[1.0, 0.5])
    d = pyoptc.torque_decomposition(model, sim)
    assert_close(d.total, sim.tau, RTOL, "rnea(q, v, aba(q, v, tau)) = tau")
    assert_close(d.t, sim.t, 0.0, "t")
    np.testing.assert_array_less(0.0, d.peaks()["gravity"])

    peaks, rms = d.peaks(), d.rms()
    assert_close(peaks["inertial_coriolis"], np.max(np.abs(d.inertial + d.coriolis), axis=0), 0.0, "peak")
    assert_close(rms["total"], np.sqrt(np.mean(sim.tau**2, axis=0)), RTOL, "rms")
    path = tmp_path / "parts.csv"
    d.to_csv(path)
    with open(path) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(sim.t)
    assert float(rows[7]["gravity.link1_to_link2"]) == d.gravity[7, 1]
    assert float(rows[3]["t"]) == sim.t[3]
    fig = d.plot(tmp_path / "parts.png", title="craig")
    assert (tmp_path / "parts.png").stat().st_size > 1000
    assert len(fig.axes) == 4
    assert "link1_to_link2" in d.table()


def test_bad_input():
    model = craig_builder_model()
    with pytest.raises(ValueError, match="needs q, v and a"):
        pyoptc.torque_decomposition(model, [0.0, 0.0])
    with pytest.raises(ValueError, match="1-D or 2-D"):
        pyoptc.torque_decomposition(model, np.zeros((2, 3, 2)), np.zeros((2, 3, 2)), np.zeros((2, 3, 2)))
    with pytest.raises(ValueError):
        pyoptc.torque_decomposition(model, [0.0, 0.0], [0.0], [0.0, 0.0])
