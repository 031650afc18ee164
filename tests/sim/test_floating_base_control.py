"""The joint controllers on floating-base models (issue 28, item 4): PD, PDGravity and PDFeedforward act on the
joints only (the base's 6 coordinates have no motor), checked against their closed forms and two identities
(a floating base's gravity rows are the fixed-base robot's under the gravity seen in the base frame; joint
torques are internal, so in zero gravity the centre of mass of a robot starting at rest never moves);
ComputedTorque is refused on a floating base, naming what to use instead."""

from __future__ import annotations

import numpy as np
import pytest

import pyoptc
from oracles import robot_pair
from pyoptc.control import PD, ComputedTorque, PDFeedforward, PDGravity

G = np.array([0.0, 0.0, -9.81])


def first_torque(model, q, v, controller):
    """The torque the controller applies at the start (row 0 of a one-step run)."""
    return pyoptc.simulate(model, q, v, dt=1e-4, steps=1, controller=controller).tau[0]


@pytest.fixture(scope="module")
def solo():
    return robot_pair("solo12")


def states(model, rng):
    q, q_ref = pyoptc.random_configuration(model, rng), pyoptc.random_configuration(model, rng)
    return q, rng.normal(size=model.nv), q_ref, rng.normal(size=model.nv)


def test_pd_and_pd_feedforward_are_their_closed_forms_on_the_joints_and_zero_on_the_base(solo, rng):
    model = solo.model
    q, v, q_ref, v_ref = states(model, rng)
    kp, kd = rng.uniform(1.0, 5.0, model.nv), rng.uniform(0.1, 0.5, model.nv)
    tau_ref = rng.normal(size=model.nv)
    e = q_ref[7:] - q[7:]  # the joints are revolute: q_ref (-) q is the difference there
    pd = first_torque(model, q, v, PD(model, q_ref, v_ref=v_ref, kp=kp, kd=kd))
    ff = first_torque(model, q, v, PDFeedforward(model, q_ref, tau_ref, v_ref=v_ref, kp=kp, kd=kd))
    expected = kp[6:] * e + kd[6:] * (v_ref[6:] - v[6:])
    np.testing.assert_allclose(pd[6:], expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(ff[6:], tau_ref[6:] + expected, rtol=1e-12, atol=1e-12)
    assert np.all(pd[:6] == 0.0) and np.all(ff[:6] == 0.0)  # a base far from q_ref's and a tau_ref on it: nothing


def test_pd_gravity_on_a_floating_base_is_the_fixed_base_gravity_under_the_gravity_the_base_feels(solo, rng):
    """g(q) of a floating base at orientation R, joint rows, = g of the same robot bolted to the world with gravity
    R^T g: the torques holding its joints when the base is held (Featherstone 2008, sec. 9.3)."""
    floating = solo.model
    fixed_urdf = pyoptc.Model.from_urdf(solo.path, floating_base=False)
    for _ in range(3):
        q, v, q_ref, _ = states(floating, rng)
        R = pyoptc.frame_pose(floating, q, "base_link")[:3, :3]  # base to world
        fixed = fixed_urdf.copy_with(gravity=R.T @ G)
        tau = first_torque(floating, q, v, PDGravity(floating, q_ref, kp=0.0, kd=0.0))
        np.testing.assert_allclose(tau[6:], pyoptc.gravity(fixed, q[7:]), rtol=1e-10, atol=1e-10)
        assert np.all(tau[:6] == 0.0)
        assert np.abs(pyoptc.gravity(floating, q)[:6]).max() > 1.0  # (what the base would have needed)


def test_joint_pd_in_zero_gravity_moves_the_joints_but_never_the_centre_of_mass(solo, rng):
    """Joint torques are internal forces: a floating robot starting at rest keeps its centre of mass where it is,
    however much the PD swings its legs (linear momentum m v_com = 0 stays 0)."""
    model = solo.model.copy_with(gravity=[0.0, 0.0, 0.0])
    q0 = pyoptc.random_configuration(model, rng)
    q_ref = q0.copy()
    q_ref[7:] += rng.uniform(-0.8, 0.8, model.nv - 6)
    for law in (PD(model, q_ref, kp=2.0, kd=0.1), PDGravity(model, q_ref, kp=2.0, kd=0.1),
                PDFeedforward(model, q_ref, np.full(model.nv, 0.05), kp=2.0, kd=0.1)):
        sim = pyoptc.simulate(model, q0, dt=1e-3, t_final=1.0, controller=law)
        assert np.abs(sim.q[-1, 7:] - q0[7:]).max() > 0.3  # the legs moved
        com = np.array([pyoptc.center_of_mass(model, q) for q in sim.q[::50]])
        # RK4's truncation error (1.7e-9 m measured at dt = 1e-3 s, O(dt^4)); a torque on the base rows of the
        # size of the joints' would move it by centimetres
        assert np.abs(com - com[0]).max() < 1e-8
        assert np.all(sim.tau[:, :6] == 0.0)


def test_computed_torque_on_a_floating_base_is_refused_naming_the_alternative(solo):
    model = solo.model
    with pytest.raises(ValueError, match="floating base has none.*pd_feedforward"):
        ComputedTorque(model, np.r_[np.zeros(6), 1.0, np.zeros(model.nq - 7)])
