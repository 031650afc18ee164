"""pyoptc.symbolic.naming: any robot name gives a valid, stable, collision-free casadi.Function name."""
import casadi as cs
import pytest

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
