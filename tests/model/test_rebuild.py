"""Models built again from a model's parameters (pyoptc.model: rebuild, locking, urdf_text): locking
joints (Pinocchio's buildReducedModel: the frames and the dynamics of the other joints unchanged),
scaling masses (RNEA and CRBA are linear in the inertial parameters, so both scale exactly), a
payload fixed to a link (the centre of mass moves as the lever rule says), and the old names of
these functions warned.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import pyoptc
from pyoptc import models as shipped
from pyoptc.model import with_link_mass_scaled, with_payload
from robots import urdf_path

ARM7 = shipped.path("arm7")
UR5 = urdf_path("ur5")


def test_reduce_model_point_mass_links():
    """hardening/reduce_model_point_mass.py: locking a joint of point-mass links (Io - m c c^T
    recomputed with round-off ~1e-17) is not an error, for any random chain."""
    from pyoptc.ocp import Problem

    rng = np.random.default_rng(3)
    for _ in range(30):
        b = pyoptc.ModelBuilder()
        for k in range(3):
            b.add_link(f"l{k}", parent="base" if k == 0 else f"l{k-1}", joint="revolute", axis=[0, 0, 1],
                       xyz=[rng.uniform(0.2, 1), 0, 0], rpy=rng.uniform(-3, 3, 3), mass=rng.uniform(0.5, 5),
                       com=rng.uniform(-1, 1, 3), inertia=np.zeros((3, 3)))
        m = b.build()
        Problem(m, N=4, T=1.0, locked_joints={"l0_to_l1": 0.3})


@pytest.mark.parametrize("urdf", [ARM7, UR5], ids=["arm7", "ur5"])
def test_scaled_masses_is_the_same_robot_heavier(urdf):
    """The model error of simulate --mismatch / the demo: every link mass and inertia x f. RNEA and
    CRBA are linear in the inertial parameters (gravity included), so both scale by f exactly;
    kinematics, frames and limits are unchanged."""

    model = pyoptc.Model.from_urdf(urdf)
    heavier = pyoptc.scale_masses(model, 1.1)
    assert heavier.total_mass == pytest.approx(1.1 * model.total_mass, rel=1e-12)
    assert heavier.joint_names == model.joint_names and set(heavier.frame_names) == set(model.frame_names)
    for limit in ("lower_position_limit", "upper_position_limit", "velocity_limit", "effort_limit"):
        assert np.array_equal(getattr(heavier, limit), getattr(model, limit))
    rng = np.random.default_rng(0)
    for _ in range(3):
        q, v, a = pyoptc.random_configuration(model, rng), rng.normal(size=model.nv), rng.normal(size=model.nv)
        assert np.allclose(pyoptc.rnea(heavier, q, v, a), 1.1 * pyoptc.rnea(model, q, v, a), rtol=1e-12, atol=1e-12)
        assert np.allclose(pyoptc.crba(heavier, q), 1.1 * pyoptc.crba(model, q), rtol=1e-12, atol=1e-14)
        for frame in model.frame_names:
            assert np.allclose(pyoptc.frame_pose(heavier, q, frame), pyoptc.frame_pose(model, q, frame), atol=1e-14)


def test_payload_is_a_mass_fixed_to_the_link():
    text = Path(shipped.path("two_link_arm")).read_text()
    base = pyoptc.Model.from_urdf(text)
    com = np.array([0.1, 0.0, -0.05])
    loaded = pyoptc.Model.from_urdf(with_payload(text, "tool", 2.0, com))
    q = np.array([0.4, -0.7])
    assert loaded.total_mass == pytest.approx(base.total_mass + 2.0, rel=1e-14)
    assert loaded.frame_mass("payload") == 2.0
    tool = pyoptc.frame_pose(base, q, "tool")
    moment = base.total_mass * pyoptc.center_of_mass(base, q) + 2.0 * (tool[:3, :3] @ com + tool[:3, 3])
    np.testing.assert_allclose(loaded.total_mass * pyoptc.center_of_mass(loaded, q), moment, rtol=1e-12)
    with pytest.raises(ValueError, match="no link 'hand'"):
        with_payload(text, "hand", 1.0)


def test_lock_joints_keeps_the_frames_and_the_other_joints_dynamics(rng):
    """Oracle: the full model at the full configuration (locked joints at their values, velocities
    and accelerations 0 there): the kept joints' rnea and every frame pose agree."""
    model = pyoptc.Model.from_urdf(urdf_path("panda"))
    locked = {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.03, "panda_joint3": 0.4}
    reduced = pyoptc.lock_joints(model, locked)
    assert reduced.joint_names == [n for n in model.joint_names if n not in locked]
    free = pyoptc.model.free_joint_mask(model, locked)
    for _ in range(3):
        q = pyoptc.random_configuration(reduced, rng)
        v, a = rng.normal(size=reduced.nv), rng.normal(size=reduced.nv)
        full = pyoptc.model.full_configuration(model, locked, q)
        V, A = np.zeros(model.nv), np.zeros(model.nv)
        V[free], A[free] = v, a
        np.testing.assert_allclose(pyoptc.rnea(reduced, q, v, a), pyoptc.rnea(model, full, V, A)[free], rtol=1e-11,
                                   atol=1e-11)
        for frame in model.frame_names:
            np.testing.assert_allclose(pyoptc.frame_pose(reduced, q, frame), pyoptc.frame_pose(model, full, frame),
                                       atol=1e-13)


