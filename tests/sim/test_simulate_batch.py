"""pyoptc.simulate_batch: many rollouts in one call (a leading batch axis) equal the single rollouts
(initial states, torque sequences, a controller), the GIL is released and several Python threads
may simulate at once, zero rollouts give empty arrays, the first failing rollout is named, it
survives when threads cannot be created, and its peak memory is about its output.
"""
from __future__ import annotations

import os
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import pyoptc
from isolation import run_python
from pyoptc.control import PDGravity
from robots import Q_PANDA


def test_batch_of_initial_states_equals_single_rollouts(panda7, rng):
    B, steps = 4, 80
    Q0 = Q_PANDA + 0.3 * rng.normal(size=(B, 7))
    V0 = rng.normal(size=(B, 7))
    tau = rng.normal(size=(steps, 7))
    for method in ("rk4", "dopri5"):
        batch = pyoptc.simulate_batch(panda7, Q0, V0, dt=1e-3, steps=steps, torque=tau, method=method)
        assert batch.q.shape == (B, steps + 1, 7) and batch.energy.shape == (B, steps + 1)
        assert batch.t.shape == (steps + 1,)
        for b in range(B):
            single = pyoptc.simulate(panda7, Q0[b], V0[b], dt=1e-3, steps=steps, torque=tau, method=method)
            for name in ("q", "v", "a", "tau", "energy"):
                np.testing.assert_array_equal(getattr(batch, name)[b], getattr(single, name), err_msg=name)
    # a shared v0 (1-D) with batched q0; one thread vs two give the same numbers
    one = pyoptc.simulate_batch(panda7, Q0, V0[0], dt=1e-3, steps=steps, threads=1)
    two = pyoptc.simulate_batch(panda7, Q0, V0[0], dt=1e-3, steps=steps, threads=2)
    np.testing.assert_array_equal(one.q, two.q)
    np.testing.assert_array_equal(one.q[2], pyoptc.simulate(panda7, Q0[2], V0[0], dt=1e-3, steps=steps).q)


def test_batch_of_torque_sequences_equals_single_rollouts(panda7, rng):
    B, steps = 5, 50
    tau = rng.normal(size=(B, steps, 7)) * 3
    for interpolation in ("zoh", "linear"):
        batch = pyoptc.simulate_batch(panda7, Q_PANDA, np.zeros(7), dt=1e-3, steps=steps, torque=tau,
                                      interpolation=interpolation)
        assert batch.q.shape == (B, steps + 1, 7)
        for b in range(B):
            single = pyoptc.simulate(panda7, Q_PANDA, np.zeros(7), dt=1e-3, steps=steps, torque=tau[b],
                                     interpolation=interpolation)
            np.testing.assert_array_equal(batch.q[b], single.q)
            np.testing.assert_array_equal(batch.tau[b], single.tau)
    # (B, steps, nv) together with B initial states
    Q0 = Q_PANDA + 0.1 * rng.normal(size=(B, 7))
    batch = pyoptc.simulate_batch(panda7, Q0, None, dt=1e-3, steps=steps, torque=tau)
    for b in (0, B - 1):
        np.testing.assert_array_equal(batch.v[b], pyoptc.simulate(panda7, Q0[b], dt=1e-3, steps=steps, torque=tau[b]).v)


def test_batch_with_controller_equals_single(panda7, rng):
    B = 3
    Q0 = Q_PANDA + 0.2 * rng.normal(size=(B, 7))
    ctrl = PDGravity(panda7, Q_PANDA, kp=50.0, kd=5.0)
    batch = pyoptc.simulate_batch(panda7, Q0, dt=1e-3, steps=100, controller=ctrl, threads=2)
    for b in range(B):
        np.testing.assert_array_equal(batch.q[b], pyoptc.simulate(panda7, Q0[b], dt=1e-3, steps=100, controller=ctrl).q)


def test_simulate_batch_releases_the_gil(panda7):
    """While a batch runs on one C++ thread, a pure-Python loop on the main thread keeps running."""
    Q0 = Q_PANDA + 0.1 * np.random.default_rng(3).normal(size=(8, 7))

    done = threading.Event()

    def spin(seconds=None):  # the same loop body for the baseline and during the batch
        n, t0 = 0, time.perf_counter()
        while not done.is_set() and (seconds is None or time.perf_counter() - t0 < seconds):
            n += 1
            time.perf_counter()
        return n, time.perf_counter() - t0

    n, elapsed = spin(0.05)
    baseline = n / elapsed
    def run():
        try:
            # (8000 steps: ~0.17 s on a fast core, where 2000 took 0.049 s, shorter than the 0.05 s required below)
            pyoptc.simulate_batch(panda7, Q0, dt=1e-3, steps=8000, threads=1)
        finally:
            done.set()

    worker = threading.Thread(target=run)
    worker.start()
    n, elapsed = spin()
    worker.join()
    assert elapsed > 0.05
    # held GIL: ~0.3 % of the baseline rate (only switch-interval slices); released: ~50-100 %
    assert n / elapsed > 0.2 * baseline, (n / elapsed, baseline, elapsed)


