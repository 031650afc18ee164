"""out=: results written into a preallocated array equal the allocated ones bit for bit, the given
array is returned, and every unusable out is refused with a ValueError naming the problem."""
from __future__ import annotations

import threading

import numpy as np
import pytest
from oracles import robot_pair

import pyoptc

N = 5


@pytest.fixture(scope="module")
def solo():
    return robot_pair("solo12").model  # floating base, nv 18


def frame(model):
    return model.frame_names[-1]


# name: f(model, q, v, a, **kw) -> result; the number of arrays of a tuple result (0: one array)
FUNCTIONS = {
    "rnea": (lambda m, q, v, a, **kw: pyoptc.rnea(m, q, v, a, **kw), 0),
    "aba": (lambda m, q, v, a, **kw: pyoptc.aba(m, q, v, a, **kw), 0),
    "crba": (lambda m, q, v, a, **kw: pyoptc.crba(m, q, **kw), 0),
    "gravity": (lambda m, q, v, a, **kw: pyoptc.gravity(m, q, **kw), 0),
    "nonlinear_effects": (lambda m, q, v, a, **kw: pyoptc.nonlinear_effects(m, q, v, **kw), 0),
    "frame_pose": (lambda m, q, v, a, **kw: pyoptc.frame_pose(m, q, frame(m), **kw), 0),
    "frame_jacobian": (lambda m, q, v, a, **kw: pyoptc.frame_jacobian(m, q, frame(m), "local", **kw), 0),
    "coriolis_matrix": (lambda m, q, v, a, **kw: pyoptc.coriolis_matrix(m, q, v, **kw), 0),
    "coriolis_coefficients": (lambda m, q, v, a, **kw: pyoptc.coriolis_coefficients(m, q, **kw), 0),
    "centrifugal_coefficients": (lambda m, q, v, a, **kw: pyoptc.centrifugal_coefficients(m, q, **kw), 0),
    "joint_friction_torque": (lambda m, q, v, a, **kw: pyoptc.joint_friction_torque(m, v, **kw), 0),
    "rnea_derivatives": (lambda m, q, v, a, **kw: pyoptc.rnea_derivatives(m, q, v, a, **kw), 2),
    "aba_derivatives": (lambda m, q, v, a, **kw: pyoptc.aba_derivatives(m, q, v, a, **kw), 3),
}


def states(model, n, seed=0):
    rng = np.random.default_rng(seed)
    q = np.array([pyoptc.random_configuration(model, rng) for _ in range(n)])
    return q, rng.normal(size=(n, model.nv)), rng.normal(size=(n, model.nv))


def nan_like(result, k):
    return tuple(np.full_like(x, np.nan) for x in result) if k else np.full_like(result, np.nan)


@pytest.mark.parametrize("batched", [False, True], ids=["1-D", "2-D"])
@pytest.mark.parametrize("name", list(FUNCTIONS))
def test_out_equals_allocated_and_is_returned(solo, name, batched):
    f, k = FUNCTIONS[name]
    q, v, a = states(solo, N)
    if not batched:
        q, v, a = q[1], v[1], a[1]
    expected = f(solo, q, v, a)
    out = nan_like(expected, k)  # NaN: any entry left unwritten shows
    got = f(solo, q, v, a, out=out)
    assert got is out
    for x, y, given in zip(*((expected, got, out) if k else ([expected], [got], [out]))):
        assert got is out and np.array_equal(x, y), name
        assert not np.isnan(given).any()
    again = f(solo, q, v, a, out=out)  # reused: overwritten, the same values
    assert again is out
    for x, y in zip(*((expected, again) if k else ([expected], [again]))):
        assert np.array_equal(x, y)


def bad_outs(shape):
    """(out, the words the error must contain) for a result of shape `shape`."""
    n = int(np.prod(shape))
    big = np.empty(shape, dtype=">f8")
    unaligned = np.frombuffer(np.empty(8 * n + 1, np.uint8)[1:].data, dtype=np.float64).reshape(shape)
    ro = np.empty(shape)
    ro.setflags(write=False)
    return [
        (np.empty(shape[:-1] + (shape[-1] + 1,)), "shape"),
        (np.empty(shape[1:]) if len(shape) > 1 else np.empty(()), "shape"),
        (np.empty(shape, dtype=np.float32), "dtype"),
        (np.empty(shape, dtype=np.complex128), "dtype"),
        (np.empty(shape[:-1] + (2 * shape[-1],))[..., ::2], "C-contiguous"),
        (np.asfortranarray(np.empty(shape)) if len(shape) > 1 and shape[0] > 1 else np.empty((2 * n,))[::2], "C-contiguous"),
        (big, "byte-swapped"),
        (unaligned, "unaligned"),
        (ro, "read-only"),
        (np.empty(shape).tolist(), "numpy array"),
        (3.0, "numpy array"),
    ]


@pytest.mark.parametrize("batched", [False, True], ids=["1-D", "2-D"])
@pytest.mark.parametrize("name", list(FUNCTIONS))
def test_bad_out_is_refused(solo, name, batched):
    f, k = FUNCTIONS[name]
    q, v, a = states(solo, N)
    if not batched:
        q, v, a = q[1], v[1], a[1]
    expected = f(solo, q, v, a)
    shape = (expected[0] if k else expected).shape
    for bad, words in bad_outs(shape):
        if k:  # the bad array in each place of the tuple, the others good
            for j in range(k):
                out = tuple(bad if i == j else np.empty(shape) for i in range(k))
                with pytest.raises(ValueError, match=rf"^out\[{j}\] .*{words}"):
                    f(solo, q, v, a, out=out)
        else:
            with pytest.raises(ValueError, match=rf"^out .*{words}"):
                f(solo, q, v, a, out=bad)


