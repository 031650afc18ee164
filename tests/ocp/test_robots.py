"""Frame goals, waypoints, path constraints and locked joints on real robots (Craig's two-link arm, the
Panda)."""
from __future__ import annotations

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem

from robots import urdf_path


L1, L2, M1, M2, G = 0.7, 0.45, 2.3, 1.1, 9.81
FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}


def craig_arm(effort=100.0) -> pyoptc.Model:
    """Craig's planar two-link arm: point masses at the distal link ends, joints about z, gravity -y;
    frame "tip" at the end of link 2."""
    b = pyoptc.ModelBuilder()
    zero, z = np.zeros((3, 3)), np.array([0.0, 0, 1])
    limits = dict(lower=-3.0, upper=3.0, effort=effort, velocity=10.0)
    b.add_link("link1", parent="base", joint="revolute", axis=z, xyz=np.zeros(3), rpy=np.zeros(3),
               mass=M1, com=np.array([L1, 0, 0]), inertia=zero, **limits)
    b.add_link("link2", parent="link1", joint="revolute", axis=z, xyz=np.array([L1, 0, 0]), rpy=np.zeros(3),
               mass=M2, com=np.array([L2, 0, 0]), inertia=zero, **limits)
    b.add_link("tip", parent="link2", joint="fixed", axis=z, xyz=np.array([L2, 0, 0]), rpy=np.zeros(3))
    return b.build(gravity=np.array([0, -G, 0]))


def tip_position(q):
    return np.array([L1 * np.cos(q[0]) + L2 * np.cos(q[0] + q[1]), L1 * np.sin(q[0]) + L2 * np.sin(q[0] + q[1]), 0])


def test_frame_position_goal_and_waypoint_on_the_two_link_arm():
    model = craig_arm()
    target, via = np.array([0.3, 0.6, 0.0]), np.array([0.9, 0.4, 0.0])
    prob = Problem(model, N=16, T=1.2).start([-np.pi / 2, 0.0])
    prob.goal(frame="tip", position=target).waypoint(0.4, frame="tip", position=via).minimize_effort()
    for form in ("forward", "inverse"):
        sol = prob.solve(method="hermite-simpson", form=form)
        assert sol.success, sol.message
        np.testing.assert_allclose(pyoptc.frame_pose(model, sol.q[-1], "tip")[:3, 3], target, atol=1e-7)
        np.testing.assert_allclose(tip_position(sol.q[-1]), target, atol=1e-7)  # closed form
        np.testing.assert_allclose(tip_position(sol.sample(0.4 * sol.T).q), via, atol=1e-7)  # between knots
        ver = sol.verify()
        assert ver.rnea_defect < 1e-8 and ver.boundary_error["goal_position"] < 1e-7
        np.testing.assert_allclose(sol.v[-1], 0.0, atol=1e-9)


def test_orientation_goal_and_free_final_velocity():
    model = craig_arm()
    angle = 2.0  # the tip frame turns by q1 + q2 about z
    R = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    prob = Problem(model, N=12, T=1.0).start([0.0, 0.0])
    prob.goal(frame="tip", orientation=R, final_velocity="free").minimize_effort()
    sol = prob.solve()
    assert sol.success, sol.message
    assert sol.q[-1].sum() == pytest.approx(angle, abs=1e-7)
    assert sol.verify().boundary_error["goal_orientation"] < 1e-6
    assert np.abs(sol.v[-1]).max() > 1e-3  # free: the arm does not stop
    quaternion = [0, 0, np.sin(angle / 2), np.cos(angle / 2)]  # same goal as [qx, qy, qz, qw]
    prob.goal(frame="tip", orientation=quaternion, final_velocity="free")
    assert prob.solve().q[-1].sum() == pytest.approx(angle, abs=1e-7)


def test_path_constraint_on_a_frame_keeps_the_tip_below_a_ceiling():
    model = craig_arm()
    prob = Problem(model, N=20, T=1.5).start([0.0, 0.0]).goal([2.9, 0.0]).minimize_effort()  # over the top
    free = prob.solve(form="forward")  # (the inverse form finds the folded-elbow local optimum)
    assert free.success
    ceiling = 0.8
    assert max(tip_position(q)[1] for q in free.points()["q"]) > ceiling + 0.2  # the arm swings stretched
    tip = prob.frame_position("tip")
    prob.path_constraint(lambda q, v, tau: tip(q)[1], upper=ceiling, name="ceiling")
    for form in ("forward", "inverse"):
        sol = prob.solve(form=form)
        assert sol.success, sol.message
        heights = np.array([tip_position(q)[1] for q in sol.points()["q"]])
        assert heights.max() <= ceiling + 1e-7
        assert sol.cost > free.cost  # the constraint changed the motion (here: the elbow folds)
        assert sol.verify().rnea_defect < 1e-8


