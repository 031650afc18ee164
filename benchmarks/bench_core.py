"""C++ core speed against Pinocchio, as ratios measured in one run (not a test).

    .venv/bin/python benchmarks/bench_core.py [--pin-bench /tmp/pin_bench] [--rounds 12]

1. Single Python calls: pyoptc.rnea / aba / crba vs pin.rnea / aba / crba (same states).
2. Batched pyoptc calls (N states, GIL released) per state vs Pinocchio's C++ per-call time,
   from the pin_bench program of ../shared/bench (built with build_pin_bench.sh), on the model
   saved with saveToText (floating base: pin.JointModelFreeFlyer()).
3. The same batched calls writing into one preallocated output reused across calls (out=), as
   pin_bench reuses its Data: no fresh pages per call.
4. Batches of 10 states into one reused out=: the output stays in the cache, as pin_bench's M.
5. Pinocchio doing the batch's job in C++ (benchmarks/pin_batch_bench.cpp, built with
   `benchmarks/build_pin_reference.sh batch "$PWD/.venv" /tmp/pin_batch_bench`): each of 200 states'
   results copied into one reused batch output (M made full from Pinocchio's upper triangle), against
   3. Both then write the output to memory.
Batches are 200 states a call: crba's output (N, nv, nv) is 20 kB a state on Talos, so the batch's
output outgrows the caches as N grows (per state, out= reused: 3.0 us at N = 10, 4.0 at 200, 5.1 at
1000): the cost is writing the output to memory, not allocating it, while pin_bench rewrites one
cache-resident M.
On a shared machine each figure is the best of `rounds` alternating measurements (pyoptc, then
pin_bench, then again), so both sides see the same moments of the machine's load.
Targets: single calls <= 1.0; batched per state <= 0.8 x Pinocchio C++.
Columns: batch = batched, new output array; out= reused = batched, out= reused; 10 states = 4;
pin batch = 5 (its ratio: out= reused against it).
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
from robots import ROBOTS_DIR, URDFS  # noqa: E402

ROBOTS = {name: URDFS[key] for name, key in  # name: (URDF in example-robot-data, floating base)
          [("ur5", "ur5"), ("panda", "panda"), ("solo12", "solo12"), ("talos", "talos_full"), ("romeo", "romeo"),
           ("icub", "icub")]}
ALGOS = ("rnea", "aba", "crba")


def states(model: pyoptc.Model, pm, n: int, rng):
    """n random states as (pyoptc q, pin q, v, a); the robots here have no continuous joints."""
    q = rng.uniform(-1, 1, (n, model.nq))
    if model.floating_base:
        q[:, 3:7] /= np.linalg.norm(q[:, 3:7], axis=1, keepdims=True)
    assert pm.nq == model.nq
    perm = [pm.joints[pm.getJointId(name)].idx_q for name in model.joint_names]
    qp = q.copy()
    qp[:, perm] = q[:, model.idx_q]
    return q, qp, rng.normal(size=(n, model.nv)), rng.normal(size=(n, model.nv))


def pin_cpp_us(binary: str, model_txt: str, *args: int) -> dict:
    """Pinocchio C++ microseconds per call {algo: us} from one run of a reference (pin_bench: best of
    its 5 rounds of `calls`; pin_batch_bench: per state, best of `rounds` batches of `states`)."""
    out = subprocess.run([binary, model_txt, *map(str, args)], capture_output=True, text=True, check=True).stdout
    return {k.split("_")[0]: float(x) for k, x in (w.split("=") for w in out.split() if "_us=" in w)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pin-bench", default="/tmp/pin_bench", help="binary from ../shared/bench/build_pin_bench.sh")
    ap.add_argument("--rounds", type=int, default=12, help="alternating measurements; the best of each is kept")
    ap.add_argument("--robots", default=",".join(ROBOTS), help="comma-separated subset of " + ",".join(ROBOTS))
    ap.add_argument("--pin-batch-bench", default="/tmp/pin_batch_bench",
                    help="binary from benchmarks/build_pin_reference.sh batch (optional)")
    args = ap.parse_args()
    have_cpp = os.path.exists(args.pin_bench)
    have_batch = os.path.exists(args.pin_batch_bench)
    if not have_cpp:
        print(f"pin_bench not found at {args.pin_bench}: no C++ reference (build it with ../shared/bench/build_pin_bench.sh)")
    rng = np.random.default_rng(0)
    rows = []
    for name in args.robots.split(","):
        rel, floating = ROBOTS[name]
        path = str(ROBOTS_DIR / rel)
        model = pyoptc.Model.from_urdf(path, floating_base=floating)
        pm = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer()) if floating else pin.buildModelFromUrdf(path)
        pd = pm.createData()
        q, qp, v, a = states(model, pm, 1000, rng)
        i = 0  # single states in the same order for both (the first of the 1000)
        single = {
            "rnea": (lambda: pyoptc.rnea(model, q[i], v[i], a[i]), lambda: pin.rnea(pm, pd, qp[i], v[i], a[i])),
            "aba": (lambda: pyoptc.aba(model, q[i], v[i], a[i]), lambda: pin.aba(pm, pd, qp[i], v[i], a[i])),
            "crba": (lambda: pyoptc.crba(model, q[i]), lambda: pin.crba(pm, pd, qp[i])),
        }
        batched = {
            "rnea": lambda: pyoptc.rnea(model, q[:200], v[:200], a[:200]),
            "aba": lambda: pyoptc.aba(model, q[:200], v[:200], a[:200]),
            "crba": lambda: pyoptc.crba(model, q[:200]),
        }
        buf = {"rnea": np.empty((200, model.nv)), "aba": np.empty((200, model.nv)),
               "crba": np.empty((200, model.nv, model.nv))}
        reused = {
            "rnea": lambda: pyoptc.rnea(model, q[:200], v[:200], a[:200], out=buf["rnea"]),
            "aba": lambda: pyoptc.aba(model, q[:200], v[:200], a[:200], out=buf["aba"]),
            "crba": lambda: pyoptc.crba(model, q[:200], out=buf["crba"]),
        }
        small_buf = {algo: np.empty((10,) + b.shape[1:]) for algo, b in buf.items()}
        small = {  # 10 states, out= reused: the output stays in the cache, as pin_bench's Data
            "rnea": lambda: pyoptc.rnea(model, q[:10], v[:10], a[:10], out=small_buf["rnea"]),
            "aba": lambda: pyoptc.aba(model, q[:10], v[:10], a[:10], out=small_buf["aba"]),
            "crba": lambda: pyoptc.crba(model, q[:10], out=small_buf["crba"]),
        }
        SERIES = ("ours", "pin", "batch", "reused", "small", "cpp", "cpp_batch")
        best = {key: np.inf for key in [(s, algo) for s in SERIES for algo in ALGOS]}
        with tempfile.TemporaryDirectory() as tmp:
            txt = os.path.join(tmp, f"{name}.txt")
            pm.saveToText(txt)
            for _ in range(args.rounds):
                for algo in ALGOS:
                    ours, theirs = single[algo]
                    best["ours", algo] = min(best["ours", algo], best_time(ours, number=300))
                    best["pin", algo] = min(best["pin", algo], best_time(theirs, number=300))
                    best["batch", algo] = min(best["batch", algo], best_time(batched[algo], number=1) / 200)
                    best["reused", algo] = min(best["reused", algo], best_time(reused[algo], number=1) / 200)
                    best["small", algo] = min(best["small", algo], best_time(small[algo], number=20) / 10)
                if have_cpp:  # 300 calls a round: short rounds (as ours), the likelier to run undisturbed
                    for algo, us in pin_cpp_us(args.pin_bench, txt, 300).items():
                        best["cpp", algo] = min(best["cpp", algo], us * 1e-6)
                if have_batch:  # 200 states, one round
                    for algo, us in pin_cpp_us(args.pin_batch_bench, txt, 200, 1).items():
                        best["cpp_batch", algo] = min(best["cpp_batch", algo], us * 1e-6)
        rows += [(name, model.nv, algo, *(best[s, algo] for s in SERIES)) for algo in ALGOS]
    print(f"{'robot':7s} {'nv':>3s} {'algo':5s} {'pyoptc us':>10s} {'pin us':>8s} {'ratio':>6s} | "
          f"{'batch us/state':>14s} {'pin C++ us':>10s} {'ratio':>6s} | {'out= reused us':>14s} {'ratio':>6s} | "
          f"{'10 states us':>12s} {'ratio':>6s} | {'pin batch us':>12s} {'ratio':>6s}")
    for name, nv, algo, t_ours, t_pin, t_batch, t_reused, t_small, t_cpp, t_cpp_batch in rows:
        print(f"{name:7s} {nv:3d} {algo:5s} {t_ours * 1e6:10.2f} {t_pin * 1e6:8.2f} {t_ours / t_pin:6.2f} | "
              f"{t_batch * 1e6:14.3f} {t_cpp * 1e6:10.3f} {t_batch / t_cpp:6.2f} | "
              f"{t_reused * 1e6:14.3f} {t_reused / t_cpp:6.2f} | {t_small * 1e6:12.3f} {t_small / t_cpp:6.2f} | "
              + (f"{t_cpp_batch * 1e6:12.3f} {t_reused / t_cpp_batch:6.2f}" if np.isfinite(t_cpp_batch) else f"{'-':>12s}"))


if __name__ == "__main__":
    main()