def test_simulate_from_several_python_threads(panda7, rng):
    """One model shared by threads calling simulate at once (GIL released inside)."""
    Q0 = Q_PANDA + 0.2 * rng.normal(size=(6, 7))
    expected = [pyoptc.simulate(panda7, q, dt=1e-3, steps=300).q for q in Q0]
    with ThreadPoolExecutor(2) as pool:
        got = list(pool.map(lambda q: pyoptc.simulate(panda7, q, dt=1e-3, steps=300).q, Q0))
    for e, g in zip(expected, got):
        np.testing.assert_array_equal(g, e)


def test_simulate_batch_with_zero_rollouts_returns_empty_arrays(arm):
    out = pyoptc.simulate_batch(arm, np.zeros((0, arm.nq)), dt=1e-3, steps=3)
    assert out.q.shape == (0, 4, arm.nq) and out.v.shape == out.a.shape == out.tau.shape == (0, 4, arm.nv)
    assert out.energy.shape == (0, 4)
    np.testing.assert_allclose(out.t, [0, 1e-3, 2e-3, 3e-3], rtol=0, atol=1e-15)


def test_simulate_batch_with_zero_torque_tables_returns_empty_arrays(arm):
    out = pyoptc.simulate_batch(arm, np.zeros(arm.nq), dt=1e-3, steps=3, torque=np.zeros((0, 3, arm.nv)))
    assert out.q.shape == (0, 4, arm.nq) and out.tau.shape == (0, 4, arm.nv)


def test_simulate_batch_rollouts_equal_single_simulations(arm, rng):
    q0, tau = rng.normal(size=(5, arm.nq)), rng.normal(size=(5, 10, arm.nv))
    batch = pyoptc.simulate_batch(arm, q0, dt=1e-3, steps=10, torque=tau, threads=3)
    for b in range(5):
        one = pyoptc.simulate(arm, q0[b], dt=1e-3, steps=10, torque=tau[b])
        for name in ("q", "v", "a", "tau", "energy"):
            np.testing.assert_array_equal(getattr(batch, name)[b], getattr(one, name))


def test_simulate_batch_names_the_first_failing_rollout(arm):
    q0 = np.zeros((6, arm.nq))
    tau = np.zeros((6, 5, arm.nv))
    tau[4] = 1e200  # diverges
    tau[2] = 1e200
    with pytest.raises(ValueError, match="rollout 2: simulation diverged"):
        pyoptc.simulate_batch(arm, q0, dt=1e-3, steps=5, torque=tau, threads=4)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_simulate_batch_names_the_rollout_of_a_non_finite_torque(arm, bad):
    tau = np.zeros((4, 5, arm.nv))
    tau[2, 3, arm.nv - 1] = bad  # (the last entry of a row: the search must reach it)
    with pytest.raises(ValueError, match=r"torque contains a non-finite value \(at rollout 2\)"):
        pyoptc.simulate_batch(arm, np.zeros((4, arm.nq)), dt=1e-3, steps=5, torque=tau)


SANITIZED = "san" in os.environ.get("LD_PRELOAD", "")  # (ASan / TSan reserve terabytes of address space)


@pytest.mark.skipif(SANITIZED, reason="an address-space limit cannot be set under a sanitizer")
def test_simulate_batch_survives_when_threads_cannot_be_created():
    # 2000 threads in 3 GiB of address space: some cannot start; the others do all the work.
    proc = run_python("""
        import resource, numpy as np, pyoptc, pyoptc.models
        m = pyoptc.Model.from_urdf(pyoptc.models.path("two_link_arm"))
        q0 = np.linspace(-1, 1, 2000 * 2).reshape(2000, 2)
        serial = pyoptc.simulate_batch(m, q0, dt=1e-3, steps=10, threads=1)
        resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))
        out = pyoptc.simulate_batch(m, q0, dt=1e-3, steps=10, threads=2000)
        assert np.array_equal(out.q, serial.q) and np.array_equal(out.tau, serial.tau)
        print("survived")
    """)
    assert proc.returncode == 0, proc.stderr
    assert "survived" in proc.stdout


@pytest.mark.skipif(SANITIZED, reason="a sanitizer's allocator changes the memory counted")
def test_simulate_batch_peak_memory_is_about_the_output():
    # Results are written into the returned arrays: the peak is the output plus small change
    # (it was ~3.3x the output with per-rollout buffers copied at the end).
    proc = run_python("""
        import resource, numpy as np, pyoptc, importlib.metadata as md, pathlib
        robots = pathlib.Path(md.distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots"))
        m = pyoptc.Model.from_urdf(str(next(robots.rglob("panda.urdf"))))
        B = 100_000
        q0 = np.zeros((B, m.nq))
        before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
        out = pyoptc.simulate_batch(m, q0, dt=1e-3, steps=1, method="euler", energy=False)
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
        size = sum(getattr(out, k).nbytes for k in ("q", "v", "a", "tau", "energy"))
        print(peak - before, size)
    """)
    assert proc.returncode == 0, proc.stderr
    grown, size = map(int, proc.stdout.split())
    assert grown < 1.3 * size, (grown, size)
