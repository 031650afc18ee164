"""ModelBuilder's bad input: unknown parents, duplicate names, joint types it cannot build, non-physical
masses and inertias, zero or NaN axes, wrong shapes, non-rigid origins, bad gravity: each a
ValueError naming the problem, and the builder usable after a rejected link; the triangle inequality
warned about.
"""
from __future__ import annotations

import re

import numpy as np
import pytest

import pyoptc
from messages import DUP_RE, MISSING_RE, SIZE_RE, ZERO_AXIS_RE, all_of, word


def _add(b, name, parent="base", joint="revolute", axis=(0.0, 0.0, 1.0), origin=None,
         mass=1.0, com=(0.1, 0.0, 0.0), inertia=None):
    b.add_link(name, parent=parent, joint=joint, axis=np.asarray(axis, dtype=float)
               if not isinstance(axis, np.ndarray) else axis,
               origin=np.eye(4) if origin is None else origin, mass=mass,
               com=np.asarray(com, dtype=float),
               inertia=np.diag([0.01, 0.01, 0.01]) if inertia is None else inertia)


def _expect_builder_error(pattern, *adds):
    """Each element of adds: kwargs for _add. The error may come at add_link or build."""
    b = pyoptc.ModelBuilder()
    with pytest.raises(ValueError, match=pattern):
        for kw in adds:
            _add(b, **kw)
        b.build()


def test_builder_reference_works():
    b = pyoptc.ModelBuilder()
    _add(b, "kappa_link")
    _add(b, "sigma_link", parent="kappa_link", joint="prismatic", axis=(1.0, 0.0, 0.0))
    _add(b, "omega_link", parent="sigma_link", joint="fixed")
    _add(b, "rod_link", parent="base", inertia=np.diag([0.0, 0.1, 0.1]))  # README example: a rod
    m = b.build(floating_base=False, gravity=[0, 0, -9.81])
    assert m.nq == 3 and m.nv == 3
    for name in ("kappa_link", "sigma_link", "omega_link", "rod_link"):
        assert name in m.frame_names


def test_builder_unknown_parent():
    _expect_builder_error(all_of("nowhere_link", MISSING_RE),
                          dict(name="kappa_link", parent="nowhere_link"))


def test_builder_duplicate_name():
    _expect_builder_error(all_of("kappa_link", DUP_RE),
                          dict(name="kappa_link"), dict(name="kappa_link", parent="base"))


def test_builder_duplicate_of_root_name():
    _expect_builder_error(all_of(word("base"), DUP_RE), dict(name="base"))


@pytest.mark.parametrize("jtype", ["revolve", "helical", "REVOLUTE?", ""])
def test_builder_bad_joint_type(jtype):
    frag = re.escape(jtype) if jtype else r"''|\"\"|empty"
    _expect_builder_error(all_of(r"type|joint", frag), dict(name="kappa_link", joint=jtype))


@pytest.mark.parametrize("jtype", ["planar", "floating"])
def test_builder_rejects_planar_and_floating(jtype):
    _expect_builder_error(all_of(jtype), dict(name="kappa_link", joint=jtype))


def test_builder_negative_mass():
    _expect_builder_error(all_of("mass", r"negative|>= ?0|non-?negative|positive|-2", "kappa_link"),
                          dict(name="kappa_link", mass=-2.0))


@pytest.mark.parametrize("mass", [float("nan"), float("inf")], ids=["nan", "inf"])
def test_builder_non_finite_mass(mass):
    _expect_builder_error(all_of("mass", r"nan|inf|finite"), dict(name="kappa_link", mass=mass))


@pytest.mark.parametrize("inertia", [
    np.diag([-0.01, 0.01, 0.01]),
    np.array([[0.01, 0.02, 0.0], [0.02, 0.01, 0.0], [0.0, 0.0, 0.01]]),
], ids=["negative_ixx", "indefinite_offdiag"])
def test_builder_non_physical_inertia(inertia):
    _expect_builder_error(all_of("inertia", "kappa_link"),
                          dict(name="kappa_link", inertia=inertia))


