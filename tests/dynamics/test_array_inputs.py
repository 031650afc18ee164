"""How the algorithms treat the arrays they are given and return: results never alias each other or
the inputs, inputs are not modified (a floating base's quaternion is not normalized in place), any
layout, byte order, alignment or stride gives the same numbers, empty batches and large finite
inputs, and an external-wrench conversion that calls back into the package.
"""
from __future__ import annotations

import numpy as np
import pytest

import pyoptc
from oracles import assert_close
from robots import DATA


def test_results_do_not_alias_each_other(tree_model):
    """A second call must not overwrite the array returned by the first one."""
    m = tree_model
    q1, q2 = np.full(m.nq, 0.1), np.full(m.nq, -0.7)
    v = np.full(m.nv, 0.3)
    t1 = pyoptc.rnea(m, q1, v, v)
    t1_copy = np.array(t1)
    pyoptc.rnea(m, q2, v, v)
    np.testing.assert_array_equal(t1, t1_copy)
    M1 = pyoptc.crba(m, q1)
    M1c = np.array(M1)
    pyoptc.crba(m, q2)
    np.testing.assert_array_equal(M1, M1c)
    J1 = pyoptc.frame_jacobian(m, q1, "l_hand")
    J1c = np.array(J1)
    pyoptc.frame_jacobian(m, q2, "l_hand")
    np.testing.assert_array_equal(J1, J1c)
    T1 = pyoptc.frame_pose(m, q1, "l_hand")
    T1c = np.array(T1)
    pyoptc.frame_pose(m, q2, "l_hand")
    np.testing.assert_array_equal(T1, T1c)
    c1 = pyoptc.center_of_mass(m, q1)
    c1c = np.array(c1)
    pyoptc.center_of_mass(m, q2)
    np.testing.assert_array_equal(c1, c1c)


def test_inputs_are_not_modified(tree_model):
    m = tree_model
    rng = np.random.default_rng(8)
    q, v, a = (rng.uniform(-1, 1, m.nv) for _ in range(3))
    w = rng.uniform(-1, 1, 6)
    fext = {"l_lower": w}
    copies = [x.copy() for x in (q, v, a, w)]
    tau = pyoptc.rnea(m, q, v, a, fext=fext)
    pyoptc.aba(m, q, v, tau, fext=fext)
    pyoptc.crba(m, q)
    pyoptc.frame_jacobian(m, q, "r_hand")
    for x, c in zip((q, v, a, w), copies):
        np.testing.assert_array_equal(x, c)
    assert list(fext) == ["l_lower"] and fext["l_lower"] is w


def test_floating_base_quaternion_input_not_normalized_in_place():
    m = pyoptc.Model.from_urdf(str(DATA / "odd_tree.urdf"), floating_base=True)
    q = np.zeros(m.nq)
    q[3:7] = [0.0, 0.0, 0.0, 2.0]  # not unit: normalized before use, but not in the caller's array
    q_copy = q.copy()
    v = np.zeros(m.nv)
    tau = pyoptc.rnea(m, q, v, v)
    np.testing.assert_array_equal(q, q_copy)
    q_unit = q.copy()
    q_unit[3:7] = [0, 0, 0, 1.0]
    np.testing.assert_allclose(tau, pyoptc.rnea(m, q_unit, v, v), atol=1e-12)


def test_unusual_array_layouts_give_same_results(tree_model):
    m = tree_model
    rng = np.random.default_rng(9)
    Q, V, A = (rng.uniform(-1, 1, (5, m.nv)) for _ in range(3))
    want = np.array(pyoptc.rnea(m, Q, V, A))
    want_M = np.array(pyoptc.crba(m, Q[0]))
    # non-contiguous 1-D views
    big = np.zeros((3, 2 * m.nq))
    big[0, ::2], big[1, ::2], big[2, ::2] = Q[0], V[0], A[0]
    np.testing.assert_array_equal(pyoptc.rnea(m, big[0, ::2], big[1, ::2], big[2, ::2]), want[0])
    np.testing.assert_array_equal(pyoptc.crba(m, big[0, ::2]), want_M)
    # reversed views
    np.testing.assert_array_equal(pyoptc.rnea(m, Q[0][::-1][::-1], V[0], A[0]), want[0])
    # read-only arrays
    ro = [x.copy() for x in (Q[0], V[0], A[0])]
    for x in ro:
        x.setflags(write=False)
    np.testing.assert_array_equal(pyoptc.rnea(m, *ro), want[0])
    # Python lists
    np.testing.assert_array_equal(pyoptc.rnea(m, list(Q[0]), list(V[0]), list(A[0])), want[0])
    # Fortran-ordered and transposed-view batches
    QF, VF, AF = (np.asfortranarray(x) for x in (Q, V, A))
    np.testing.assert_array_equal(pyoptc.rnea(m, QF, VF, AF), want)
    QT = np.ascontiguousarray(Q.T).T  # a transposed view
    np.testing.assert_array_equal(pyoptc.rnea(m, QT, V, A), want)
    # every other row of a bigger batch
    QQ = np.repeat(Q, 2, axis=0)
    VV = np.repeat(V, 2, axis=0)
    AA = np.repeat(A, 2, axis=0)
    np.testing.assert_array_equal(pyoptc.rnea(m, QQ[::2], VV[::2], AA[::2]), want)


