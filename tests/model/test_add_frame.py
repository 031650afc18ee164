"""model.add_frame: a new model with one more frame, usable wherever a frame name is. The oracle is
Pinocchio with the same frame added (Model.addFrame), and the parent frame's pose (itself checked
against Pinocchio) times the placement."""

import pickle

import numpy as np
import pinocchio as pin
import pytest

import pyoptc
from oracles import assert_close, robot_pair


def pose(xyz, rpy):
    T = np.eye(4)
    T[:3, :3] = pin.rpy.rpyToMatrix(*rpy)
    T[:3, 3] = xyz
    return T


SOLE = pose([0.01, -0.02, -0.03], [0.2, -0.1, 0.4])


def with_pinocchio_frame(P, name, parent, T):
    """Pinocchio's model of P with the same frame added (an operational frame on the parent's joint)."""
    pm = P.pin.copy()
    f = pm.frames[P.frame_id(parent)]
    pm.addFrame(pin.Frame(name, f.parentJoint, pm.getFrameId(parent), f.placement * pin.SE3(T[:3, :3], T[:3, 3]),
                          pin.OP_FRAME))
    return pm, pm.createData(), pm.getFrameId(name)


@pytest.mark.parametrize("robot, parent", [("solo12", "FL_FOOT"), ("talos", "leg_left_6_link"), ("ur5", "tool0")])
def test_against_pinocchio(robot, parent, rng):
    P = robot_pair(robot)
    model = P.model.add_frame("sole", parent, SOLE)
    pm, pd, fid = with_pinocchio_frame(P, "sole", parent, SOLE)
    for _ in range(3):
        q, v, a = P.random_state(rng)
        qp = P.q_to_pin(q)
        pin.forwardKinematics(pm, pd, qp, P.v_to_pin(v), P.v_to_pin(a))
        pin.updateFramePlacements(pm, pd)
        assert_close(pyoptc.frame_pose(model, q, "sole"), pd.oMf[fid].homogeneous, 1e-12, "pose")
        J = pin.computeFrameJacobian(pm, pd, qp, fid, pin.LOCAL_WORLD_ALIGNED)
        assert_close(pyoptc.frame_jacobian(model, q, "sole"), P.v_from_pin(J, axes=(1,)), 1e-12, "jacobian")
        assert_close(pyoptc.frame_velocity(model, q, v, "sole", "local"),
                     pin.getFrameVelocity(pm, pd, fid, pin.LOCAL).vector, 1e-10, "velocity")
        assert_close(pyoptc.frame_acceleration(model, q, v, a, "sole", "local_world_aligned", classical=True),
                     pin.getFrameClassicalAcceleration(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED).vector, 1e-10,
                     "classical acceleration")
        assert_close(pyoptc.frame_pose(model, q, "sole"), pyoptc.frame_pose(P.model, q, parent) @ SOLE, 1e-12,
                     "parent pose x placement")


def test_the_model_is_unchanged_and_the_new_one_works_everywhere(rng):
    P = robot_pair("solo12")
    model = P.model.add_frame("sole", "FL_FOOT", xyz=[0, 0, -0.02])
    assert not P.model.has_frame("sole") and model.has_frame("sole")
    assert model.frame_names == P.model.frame_names + ["sole"]
    assert model.frame_mass("sole") == 0.0 and model.total_mass == P.model.total_mass
    nested = model.add_frame("toe", "sole", xyz=[0.01, 0, 0])  # a frame on an added frame
    q, v, a = P.random_state(rng)
    assert_close(pyoptc.frame_pose(nested, q, "toe"),
                 pyoptc.frame_pose(model, q, "sole") @ pose([0.01, 0, 0], [0, 0, 0]), 1e-12, "nested")
    # dynamics unchanged; an external force on the new frame is the same force on its parent, moved
    np.testing.assert_array_equal(pyoptc.rnea(model, q, v, a), pyoptc.rnea(P.model, q, v, a))
    w = rng.normal(size=6)
    moved = w.copy()
    moved[3:] += np.cross([0, 0, -0.02], w[:3])  # moment about the foot frame's origin (same axes)
    assert_close(pyoptc.rnea(model, q, v, a, {"sole": w}), pyoptc.rnea(P.model, q, v, a, {"FL_FOOT": moved}),
                 1e-12, "fext on the new frame")
    # pickling, the state dict, locking joints, the CasADi mirror
    for copy in (pickle.loads(pickle.dumps(nested)), pyoptc.Model.from_state(nested.to_state())):
        np.testing.assert_array_equal(pyoptc.frame_pose(copy, q, "toe"), pyoptc.frame_pose(nested, q, "toe"))
    locked = pyoptc.lock_joints(nested, {"FR_KFE": 0.3})
    q_locked = np.delete(q, nested.idx_q[nested.joint_names.index("FR_KFE")])
    assert_close(pyoptc.frame_pose(locked, q_locked, "toe"), pyoptc.frame_pose(nested, q, "toe"), 1e-12, "locked")
    import pyoptc.symbolic as ps
    assert_close(ps.frame_pose(nested, q, "toe"), pyoptc.frame_pose(nested, q, "toe"), 1e-12, "symbolic pose")
    assert_close(ps.frame_velocity(nested, q, v, "toe", "world"), pyoptc.frame_velocity(nested, q, v, "toe", "world"),
                 1e-12, "symbolic velocity")


def test_a_goal_on_an_added_frame():
    """The OCP reaches a frame added to the model (a point 5 cm beyond the arm's tip)."""
    from small_problems import arm
    from pyoptc.ocp import Problem

    model = arm().add_frame("probe", "tip", xyz=[0, 0, 0.05])
    target = pyoptc.frame_pose(model, [0.8, -0.4], "probe")[:3, 3]
    sol = Problem(model, N=10, T=1.0).start([0.0, 0.0]).goal(frame="probe", position=target).minimize_effort().solve()
    assert sol.success
    assert np.linalg.norm(pyoptc.frame_pose(model, sol.q[-1], "probe")[:3, 3] - target) < 1e-6


@pytest.mark.parametrize("args, kwargs, message", [
    (("tool0", "tool0"), {}, "already has a frame 'tool0'"),
    (("", "tool0"), {}, "needs a name"),
    (("x", "nope"), {}, "unknown frame 'nope'"),
    (("x", "tool0", np.diag([1.0, 1.0, -1.0, 1.0])), {}, "not a rotation"),
    (("x", "tool0", np.full((4, 4), np.nan)), {}, "finite|NaN|non-finite"),
    (("x", "tool0", 2 * np.eye(4)), {}, "homogeneous|rotation"),
    (("x", "tool0", np.eye(4)), {"xyz": [0, 0, 1]}, "either placement"),
    (("x", "tool0"), {"xyz": [0, 0, 1e60]}, "1e50"),
])
def test_bad_input(args, kwargs, message):
    model = robot_pair("ur5").model
    with pytest.raises(ValueError, match=message):
        model.add_frame(*args, **kwargs)
