"""RNEA and ABA time against the number of bodies n (chains and random trees), not a test.

    .venv/bin/python benchmarks/bench_scale.py [--sizes 100 200 500 1000 2000 5000] [--repeat 20]
                                               [--long-chain 200000]

Both algorithms are O(n): the fitted exponent p of time ~ n^p (least squares on log-log)
should be close to 1. It is also fitted below and above n = 1000, where the per-thread workspace
and the model (about 1 kB per body) outgrow the core's L2 cache: the step between the two
ranges is the memory hierarchy, not the algorithm. Times are per call (batched calls of `--batch` states, GIL released,
divided by the batch size, so the Python call overhead does not flatten small n). Also loads
the chain URDF of the largest n (and, with --long-chain N, of an N-link chain: 200k links
overflowed the main thread's stack before urdfdom's tree was released iteratively) and reports
the load time.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

import pyoptc


def chain(n):
    s = ['<robot name="chain"><link name="base"/>']
    for i in range(1, n + 1):
        s.append(f'<link name="l{i}"><inertial><origin xyz="0 0 0.05"/><mass value="1"/>'
                 '<inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>'
                 f'<joint name="j{i}" type="continuous"><parent link="{"base" if i == 1 else f"l{i-1}"}"/>'
                 f'<child link="l{i}"/><origin xyz="0 0 0.1"/><axis xyz="{i % 2} {1 - i % 2} 0"/></joint>')
    return "".join(s) + "</robot>"


def random_tree(n, rng):
    b = pyoptc.ModelBuilder()
    names = ["base"]
    for i in range(n):
        b.add_link(f"b{i}", parent=names[rng.integers(len(names))], joint="revolute", axis=rng.normal(size=3),
                   xyz=rng.normal(size=3) * 0.1, rpy=rng.normal(size=3), mass=rng.uniform(0.1, 2),
                   com=rng.normal(size=3) * 0.05, inertia=np.diag(rng.uniform(0.01, 0.02, 3)))
        names.append(f"b{i}")
    return b.build()


def per_call(f, repeat):
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t)
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[100, 200, 500, 1000, 2000, 5000])
    parser.add_argument("--repeat", type=int, default=10)
    parser.add_argument("--batch", type=int, default=20)
    parser.add_argument("--long-chain", type=int, default=0, help="also load a chain URDF of this many links")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print(f"{'kind':<6} {'n':>6} {'rnea [us]':>11} {'aba [us]':>11}")
    for kind in ["chain", "tree"]:
        times = {"rnea": [], "aba": []}
        for n in args.sizes:
            m = pyoptc.Model.from_urdf(chain(n)) if kind == "chain" else random_tree(n, rng)
            B = args.batch
            q, v, a = (rng.normal(size=(B, m.nv)) * 0.1 for _ in range(3))
            tau = pyoptc.rnea(m, q, v, a)
            times["rnea"].append(per_call(lambda: pyoptc.rnea(m, q, v, a), args.repeat) / B)
            times["aba"].append(per_call(lambda: pyoptc.aba(m, q, v, tau), args.repeat) / B)
            print(f"{kind:<6} {n:>6} {times['rnea'][-1] * 1e6:>11.1f} {times['aba'][-1] * 1e6:>11.1f}")
        sizes = np.array(args.sizes)
        for name, t in times.items():
            t = np.array(t)
            fits = [(sizes[0], sizes[-1])] + [(lo, hi) for lo, hi in [(sizes[0], 1000), (1000, sizes[-1])]
                                              if np.sum((sizes >= lo) & (sizes <= hi)) >= 2 and (lo, hi) != (sizes[0], sizes[-1])]
            parts = []
            for lo, hi in fits:
                sel = (sizes >= lo) & (sizes <= hi)
                parts.append(f"n^{np.polyfit(np.log(sizes[sel]), np.log(t[sel]), 1)[0]:.3f} for n = {lo}..{hi}")
            print(f"{kind}: {name} time ~ " + ", ".join(parts))
    for n in [args.sizes[-1]] + ([args.long_chain] if args.long_chain else []):
        xml = chain(n)
        t = time.perf_counter()
        m = pyoptc.Model.from_urdf(xml)
        load = time.perf_counter() - t
        q = np.full(m.nq, 0.01)
        finite = bool(np.all(np.isfinite(pyoptc.aba(m, q, q, pyoptc.rnea(m, q, q, q)))))
        print(f"load: chain URDF of {n} links ({len(xml) / 1e6:.2f} MB) in {load:.2f} s; rnea/aba finite: {finite}")


if __name__ == "__main__":
    main()
