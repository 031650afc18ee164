"""Actuation: passive joints (no motor) in the model, in trajectory optimization, in the controllers
and in saturation. The acrobot and the cart-pole are the classic underactuated swing-ups
(Spong, "The swing up control problem for the Acrobot", IEEE Control Systems 1995)."""
from __future__ import annotations

import numpy as np
import pytest

import pyoptc
import pyoptc.models
from pyoptc.control import PD, ComputedTorque, PDFeedforward, PDGravity
from pyoptc.ocp import Problem


def acrobot():
    b = pyoptc.ModelBuilder()
    rod = np.diag([1 / 12, 1 / 12, 0.0])  # unit mass, unit length, about the com
    b.add_link("l1", parent="base", joint="continuous", axis=[0, 1, 0], mass=1.0, com=[0, 0, -0.5], inertia=rod,
               joint_name="shoulder", actuated=False)
    b.add_link("l2", parent="l1", joint="continuous", axis=[0, 1, 0], xyz=[0, 0, -1], mass=1.0, com=[0, 0, -0.5],
               inertia=rod, joint_name="elbow", effort=15.0, velocity=15.0)
    return b.build()


def cart_pole():
    b = pyoptc.ModelBuilder()
    b.add_link("cart", parent="base", joint="prismatic", axis=[1, 0, 0], mass=1.0, joint_name="slide",
               lower=-2, upper=2, effort=20.0, velocity=5.0)
    b.add_link("pole", parent="cart", joint="continuous", axis=[0, 1, 0], mass=0.3, com=[0, 0, -0.5],
               inertia=np.diag([0.3 / 12, 0.3 / 12, 0.0]), joint_name="hinge", actuated=False)
    return b.build()


def test_actuation_is_part_of_the_model():
    m = acrobot()
    assert m.actuated.dtype == bool and m.actuated.tolist() == [False, True]
    floating = pyoptc.Model.from_urdf(pyoptc.models.path("two_link_arm"), floating_base=True)
    assert floating.actuated.tolist() == [False] * 6 + [True] * (floating.nv - 6)
    reduced = pyoptc.lock_joints(cart_pole(), {"slide": 0.5})
    assert reduced.joint_names == ["hinge"] and reduced.actuated.tolist() == [False]


@pytest.mark.parametrize("model, goal, N, T", [(acrobot, [np.pi, 0.0], 60, 4.0),
                                               (cart_pole, [0.0, np.pi], 50, 2.5)], ids=["acrobot", "cart-pole"])
def test_swing_up_with_a_passive_joint(model, goal, N, T):
    m = model()
    passive = int(np.flatnonzero(~m.actuated)[0])
    prob = Problem(m, N=N, T=T).start([0.0, 0.0]).goal(goal).minimize_effort()
    assert prob.passive_joints == [m.joint_names[passive]]
    sol = prob.solve(form="forward")
    assert sol.success, sol.message
    assert sol.passive_joints == [m.joint_names[passive]]
    assert np.all(sol.tau[:, passive] == 0.0) and np.all(sol.tau_mid[:, passive] == 0.0)  # exactly, not 1e-9
    # the C++ RNEA agrees that no torque is needed there: the motion is the passive dynamics
    assert sol.verify().rnea_defect < 1e-7
    actuated = int(np.flatnonzero(m.actuated)[0])
    assert np.abs(sol.tau[:, actuated]).max() <= m.effort_limit[actuated] + 1e-6
    run = sol.track()  # "auto": PD around the planned torques
    assert np.all(run.tau[:, passive] == 0.0)
    with pytest.raises(ValueError, match=r"computed torque needs a motor on every joint.*pd-feedforward"):
        sol.track(controller="computed-torque")
    assert "tau = 0 in the plan" in sol.report()


@pytest.mark.parametrize("law", [PD, PDGravity])
def test_feedback_laws_put_no_torque_on_passive_joints(law):
    m = acrobot()
    run = pyoptc.simulate(m, [0.3, -0.2], dt=1e-3, steps=200, controller=law(m, [0.0, 0.0], kp=50.0, kd=5.0))
    assert np.all(run.tau[:, 0] == 0.0) and np.abs(run.tau[:, 1]).max() > 0.1
    # the same law without the passive joint declared does push it
    b = pyoptc.ModelBuilder()
    rod = np.diag([1 / 12, 1 / 12, 0.0])
    b.add_link("l1", parent="base", joint="continuous", axis=[0, 1, 0], mass=1.0, com=[0, 0, -0.5], inertia=rod)
    b.add_link("l2", parent="l1", joint="continuous", axis=[0, 1, 0], xyz=[0, 0, -1], mass=1.0, com=[0, 0, -0.5],
               inertia=rod)
    full = b.build()
    run = pyoptc.simulate(full, [0.3, -0.2], dt=1e-3, steps=200, controller=law(full, [0.0, 0.0], kp=50.0, kd=5.0))
    assert np.abs(run.tau[:, 0]).max() > 0.1