def test_lock_joints_keeps_passive_joints_passive():
    b = pyoptc.ModelBuilder()
    b.add_link("l1", parent="base", joint="revolute", axis=[0, 1, 0], mass=1.0, com=[0, 0, -0.5],
               inertia=np.eye(3) * 0.01, joint_name="motor")
    b.add_link("l2", parent="l1", joint="revolute", axis=[0, 1, 0], xyz=[0, 0, -1], mass=1.0, com=[0, 0, -0.5],
               inertia=np.eye(3) * 0.01, joint_name="free_swing", actuated=False)
    b.add_link("l3", parent="l2", joint="prismatic", axis=[0, 0, 1], mass=0.5, inertia=np.eye(3) * 0.01,
               joint_name="slide", lower=-1, upper=1)
    model = b.build()
    reduced = pyoptc.lock_joints(model, {"slide": 0.2})
    assert list(reduced.actuated) == [True, False]
    assert list(pyoptc.scale_masses(model, 2.0).actuated) == [True, False, True]


def test_lock_joints_refuses_bad_entries_and_returns_the_model_for_none():
    model = pyoptc.Model.from_urdf(ARM7)
    assert pyoptc.lock_joints(model, {}) is model
    with pytest.raises(ValueError, match="not a joint of the model"):
        pyoptc.lock_joints(model, {"elbow_typo": 0.0})
    with pytest.raises(ValueError, match="outside its limits"):
        pyoptc.lock_joints(model, {model.joint_names[0]: 100.0})
    with pytest.raises(ValueError, match="not finite"):
        pyoptc.lock_joints(model, {model.joint_names[0]: float("nan")})
    with pytest.raises(ValueError, match="nothing is left to move"):
        pyoptc.lock_joints(model, {name: 0.0 for name in model.joint_names})


def test_scale_masses_on_a_floating_base_scales_the_dynamics(rng):
    model = pyoptc.Model.from_urdf(urdf_path("solo12"), floating_base=True)
    heavier = pyoptc.scale_masses(model, 1.5)
    q, v, a = pyoptc.random_configuration(model, rng), rng.normal(size=model.nv), rng.normal(size=model.nv)
    np.testing.assert_allclose(pyoptc.rnea(heavier, q, v, a), 1.5 * pyoptc.rnea(model, q, v, a), rtol=1e-12,
                               atol=1e-12)
    with pytest.raises(ValueError, match="mass scale must be > 0"):
        pyoptc.scale_masses(model, 0.0)


def test_link_mass_scaled_changes_that_link_only():
    text = Path(ARM7).read_text()
    model = pyoptc.Model.from_urdf(text)
    link = max((n for n in model.frame_names if model.frame_mass(n) > 0), key=model.frame_mass)
    heavier = pyoptc.Model.from_urdf(with_link_mass_scaled(ARM7, link, 1.25))  # (a path works as well as text)
    assert heavier.frame_mass(link) == pytest.approx(1.25 * model.frame_mass(link), rel=1e-15)
    assert heavier.total_mass == pytest.approx(model.total_mass + 0.25 * model.frame_mass(link), rel=1e-14)
    with pytest.raises(ValueError, match="unknown link 'nope'"):
        with_link_mass_scaled(text, "nope", 2.0)


def test_old_names_warn_and_give_the_same_model():
    model = pyoptc.Model.from_urdf(ARM7)
    locked = {model.joint_names[-1]: 0.1}
    with pytest.warns(DeprecationWarning, match="lock_joints"):
        from pyoptc.ocp import reduce_model

        old = reduce_model(model, locked)
    assert old.to_state() == pyoptc.lock_joints(model, locked).to_state()
    with pytest.warns(DeprecationWarning, match="with_payload"):
        from pyoptc.study import urdf_with_payload
    assert urdf_with_payload is with_payload
