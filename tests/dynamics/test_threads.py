"""Threads: one model shared by many threads (rnea, aba, batched and mixed calls) gives the serial
results bit for bit, models load concurrently, and an error in one thread does not poison the
others.
"""
from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import pyoptc
from robots import DATA
from urdfs import chain_urdf


N_THREADS = 8


@pytest.fixture(scope="module")
def mid_model():
    return pyoptc.Model.from_urdf(chain_urdf(60))


def _states(m, n, seed):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-1, 1, (n, m.nq)), rng.uniform(-1, 1, (n, m.nv)),
            rng.uniform(-1, 1, (n, m.nv)))


def test_threads_one_model_rnea_aba(mid_model):
    m = mid_model
    per = 40
    states = [_states(m, per, seed) for seed in range(N_THREADS)]
    expect = []
    for Q, V, A in states:
        taus = [np.array(pyoptc.rnea(m, Q[i], V[i], A[i])) for i in range(per)]
        accs = [np.array(pyoptc.aba(m, Q[i], V[i], taus[i])) for i in range(per)]
        expect.append((taus, accs))
    barrier = threading.Barrier(N_THREADS)

    def work(t):
        barrier.wait(timeout=30)
        Q, V, A = states[t]
        out = []
        for _ in range(3):
            taus = [np.array(pyoptc.rnea(m, Q[i], V[i], A[i])) for i in range(per)]
            accs = [np.array(pyoptc.aba(m, Q[i], V[i], taus[i])) for i in range(per)]
            out.append((taus, accs))
        return out

    with ThreadPoolExecutor(max_workers=N_THREADS) as ex:
        results = list(ex.map(work, range(N_THREADS)))
    for t in range(N_THREADS):
        for taus, accs in results[t]:
            for i in range(per):
                np.testing.assert_array_equal(taus[i], expect[t][0][i])
                np.testing.assert_array_equal(accs[i], expect[t][1][i])


def test_threads_one_model_batched_and_mixed(mid_model):
    """Batched calls (GIL released) racing with 1-D calls, crba and frame queries."""
    m = mid_model
    states = [_states(m, 64, 100 + seed) for seed in range(N_THREADS)]
    seq = []
    for Q, V, A in states:
        seq.append((np.array(pyoptc.rnea(m, Q, V, A)), np.array(pyoptc.crba(m, Q[:8])),
                    np.array(pyoptc.frame_jacobian(m, Q[0], "l60")),
                    np.array(pyoptc.frame_pose(m, Q[1], "l30")),
                    np.array(pyoptc.nonlinear_effects(m, Q, V))))
    barrier = threading.Barrier(N_THREADS)

    def work(t):
        barrier.wait(timeout=30)
        Q, V, A = states[t]
        outs = []
        for _ in range(3):
            if t % 2 == 0:
                tau = np.array(pyoptc.rnea(m, Q, V, A))
            else:
                tau = np.array([pyoptc.rnea(m, Q[i], V[i], A[i]) for i in range(len(Q))])
            outs.append((tau, np.array(pyoptc.crba(m, Q[:8])),
                         np.array(pyoptc.frame_jacobian(m, Q[0], "l60")),
                         np.array(pyoptc.frame_pose(m, Q[1], "l30")),
                         np.array(pyoptc.nonlinear_effects(m, Q, V))))
        return outs

    with ThreadPoolExecutor(max_workers=N_THREADS) as ex:
        results = list(ex.map(work, range(N_THREADS)))
    for t in range(N_THREADS):
        for out in results[t]:
            for got, want in zip(out, seq[t]):
                np.testing.assert_array_equal(got, want)


def test_threads_loading_models_concurrently():
    xml = (DATA / "odd_tree.urdf").read_text()
    ref = pyoptc.Model.from_urdf(xml)
    q = np.linspace(-0.5, 0.5, ref.nq)
    want = np.array(pyoptc.rnea(ref, q, q, q))
    barrier = threading.Barrier(N_THREADS)

    def work(_):
        barrier.wait(timeout=30)
        out = []
        for _ in range(10):
            m = pyoptc.Model.from_urdf(xml)
            out.append(np.array(pyoptc.rnea(m, q, q, q)))
        return out

    with ThreadPoolExecutor(max_workers=N_THREADS) as ex:
        for outs in ex.map(work, range(N_THREADS)):
            for got in outs:
                np.testing.assert_array_equal(got, want)


def test_threads_errors_do_not_poison_other_threads(mid_model):
    """Threads raising ValueError interleaved with threads computing."""
    m = mid_model
    Q, V, A = _states(m, 20, 7)
    want = [np.array(pyoptc.rnea(m, Q[i], V[i], A[i])) for i in range(20)]
    barrier = threading.Barrier(N_THREADS)

    def work(t):
        barrier.wait(timeout=30)
        if t % 2:
            n_err = 0
            for i in range(50):
                try:
                    pyoptc.rnea(m, np.zeros(3), V[0], A[0])
                except ValueError:
                    n_err += 1
            return n_err
        return [np.array(pyoptc.rnea(m, Q[i], V[i], A[i])) for i in range(20)]

    with ThreadPoolExecutor(max_workers=N_THREADS) as ex:
        res = list(ex.map(work, range(N_THREADS)))
    for t, r in enumerate(res):
        if t % 2:
            assert r == 50
        else:
            for got, w in zip(r, want):
                np.testing.assert_array_equal(got, w)


def test_eight_threads_on_one_model_give_the_serial_results(panda, rng):
    N = 400
    q, v, x = rng.normal(size=(N, panda.nq)), rng.normal(size=(N, panda.nv)), rng.normal(size=(N, panda.nv))
    calls = {
        "rnea": lambda: pyoptc.rnea(panda, q, v, x, fext={"panda_hand": np.ones(6)}),
        "aba": lambda: pyoptc.aba(panda, q, v, x),
        "crba": lambda: pyoptc.crba(panda, q),
        "simulate_batch": lambda: pyoptc.simulate_batch(panda, q[:40], dt=1e-3, steps=5, threads=2).q,
    }
    serial = {name: f() for name, f in calls.items()}
    barrier = threading.Barrier(8)

    def worker(k):
        barrier.wait()
        return {name: calls[name]() for name in (list(calls) * 3)[k % 4:k % 4 + 4]}

    with ThreadPoolExecutor(8) as pool:
        for result in pool.map(worker, range(8)):
            for name, value in result.items():
                np.testing.assert_array_equal(value, serial[name])