def test_pd_feedforward_applies_the_planned_torque():
    m = acrobot()
    tau_ref = np.array([3.0, -2.0])
    ctrl = PDFeedforward(m, [0.0, 0.0], tau_ref, kp=0.0, kd=0.0)
    run = pyoptc.simulate(m, [0.0, 0.0], dt=1e-3, steps=5, controller=ctrl)
    assert np.allclose(run.tau[:, 1], -2.0, rtol=0, atol=0) and np.all(run.tau[:, 0] == 0.0)


def test_computed_torque_refuses_an_underactuated_model():
    with pytest.raises(ValueError, match="'shoulder' are passive"):
        ComputedTorque(acrobot(), [0.0, 0.0])


def test_saturation_clips_actuated_joints_to_their_limits_and_passive_ones_to_zero():
    m = cart_pole()  # slide: effort 20, hinge: passive
    run = pyoptc.simulate(m, [0.0, 0.3], dt=1e-3, steps=10, torque=[50.0, 7.0], saturate=True)
    assert np.all(run.tau[:, 0] == 20.0) and np.all(run.tau[:, 1] == 0.0)
    # an unbounded joint is a valid input to saturation: nothing to clip
    b = pyoptc.ModelBuilder()
    b.add_link("slider", parent="base", joint="prismatic", axis=[1, 0, 0], mass=1.0)  # effort inf
    free = b.build()
    run = pyoptc.simulate(free, [0.0], dt=1e-3, steps=3, torque=[1e6], saturate=True)
    assert np.all(run.tau == 1e6)


def test_passive_joints_and_limits_through_copy_with_and_from_urdf():
    path = pyoptc.models.path("two_link_arm")
    base = pyoptc.Model.from_urdf(path)
    first, second = base.joint_names
    loaded = pyoptc.Model.from_urdf(path, passive_joints=[first])
    assert loaded.actuated.tolist() == [False, True] and loaded.limits_source == "URDF"
    with pytest.raises(ValueError, match="passive joint 'nope'"):
        pyoptc.Model.from_urdf(path, passive_joints=["nope"])
    copy = base.copy_with(passive_joints=[second], effort_limit=[7.0, np.inf], velocity_limit=3.0,
                          lower_position_limit=[-1.0, -2.0], upper_position_limit=[1.0, 2.0])
    assert copy.actuated.tolist() == [True, False] and base.actuated.tolist() == [True, True]  # immutable
    assert copy.effort_limit.tolist() == [7.0, np.inf] and copy.velocity_limit.tolist() == [3.0, 3.0]
    assert copy.lower_position_limit.tolist() == [-1.0, -2.0] and copy.upper_position_limit.tolist() == [1.0, 2.0]
    assert copy.limits_source == "copy_with"
    assert copy.copy_with(passive_joints=[]).actuated.all()
    with pytest.raises(ValueError, match="passive joint 'nope' is not a movable joint"):
        base.copy_with(passive_joints=["nope"])
    with pytest.raises(ValueError, match="lower position limit .* above the upper"):
        base.copy_with(lower_position_limit=[2.0, 0.0], upper_position_limit=[1.0, 1.0])
    with pytest.raises(ValueError, match="effort_limit must be >= 0"):
        base.copy_with(effort_limit=[-1.0, 1.0])
    with pytest.raises(ValueError, match="NaN"):
        base.copy_with(velocity_limit=[np.nan, 1.0])
    floating = pyoptc.Model.from_urdf(path, floating_base=True).copy_with(effort_limit=5.0)
    assert np.all(np.isinf(floating.effort_limit[:6])) and np.all(floating.effort_limit[6:] == 5.0)


def test_unspecified_limit_notes_name_where_the_limit_was_given():
    b = pyoptc.ModelBuilder()
    b.add_link("l1", parent="base", joint="revolute", axis=[0, 0, 1], mass=1.0, com=[0.5, 0, 0], effort=0.0)
    with pytest.warns(UserWarning, match=r"ModelBuilder\.add_link\(effort=0\).*actuated=False"):
        Problem(b.build(), N=5, T=1.0)
    xml = """<robot name="r"><link name="base"/><link name="l"><inertial><mass value="1"/>
      <inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
      <joint name="j" type="revolute"><parent link="base"/><child link="l"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="0" velocity="1"/></joint></robot>"""
    with pytest.warns(UserWarning, match=r"the URDF's <limit effort=0>"):
        Problem(pyoptc.Model.from_urdf(xml), N=5, T=1.0)