def test_empty_batch(tree_model):
    m = tree_model
    Z = np.zeros((0, m.nv))
    assert np.asarray(pyoptc.rnea(m, Z, Z, Z)).shape == (0, m.nv)
    assert np.asarray(pyoptc.aba(m, Z, Z, Z)).shape == (0, m.nv)
    assert np.asarray(pyoptc.crba(m, Z)).shape == (0, m.nv, m.nv)
    assert np.asarray(pyoptc.gravity(m, Z)).shape == (0, m.nv)
    assert np.asarray(pyoptc.nonlinear_effects(m, Z, Z)).shape == (0, m.nv)


def test_large_but_finite_inputs_stay_finite(tree_model):
    m = tree_model
    q = np.full(m.nq, 1e6)
    v = np.full(m.nv, 1e3)
    a = np.full(m.nv, 1e3)
    for out in (pyoptc.rnea(m, q, v, a), pyoptc.crba(m, q), pyoptc.frame_pose(m, q, "r_hand"),
                pyoptc.frame_jacobian(m, q, "r_hand"), pyoptc.aba(m, q, v, a)):
        assert np.all(np.isfinite(out))


def test_byte_order_alignment_and_strides_give_the_same_numbers():
    """hardening/bigendian_wrong_numbers.py"""
    m = pyoptc.Model.from_urdf(pyoptc.models.path("two_link_arm"))
    q, v, a = np.array([0.3, -0.7]), np.array([0.1, 0.2]), np.array([1.0, -1.0])
    expected = pyoptc.rnea(m, q, v, a)
    raw = np.zeros(17, dtype=np.uint8)
    unaligned = raw[1:17].view(np.float64)
    unaligned[:] = q
    assert not unaligned.flags.aligned
    strided = np.array([0.3, 9.0, -0.7])[::2]
    for variant in [q.astype(">f8"), unaligned, strided, q.astype(np.float32).astype(">f4"), [0.3, -0.7]]:
        assert_close(pyoptc.rnea(m, variant, v, a), expected, rtol=1e-7, what=str(np.asarray(variant).dtype))
    batch = np.stack([q, q]).astype(">f8")
    assert_close(pyoptc.rnea(m, batch, v, a), np.stack([expected, expected]))
    with pytest.raises(ValueError, match=r"q contains a non-finite value \(nan at q\[0\]\)"):
        pyoptc.rnea(m, np.array([np.nan, 0.0], ">f8"), v, a)


class LazyWrench:
    """A wrench whose conversion calls the package on another model (and may change fext)."""

    def __init__(self, model, fext=None):
        self.model, self.fext = model, fext

    def __array__(self, dtype=None, copy=None):
        pyoptc.gravity(self.model, np.zeros(self.model.nq))
        pyoptc.crba(self.model, np.zeros((3, self.model.nq)))
        if self.fext is not None:
            self.fext.clear()
        return np.ones(6)


@pytest.mark.parametrize("algorithm", [pyoptc.rnea, pyoptc.aba])
def test_fext_conversion_may_call_back_into_the_package(algorithm, arm, panda, rng):
    q, v, x = rng.normal(size=panda.nq), rng.normal(size=panda.nv), rng.normal(size=panda.nv)
    ref = algorithm(panda, q, v, x, fext={"panda_hand": np.ones(6)})
    got = algorithm(panda, q, v, x, fext={"panda_hand": LazyWrench(arm)})
    np.testing.assert_array_equal(got, ref)
    fext = {"panda_hand": None, "panda_link3": np.ones(6)}
    fext["panda_hand"] = LazyWrench(arm, fext)  # empties the dict while it is being read
    got = algorithm(panda, q, v, x, fext=fext)
    ref = algorithm(panda, q, v, x, fext={"panda_hand": np.ones(6), "panda_link3": np.ones(6)})
    np.testing.assert_array_equal(got, ref)
