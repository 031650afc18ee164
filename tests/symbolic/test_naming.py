"""pyoptc.symbolic.naming: any robot name gives a valid, stable, collision-free casadi.Function name."""
import casadi as cs
import numpy as np
import pytest

import pyoptc
from pyoptc.symbolic.naming import function_name

ODD = ["link_1.0", "link_1_0", "a__b", "_a", "2nd_link", "hand::palm", "with space", "ü", "", "a_.", "x" * 200]


@pytest.mark.parametrize("name", ODD)
def test_valid_casadi_name(name):
    x = cs.SX.sym("x")
    cs.Function(function_name("frame_pose", name), [x], [x])  # raises on an invalid name


def test_valid_names_are_kept_and_odd_ones_do_not_collide():
    assert function_name("frame_pose", "tool0") == "frame_pose_tool0"
    names = [function_name("frame_pose", n) for n in ODD]
    assert len(set(names)) == len(names)
    assert function_name("frame_pose", "link_1.0") == function_name("frame_pose", "link_1.0")  # stable


# --------------------------------------------------------------------------- CasADi names of odd link names, empty arguments


ODD_NAMES = ["link_1.0", "arm__ee", "arm::ee", "my link", "2nd_link"]


@pytest.fixture(scope="module")
def odd_model():
    b = pyoptc.ModelBuilder()
    parent = "base"
    for k, name in enumerate(ODD_NAMES):
        b.add_link(name, parent=parent, joint="revolute", axis=[0, 0, 1] if k % 2 else [0, 1, 0], xyz=[0.3, 0, 0.1],
                   mass=1.0 + k, com=[0.2, 0.01, 0], inertia=np.diag([0.01, 0.02, 0.025]))
        parent = name
    return b.build()


def test_symbolic_functions_on_odd_link_names_agree_with_cpp(odd_model, rng):
    import casadi as cs
    import pyoptc.symbolic as ps

    fns = ps.functions(odd_model)
    q = rng.normal(size=odd_model.nq)
    names = set()
    for name in ODD_NAMES:
        pose, jac = fns.frame_pose(name), fns.frame_jacobian(name, "local")
        assert pose.frame == name and name in pose.label and name in jac.label
        names |= {pose.name(), jac.name()}
        np.testing.assert_allclose(np.array(pose(q)), pyoptc.frame_pose(odd_model, q, name), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(np.array(jac(q)), pyoptc.frame_jacobian(odd_model, q, name, "local"),
                                   rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(ps.frame_pose(odd_model, q, name), pyoptc.frame_pose(odd_model, q, name),
                                   rtol=1e-12, atol=1e-12)
    assert len(names) == 2 * len(ODD_NAMES)  # distinct, valid (casadi would have refused them)
    v, a = rng.normal(size=odd_model.nv), rng.normal(size=odd_model.nv)
    fext = {name: rng.normal(size=6) for name in ODD_NAMES[:3]}
    np.testing.assert_allclose(ps.rnea(odd_model, q, v, a, fext=fext), pyoptc.rnea(odd_model, q, v, a, fext=fext),
                               rtol=1e-10, atol=1e-10)
    assert "link_1.0" in fns.rnea_with_forces(ODD_NAMES[:3]).label
    assert isinstance(fns.frame_pose(ODD_NAMES[0]), cs.Function)
    with pytest.raises(ValueError, match="unknown frame 'link_1.1'"):
        fns.frame_pose("link_1.1")


def test_symbolic_functions_refuse_an_empty_argument(arm):
    import pyoptc.symbolic as ps

    fns = ps.functions(arm)
    with pytest.raises(ValueError, match=r"rnea: input a is empty, expected shape \(2, 1\)"):
        fns.rnea([0.3, 0], [0, 0], [])
    with pytest.raises(ValueError, match="input q is empty"):
        fns.frame_pose("tool")(q=[])
    with pytest.raises(ValueError, match=r"a has shape \(0,\)"):
        ps.rnea(arm, [0.3, 0], [0, 0], [])
    np.testing.assert_allclose(np.array(fns.rnea([0.3, 0], [0, 0], [0, 0])).ravel(),
                               pyoptc.rnea(arm, [0.3, 0], [0, 0], [0, 0]), rtol=1e-12)