def test_builder_non_symmetric_inertia():
    inertia = np.array([[0.01, 0.005, 0.0], [0.0, 0.01, 0.0], [0.0, 0.0, 0.01]])
    _expect_builder_error(all_of("inertia", r"symmetric"), dict(name="kappa_link", inertia=inertia))


def test_builder_nan_inertia():
    inertia = np.diag([0.01, np.nan, 0.01])
    _expect_builder_error(all_of("inertia", r"nan|finite"), dict(name="kappa_link", inertia=inertia))


@pytest.mark.parametrize("jtype", ["revolute", "continuous", "prismatic"])
def test_builder_zero_axis(jtype):
    _expect_builder_error(all_of("axis", ZERO_AXIS_RE, "kappa_link"),
                          dict(name="kappa_link", joint=jtype, axis=(0.0, 0.0, 0.0)))


def test_builder_nan_axis():
    _expect_builder_error(all_of("axis", r"nan|finite"),
                          dict(name="kappa_link", axis=(0.0, np.nan, 1.0)))


@pytest.mark.parametrize("kw, what, n", [
    (dict(axis=np.array([0.0, 1.0])), "axis", 3),
    (dict(com=np.array([0.0, 1.0])), "com", 3),
    (dict(inertia=np.eye(2) * 0.01), "inertia", 3),
    (dict(origin=np.eye(3)), "origin", 4),
], ids=["axis_len2", "com_len2", "inertia_2x2", "origin_3x3"])
def test_builder_wrong_shapes(kw, what, n):
    _expect_builder_error(all_of(what, rf"\b{n}\b|" + SIZE_RE), dict(name="kappa_link", **kw))


def test_builder_nan_origin():
    T = np.eye(4)
    T[0, 3] = np.nan
    _expect_builder_error(all_of("origin", r"nan|finite"), dict(name="kappa_link", origin=T))


@pytest.mark.parametrize("which", ["scaled_rotation", "bad_last_row"])
def test_builder_origin_not_rigid_transform(which):
    T = np.eye(4)
    if which == "scaled_rotation":
        T[:3, :3] *= 2.0
    else:
        T[3, :] = [0.1, 0.0, 0.0, 1.0]
    _expect_builder_error(
        all_of("origin", r"rotation|orthogonal|orthonormal|rigid|transform|SO\(3\)|homogeneous|last row"),
        dict(name="kappa_link", origin=T))


def test_builder_bad_gravity():
    b = pyoptc.ModelBuilder()
    _add(b, "kappa_link")
    with pytest.raises(ValueError, match=all_of("gravity")):
        b.build(gravity=[0.0, -9.81])


def test_builder_usable_after_rejected_link():
    """A rejected add_link must not leave a half-added link behind."""
    b = pyoptc.ModelBuilder()
    _add(b, "kappa_link")
    with pytest.raises(ValueError):
        _add(b, "bad_link", parent="kappa_link", mass=-1.0)
    with pytest.raises(ValueError):
        _add(b, "bad_link2", parent="nowhere_link")
    _add(b, "sigma_link", parent="kappa_link")
    m = b.build()
    assert m.nq == 2
    assert "bad_link" not in m.frame_names and "bad_link2" not in m.frame_names
    # the name of a rejected link is free again
    b2 = pyoptc.ModelBuilder()
    with pytest.raises(ValueError):
        _add(b2, "retry_link", mass=-1.0)
    _add(b2, "retry_link")
    assert b2.build().nq == 1


def test_builder_triangle_inequality_warns():
    b = pyoptc.ModelBuilder()
    b.add_link("kappa_link", "base", joint="revolute", mass=1.0, inertia=np.diag([0.3, 0.1, 0.1]))
    with pytest.warns(UserWarning, match=r"(?i)kappa_link.*triangle"):
        b.build()
