"""Speed of rnea_derivatives / aba_derivatives against Pinocchio, as ratios in one run (not a test).

    benchmarks/build_pin_reference.sh derivatives "$PWD/.venv" /tmp/pin_derivatives_bench   # once, minutes (absolute venv path: it is the rpath)
    .venv/bin/python benchmarks/bench_derivatives.py [--pin-bench /tmp/pin_derivatives_bench]

Per robot and algorithm: a single Python call vs pin.computeRNEADerivatives /
pin.computeABADerivatives (Python call, same states); the batched pyoptc call (100 states, GIL
released) per state vs Pinocchio's C++ per call (benchmarks/pin_derivatives_bench.cpp). (100, not
1000: 1000 states of Talos fill 35 MB of fresh output pages per call, which times the memory
system, 1.5x slower per state, not the algorithm.) The last column: the same batch written into one
preallocated tuple of outputs reused across calls (out=), as Pinocchio's C++ reuses its Data.
Target: ratios <= 1.0.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin
from timing import best_time

import pyoptc

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from oracles import robot_pair  # noqa: E402

ROBOTS = ["ur5", "panda", "solo12", "talos"]
BATCH = 100


def pin_cpp_times(pm, binary):
    """(rnea_derivatives, aba_derivatives) seconds per call in Pinocchio's C++, or NaN without the binary."""
    if not os.path.exists(binary):
        return np.nan, np.nan
    with tempfile.NamedTemporaryFile(suffix=".txt") as f:
        pm.saveToText(f.name)
        out = subprocess.run([binary, f.name, "20000"], capture_output=True, text=True).stdout
    return tuple(float(out.split(f"{k}_us=")[1].split()[0]) * 1e-6 for k in ("rnea_derivatives", "aba_derivatives"))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pin-bench", default="/tmp/pin_derivatives_bench",
                    help="binary from benchmarks/build_pin_reference.sh derivatives")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    print(f"{'robot':6s} {'nv':>3s} {'algorithm':16s} | {'pyoptc us':>9s} {'pin py us':>9s} {'ratio':>5s} | "
          f"{'batch us/st':>11s} {'pin C++ us':>10s} {'ratio':>5s} | {'out= reused':>11s} {'ratio':>5s}")
    for name in ROBOTS:
        pair = robot_pair(name)
        model, pm, pd = pair.model, pair.pin, pair.data
        n = 1000
        Q = np.array([pair.random_q(rng) for _ in range(n)])
        V, A = rng.normal(size=(n, model.nv)), rng.normal(size=(n, model.nv))
        Qp = np.array([pair.q_to_pin(q) for q in Q])
        Vp, Ap = np.array([pair.v_to_pin(v) for v in V]), np.array([pair.v_to_pin(a) for a in A])
        # same values first (else the timing means nothing)
        ours, theirs = pyoptc.aba_derivatives(model, Q[0], V[0], A[0]), pin.computeABADerivatives(pm, pd, Qp[0], Vp[0], Ap[0])
        for x, y in zip(ours, theirs):
            assert np.allclose(x, pair.v_from_pin(y, axes=(0, 1)), rtol=1e-8, atol=1e-8), "differs from Pinocchio"
        cpp = pin_cpp_times(pm, args.pin_bench)
        state = {"i": 0}

        def nxt():
            state["i"] = (state["i"] + 1) % n
            return state["i"]

        bufs = [tuple(np.empty((BATCH, model.nv, model.nv)) for _ in range(m)) for m in (2, 3)]
        for k, (ours_f, pin_f) in enumerate([(pyoptc.rnea_derivatives, pin.computeRNEADerivatives),
                                             (pyoptc.aba_derivatives, pin.computeABADerivatives)]):
            t_ours = best_time(lambda: ours_f(model, Q[nxt()], V[state["i"]], A[state["i"]]))
            t_pin = best_time(lambda: pin_f(pm, pd, Qp[nxt()], Vp[state["i"]], Ap[state["i"]]))
            t_batch = best_time(lambda: ours_f(model, Q[:BATCH], V[:BATCH], A[:BATCH]), number=50) / BATCH
            t_reused = best_time(lambda: ours_f(model, Q[:BATCH], V[:BATCH], A[:BATCH], out=bufs[k]),
                                 number=50) / BATCH
            print(f"{name:6s} {model.nv:3d} {ours_f.__name__:16s} | {t_ours * 1e6:9.2f} {t_pin * 1e6:9.2f} "
                  f"{t_ours / t_pin:5.2f} | {t_batch * 1e6:11.3f} {cpp[k] * 1e6:10.3f} {t_batch / cpp[k]:5.2f} | "
                  f"{t_reused * 1e6:11.3f} {t_reused / cpp[k]:5.2f}")


if __name__ == "__main__":
    main()
