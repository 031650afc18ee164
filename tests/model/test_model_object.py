"""The Model object: its properties are read-only and returned arrays are copies, results and models
outlive what made them (the model, the builder, the file), many models come and go, and
``copy_with``'s rules (also on a model without joints).
"""
from __future__ import annotations

import gc

import numpy as np
import pytest

import pyoptc
import pyoptc.models
from isolation import run_isolated
from robots import DATA, ROBOTS_DIR


PROPS = ["nq", "nv", "joint_names", "frame_names", "floating_base", "lower_position_limit",
         "upper_position_limit", "velocity_limit", "effort_limit", "damping", "friction",
         "gravity", "total_mass", "idx_q", "idx_v"]


@pytest.mark.parametrize("prop", PROPS)
def test_model_property_is_read_only(tree_model, prop):
    value = getattr(tree_model, prop)
    with pytest.raises(AttributeError):
        setattr(tree_model, prop, value)
    with pytest.raises(AttributeError):
        delattr(tree_model, prop)


def test_mutating_returned_arrays_does_not_change_model(tree_model):
    m = tree_model
    q = np.full(m.nq, 0.2)
    tau0 = np.array(pyoptc.rnea(m, q, q, q))
    for prop in ("gravity", "lower_position_limit", "upper_position_limit", "velocity_limit",
                 "effort_limit", "damping", "friction", "idx_q", "idx_v"):
        before = np.array(getattr(m, prop))
        arr = getattr(m, prop)
        try:
            arr[...] = 0  # a read-only array refusing this is fine too
        except (ValueError, TypeError):
            pass
        np.testing.assert_array_equal(getattr(m, prop), before, err_msg=prop)
    names = m.joint_names
    try:
        names.append("bogus")
        names[0] = "bogus"
    except (AttributeError, TypeError):
        pass
    assert "bogus" not in m.joint_names
    fnames = m.frame_names
    try:
        fnames.clear()
    except (AttributeError, TypeError):
        pass
    assert len(m.frame_names) > 0
    np.testing.assert_array_equal(pyoptc.rnea(m, q, q, q), tau0)


def test_results_outlive_the_model():
    m = pyoptc.Model.from_urdf(str(DATA / "odd_tree.urdf"))
    q = np.full(m.nq, 0.4)
    tau = pyoptc.rnea(m, q, q, q)
    M = pyoptc.crba(m, q)
    J = pyoptc.frame_jacobian(m, q, "head")
    names = m.joint_names
    g = m.gravity
    keep = [np.array(x) for x in (tau, M, J, g)]
    del m
    gc.collect()
    _ = [np.zeros(10000) for _ in range(100)]  # churn the allocator
    for x, k in zip((tau, M, J, g), keep):
        np.testing.assert_array_equal(x, k)
    assert len(names) == 6


def test_model_outlives_builder_and_file(tmp_path):
    b = pyoptc.ModelBuilder()
    b.add_link("link1", parent="base", joint="revolute", axis=[0, 0, 1], origin=np.eye(4),
               mass=1.0, com=[0.5, 0, 0], inertia=np.diag([0, 0.1, 0.1]))
    m = b.build(floating_base=False, gravity=[0, 0, -9.81])
    del b
    gc.collect()
    assert m.nq == 1
    M = np.asarray(pyoptc.crba(m, np.zeros(1)))
    assert M.shape == (1, 1) and M[0, 0] > 0

    f = tmp_path / "r.urdf"
    f.write_text((DATA / "odd_prismatic.urdf").read_text())
    m2 = pyoptc.Model.from_urdf(str(f))
    f.unlink()
    gc.collect()
    assert np.all(np.isfinite(pyoptc.rnea(m2, np.zeros(3), np.zeros(3), np.zeros(3))))


def test_many_models_created_and_dropped():
    xml = (DATA / "odd_tree.urdf").read_text()
    for _ in range(200):
        m = pyoptc.Model.from_urdf(xml)
        pyoptc.rnea(m, np.zeros(m.nq), np.zeros(m.nv), np.zeros(m.nv))
    gc.collect()


def test_copy_with_on_a_model_without_joints():
    """hardening/copy_with_zero_dof.py: minCoeff() of an empty vector segfaulted."""
    out = run_isolated("""
        import pyoptc
        m = pyoptc.Model.from_urdf('<robot name="r"><link name="base"/></robot>')
        c = m.copy_with(armature=0.01, damping=[], friction=0.0)
        print(c.nv, list(c.armature))
    """)
    assert out.split() == ["0", "[]"]


def test_copy_with_rules():
    m = pyoptc.Model.from_urdf(str(ROBOTS_DIR / "ur_description/urdf/ur5_robot.urdf"))
    with pytest.raises(ValueError, match="damping must be finite and >= 0"):
        m.copy_with(damping=-1.0)
    with pytest.raises(ValueError, match="armature has shape"):
        m.copy_with(armature=np.ones(3))
    with pytest.raises(ValueError, match="coulomb_smoothing must be finite and >= 0"):
        m.copy_with(coulomb_smoothing=-0.1)
    with pytest.raises(ValueError, match="gravity must be finite, at most 1e50"):  # would overflow in rnea
        m.copy_with(gravity=[0, 0, -1e300])
    with pytest.raises(ValueError, match="friction must be finite and >= 0 \\(at most 1e50\\)"):
        m.copy_with(friction=1e300)
    c = m.copy_with(damping=np.float32(0.5), armature=np.int64(2), joint_friction=True)
    assert np.all(c.damping == 0.5) and np.all(c.armature == 2.0) and c.joint_friction and not m.joint_friction
    f = pyoptc.Model.from_urdf(str(ROBOTS_DIR / "ur_description/urdf/ur5_robot.urdf"), floating_base=True)
    assert np.all(f.copy_with(friction=1.0).friction == [0] * 6 + [1] * 6)  # the free-flyer has no motor
    assert pyoptc.Model.from_urdf(str(ROBOTS_DIR / "ur_description/urdf/ur5_robot.urdf"),
                                  joint_friction=True).joint_friction