@pytest.mark.parametrize("name", ["rnea_derivatives", "aba_derivatives"])
def test_bad_out_tuple_is_refused(solo, name):
    f, k = FUNCTIONS[name]
    q, v, a = states(solo, N)
    shape = (N, solo.nv, solo.nv)
    for bad in [np.empty(shape), [np.empty(shape)] * k, tuple(np.empty(shape) for _ in range(k + 1)),
                tuple(np.empty(shape) for _ in range(k - 1))]:
        with pytest.raises(ValueError, match=f"tuple of {k} arrays"):
            f(solo, q, v, a, out=bad)
    same = np.empty(shape)
    with pytest.raises(ValueError, match=r"out\[1\] shares memory with out\[0\]"):
        f(solo, q, v, a, out=(same, same) + tuple(np.empty(shape) for _ in range(k - 2)))
    halves = np.empty((2 * N * solo.nv * solo.nv + 1,))  # out[0], out[1] overlapping by one entry
    n = N * solo.nv * solo.nv
    o0, o1 = halves[:n].reshape(shape), halves[n - 1 : 2 * n - 1].reshape(shape)
    with pytest.raises(ValueError, match=r"out\[1\] shares memory with out\[0\]"):
        f(solo, q, v, a, out=(o0, o1) + tuple(np.empty(shape) for _ in range(k - 2)))


def test_out_aliasing_an_input_is_refused(solo):
    q, v, a = states(solo, N)
    with pytest.raises(ValueError, match="out shares memory with v"):
        pyoptc.rnea(solo, q, v, a, out=v)
    with pytest.raises(ValueError, match="out shares memory with tau"):
        pyoptc.aba(solo, q, v, a, out=a)
    with pytest.raises(ValueError, match="out shares memory with v"):
        pyoptc.joint_friction_torque(solo, v[0], out=v[0])
    # partial overlap: out and a in one buffer, sharing one entry
    buf = np.empty(2 * N * solo.nv)
    a2, out = buf[: N * solo.nv].reshape(N, -1), buf[N * solo.nv - 1 : -1].reshape(N, -1)
    a2[:] = a
    with pytest.raises(ValueError, match="out shares memory with a"):
        pyoptc.rnea(solo, q, v, a2, out=out)
    M = np.empty((solo.nv, solo.nv))  # q stored in M's first row
    M.reshape(-1)[: solo.nq] = q[0]
    with pytest.raises(ValueError, match="out shares memory with q"):
        pyoptc.crba(solo, M.reshape(-1)[: solo.nq], out=M)
    with pytest.raises(ValueError, match=r"out\[2\] shares memory with q"):
        big = np.empty((N, solo.nv, solo.nv))
        view = big.reshape(-1)
        view[: q.size] = q.reshape(-1)
        q_in = view[: q.size].reshape(q.shape)
        pyoptc.aba_derivatives(solo, q_in, v, a, out=(np.empty_like(big), np.empty_like(big), big))
    # a copied input (another dtype) cannot be overwritten: allowed
    v32 = v.astype(np.float32)
    assert np.array_equal(pyoptc.rnea(solo, q, v32, a, out=np.empty((N, solo.nv))), pyoptc.rnea(solo, q, v32, a))


def test_threads_into_distinct_outs_give_serial_results(solo):
    q, v, a = states(solo, 40, seed=3)
    serial = [(pyoptc.crba(solo, q[i::4]), pyoptc.aba_derivatives(solo, q[i::4], v[i::4], a[i::4])) for i in range(4)]
    outs = [(np.empty((10, solo.nv, solo.nv)), tuple(np.empty((10, solo.nv, solo.nv)) for _ in range(3))) for _ in range(4)]
    errors = []

    def work(i):
        try:
            for _ in range(20):
                pyoptc.crba(solo, q[i::4], out=outs[i][0])
                pyoptc.aba_derivatives(solo, q[i::4], v[i::4], a[i::4], out=outs[i][1])
        except Exception as e:  # noqa: BLE001 (reported below)
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    for (M, ders), (M_out, ders_out) in zip(serial, outs):
        assert np.array_equal(M, M_out)
        for x, y in zip(ders, ders_out):
            assert np.array_equal(x, y)


def test_new_derivative_results_are_separate_contiguous_arrays(solo):
    """Fresh results of a batch are views of one allocation (one block instead of K, so that a large
    batch does not page-fault on every call): each must still be its own C-contiguous, writeable
    float64 array, sharing no memory with the others, and outlive the rest of the tuple."""
    q, v, a = states(solo, 7, seed=5)
    results = pyoptc.aba_derivatives(solo, q, v, a)
    for x in results:
        assert x.shape == (7, solo.nv, solo.nv) and x.dtype == np.float64
        assert x.flags["C_CONTIGUOUS"] and x.flags["WRITEABLE"] and x.flags["ALIGNED"]
    assert not any(np.shares_memory(x, y) for i, x in enumerate(results) for y in results[i + 1:])
    da_dtau = results[2].copy()
    kept = results[2]
    del results
    assert np.array_equal(kept, da_dtau)
    dq, dv = pyoptc.rnea_derivatives(solo, q, v, a)
    dq[:] = 0.0  # (writing one leaves the other intact)
    assert np.array_equal(dv, pyoptc.rnea_derivatives(solo, q, v, a)[1])