def test_torque_limits_and_minimum_time_on_the_two_link_arm():
    model = craig_arm(effort=30.0)
    prob = Problem(model, N=20, T=(0.2, 3.0)).start([-np.pi / 2, 0.0]).goal([0.0, 0.0])
    prob.minimize_time().minimize_effort(1e-4)
    sol = prob.solve(form="inverse")
    assert sol.success, sol.message
    assert np.abs(sol.points()["tau"]).max() <= 30.0 * (1 + 1e-7)
    assert np.abs(sol.points()["tau"]).max() > 29.0  # saturated: minimum time pushes the limits
    assert sol.verify().rnea_defect < 1e-8


@pytest.fixture(scope="module")
def panda():
    return pyoptc.Model.from_urdf(urdf_path("panda"))


def test_reduced_model_has_the_dynamics_of_the_locked_full_model(panda, rng):
    locked = {"panda_finger_joint1": 0.01, "panda_finger_joint2": 0.03, "panda_joint3": 0.4}
    reduced = pyoptc.lock_joints(panda, locked)
    free = [name not in locked for name in panda.joint_names]
    assert reduced.joint_names == [n for n, keep in zip(panda.joint_names, free) if keep]
    assert set(reduced.frame_names) == set(panda.frame_names)
    for _ in range(5):
        q, v, a = rng.uniform(-1, 1, (3, panda.nv))
        q[2], q[7], q[8] = 0.4, 0.01, 0.03
        v[~np.array(free)] = a[~np.array(free)] = 0.0
        np.testing.assert_allclose(pyoptc.rnea(reduced, q[free], v[free], a[free]),
                                   pyoptc.rnea(panda, q, v, a)[free], atol=1e-10)
        for frame in panda.frame_names:
            np.testing.assert_allclose(pyoptc.frame_pose(reduced, q[free], frame),
                                       pyoptc.frame_pose(panda, q, frame), atol=1e-12)
    # friction, rotor inertia and their switches carry over to the free joints
    rough = panda.copy_with(damping=np.linspace(0.1, 0.9, 9), friction=np.linspace(0.2, 1.0, 9),
                            armature=np.linspace(0.01, 0.09, 9), joint_friction=True, coulomb_smoothing=0.05)
    rough_reduced = pyoptc.lock_joints(rough, locked)
    assert rough_reduced.joint_friction and rough_reduced.coulomb_smoothing == 0.05
    np.testing.assert_allclose(rough_reduced.armature, rough.armature[free])
    np.testing.assert_allclose(pyoptc.rnea(rough_reduced, q[free], v[free], a[free]),
                               pyoptc.rnea(rough, q, v, a)[free], atol=1e-10)
    with pytest.raises(ValueError, match="outside its limits"):
        pyoptc.lock_joints(panda, {"panda_finger_joint1": 0.5})
    with pytest.raises(ValueError, match="all joints are locked"):
        pyoptc.lock_joints(panda, {name: -1.0 if name == "panda_joint4" else 0.0 for name in panda.joint_names})


def test_panda_reach_to_a_hand_position_with_locked_fingers(panda):
    q0 = np.array([0, -0.785, 0, -2.356, 0, 1.571, 0.785])
    target = np.array([0.45, 0.25, 0.45])
    prob = Problem(panda, N=10, T=1.5, locked_joints=FINGERS).start(q0)
    prob.goal(frame="panda_hand", position=target).minimize_effort()
    assert prob.nq == 7 and prob.joint_names == [f"panda_joint{i}" for i in range(1, 8)]
    sol = prob.solve(method="hermite-simpson", form="inverse")
    assert sol.success, sol.message
    full = sol.full_q()
    assert full.shape == (11, 9) and np.all(full[:, 7:] == 0.0)
    np.testing.assert_allclose(pyoptc.frame_pose(panda, full[-1], "panda_hand")[:3, 3], target, atol=1e-7)
    ver = sol.verify()
    assert ver.rnea_defect < 1e-8  # IPOPT's constr_viol_tol
    assert max(ver.bound_violation.values()) < 1e-6
