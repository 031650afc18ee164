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


def test_contact_part_of_a_legged_plan_sums_to_its_torques():
    """A contact plan (the hopper standing on its foot) decomposed: the contact part -J^T f (the foot force
    through the foot frame's Jacobian) completes the sum to the plan's tau, whose base rows are 0 (without it
    the base rows would be off by the weight, m g = 11.8 N); raw states take contact_forces=. Pinocchio's RNEA
    with the foot force as an external force is the oracle of the total."""
    from small_problems import hopper
    from pyoptc.ocp import Problem

    model = hopper()
    q0 = np.concatenate([[0.0, 0.0, 0.3], [0, 0, 0, 1], [0.0]])  # the foot 0.3 m below the body, on the ground
    prob = Problem(model, N=6, T=0.6).start(q0).goal(frame="body", position=[0.0, 0.0, 0.28])
    prob.contact("foot", phases=[(0.0, 0.6)], friction=0.8)
    prob.minimize_effort(1.0).minimize_contact_forces(1e-3)
    sol = prob.solve()
    assert sol.success, sol.message
    d = pyoptc.torque_decomposition(model, sol)
    assert np.abs(d.total - sol.tau).max() < 1e-7
    assert np.abs(d.total[:, :6]).max() < 1e-7
    parts = sum(getattr(d, p) for p in d.parts)
    assert np.abs(parts - d.total).max() < 1e-9
    weight = model.total_mass * 9.81
    assert d.contact[:, 2].max() == pytest.approx(-d.gravity[:, 2].max(), rel=0.2) and abs(d.gravity[0, 2]) > 0.9 * weight
    raw = pyoptc.torque_decomposition(model, sol.q, sol.v, sol.a, contact_forces=sol.contact_forces)
    assert np.all(raw.contact == d.contact) and np.all(raw.total == d.total)
    no_contact = pyoptc.torque_decomposition(model, sol.q, sol.v, sol.a)
    assert np.abs(no_contact.total[:, 2]).max() > 0.5 * weight  # (what was reported before: the base unbalanced)
    # the oracle: RNEA with the foot force as the leg link's external wrench [R^T f; R^T (r x f)] (its frame,
    # about its origin; r from the leg's origin to the foot), not through the Jacobian
    for i in range(len(sol.t)):
        f = sol.contact_forces["foot"][i]
        leg, foot = (pyoptc.frame_pose(model, sol.q[i], name) for name in ("leg", "foot"))
        R, r = leg[:3, :3], foot[:3, 3] - leg[:3, 3]
        wrench = np.concatenate([R.T @ f, R.T @ np.cross(r, f)])
        assert np.abs(d.total[i] - pyoptc.rnea(model, sol.q[i], sol.v[i], sol.a[i], fext={"leg": wrench})).max() < 1e-9
    with pytest.raises(ValueError, match="unknown contact frame"):
        pyoptc.torque_decomposition(model, sol.q, sol.v, sol.a, contact_forces={"toe": sol.contact_forces["foot"]})
    with pytest.raises(ValueError, match="contact forces of foot must be"):
        pyoptc.torque_decomposition(model, sol.q, sol.v, sol.a, contact_forces={"foot": np.ones((2, 3))})
