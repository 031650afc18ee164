"""Frame velocities and accelerations against Pinocchio (getFrameVelocity, getFrameAcceleration,
getFrameClassicalAcceleration in LOCAL, WORLD, LOCAL_WORLD_ALIGNED) and against identities: the
velocity is J v with frame_jacobian's J, the acceleration the time derivative of the velocity (finite
differences along a motion). Expected values come from Pinocchio or from other pyoptc algorithms that
are themselves checked against Pinocchio, never from the code under test.
"""

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
from oracles import assert_close, robot_pair

ROBOTS = ["ur5", "panda", "solo12", "talos"]
REFERENCES = {"local": pin.LOCAL, "world": pin.WORLD, "local_world_aligned": pin.LOCAL_WORLD_ALIGNED}
RTOL = 1e-10


def leaf_frames(pair, n=3):
    """A few frames far from the root (the last URDF links) and a body frame."""
    names = pair.link_names()
    return names[-n:] + [names[len(names) // 2]]


@pytest.mark.parametrize("robot", ROBOTS)
def test_against_pinocchio(robot, rng):
    P = robot_pair(robot)
    for _ in range(3):
        q, v, a = P.random_state(rng)
        pin.forwardKinematics(P.pin, P.data, P.q_to_pin(q), P.v_to_pin(v), P.v_to_pin(a))
        pin.updateFramePlacements(P.pin, P.data)
        for link in leaf_frames(P):
            fid = P.frame_id(link)
            for ref, pref in REFERENCES.items():
                what = f"{robot} {link} {ref}"
                assert_close(pyoptc.frame_velocity(P.model, q, v, link, ref),
                             pin.getFrameVelocity(P.pin, P.data, fid, pref).vector, RTOL, what + " velocity")
                assert_close(pyoptc.frame_acceleration(P.model, q, v, a, link, ref),
                             pin.getFrameAcceleration(P.pin, P.data, fid, pref).vector, RTOL, what + " acceleration")
                assert_close(pyoptc.frame_acceleration(P.model, q, v, a, link, ref, classical=True),
                             pin.getFrameClassicalAcceleration(P.pin, P.data, fid, pref).vector, RTOL,
                             what + " classical acceleration")


@pytest.mark.parametrize("robot", ["panda", "solo12"])
def test_velocity_is_jacobian_times_v(robot, rng):
    P = robot_pair(robot)
    q, v, _ = P.random_state(rng)
    for link in leaf_frames(P):
        for ref in ("local", "world", "world_aligned", "local_world_aligned"):
            J = pyoptc.frame_jacobian(P.model, q, link, ref)
            assert_close(pyoptc.frame_velocity(P.model, q, v, link, ref), J @ v, 1e-12, f"{link} {ref}")


@pytest.mark.parametrize("robot", ["panda", "solo12"])
def test_acceleration_is_the_derivative_of_the_velocity(robot, rng):
    """Along q(t) = q0 (+) (v0 t + a t^2 / 2): d/dt frame_velocity = frame_acceleration in the world and
    local references (a spatial acceleration is the derivative of the spatial velocity in those), and
    the classical one is the derivative of the world-aligned velocity of the frame origin."""
    P, m = robot_pair(robot), robot_pair(robot).model
    q0, v0, a = P.random_state(rng)
    h = 1e-5

    def state(t):  # velocity coordinates: v(t) = v0 + a t (with a floating base: base-frame v, q on the group)
        return pyoptc.integrate(m, q0, v0 * t + a * t * t / 2), v0 + a * t

    for link in leaf_frames(P, 2):
        for ref, derivative_ref, classical in (("world", "world", False), ("local", "local", False),
                                               ("world_aligned", "world_aligned", True)):
            if m.floating_base and ref != "local":
                continue  # (q(t) above moves the base along its body axes: v(t) is its velocity only in local terms)
            (qp, vp), (qm, vm) = state(h), state(-h)
            fd = (pyoptc.frame_velocity(m, qp, vp, link, ref) - pyoptc.frame_velocity(m, qm, vm, link, ref)) / (2 * h)
            exact = pyoptc.frame_acceleration(m, q0, v0, a, link, derivative_ref, classical=classical)
            assert_close(fd, exact, 1e-6, f"{robot} {link} {ref}")


def test_batches_equal_rows(rng):
    P = robot_pair("solo12")
    Q = np.stack([P.random_q(rng) for _ in range(5)])
    V, A = rng.normal(size=(5, P.model.nv)), rng.normal(size=(5, P.model.nv))
    frame = "FL_FOOT"
    vel = pyoptc.frame_velocity(P.model, Q, V, frame, "world")
    acc = pyoptc.frame_acceleration(P.model, Q, V, A, frame, "local", classical=True)
    assert vel.shape == acc.shape == (5, 6)
    for i in range(5):
        np.testing.assert_array_equal(vel[i], pyoptc.frame_velocity(P.model, Q[i], V[i], frame, "world"))
        np.testing.assert_array_equal(acc[i], pyoptc.frame_acceleration(P.model, Q[i], V[i], A[i], frame, "local",
                                                                        classical=True))
    out = np.empty((5, 6))
    assert pyoptc.frame_velocity(P.model, Q, V, frame, "world", out=out) is out
    np.testing.assert_array_equal(out, vel)


def test_frames_fixed_to_the_world_do_not_move(rng):
    P = robot_pair("ur5")
    q, v, a = P.random_state(rng)
    root = P.model.root_link
    assert P.model.frame_body(root) == -1
    assert np.all(pyoptc.frame_velocity(P.model, q, v, root, "world") == 0)
    assert np.all(pyoptc.frame_acceleration(P.model, q, v, a, root, "local", classical=True) == 0)


def test_bad_arguments(rng):
    P = robot_pair("ur5")
    q, v, a = P.random_state(rng)
    with pytest.raises(ValueError, match="unknown frame 'nope'"):
        pyoptc.frame_velocity(P.model, q, v, "nope")
    with pytest.raises(ValueError, match="unknown reference 'body'"):
        pyoptc.frame_acceleration(P.model, q, v, a, "tool0", "body")
    with pytest.raises(ValueError, match="v has"):
        pyoptc.frame_velocity(P.model, q, v[:-1], "tool0")
    with pytest.raises(ValueError, match="a"):
        pyoptc.frame_acceleration(P.model, q, v, np.full(P.model.nv, np.nan), "tool0")
