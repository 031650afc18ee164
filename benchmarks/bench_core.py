"""C++ core speed against Pinocchio, as ratios measured in one run (not a test).

    .venv/bin/python benchmarks/bench_core.py [--pin-bench /tmp/pin_bench]

1. Single Python calls: pyoptc.rnea / aba / crba vs pin.rnea / aba / crba (same states).
2. Batched pyoptc calls (N states, GIL released) per state vs Pinocchio's C++ per-call time,
   from the pin_bench program of ../shared/bench (built with build_pin_bench.sh).
Target: every ratio <= 1.0.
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
from conftest import ROBOTS_DIR  # noqa: E402

ROBOTS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", False),
    "panda": ("panda_description/urdf/panda.urdf", False),
    "talos": ("talos_data/robots/talos_reduced.urdf", True),
}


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


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pin-bench", default="/tmp/pin_bench", help="binary from ../shared/bench/build_pin_bench.sh")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    print(f"{'robot':8s} {'algo':5s} {'pyoptc us':>10s} {'pin us':>8s} {'ratio':>6s} | "
          f"{'batch us/state':>14s} {'pin C++ us':>10s} {'ratio':>6s}")
    for name, (rel, floating) in ROBOTS.items():
        path = str(ROBOTS_DIR / rel)
        model = pyoptc.Model.from_urdf(path, floating_base=floating)
        pm = pin.buildModelFromUrdf(path, pin.JointModelFreeFlyer()) if floating else pin.buildModelFromUrdf(path)
        pd = pm.createData()
        q, qp, v, a = states(model, pm, 1000, rng)
        cpp = {}
        if os.path.exists(args.pin_bench):
            with tempfile.NamedTemporaryFile(suffix=".txt") as f:
                pm.saveToText(f.name)
                out = subprocess.run([args.pin_bench, f.name, "200000"], capture_output=True, text=True).stdout
            cpp = {k.split("_")[0]: float(x) for k, x in (w.split("=") for w in out.split() if "_us=" in w)}
        # Single states in the same order for both (index i cycles through the 1000).
        i = 0
        single = {
            "rnea": (lambda: pyoptc.rnea(model, q[i], v[i], a[i]), lambda: pin.rnea(pm, pd, qp[i], v[i], a[i])),
            "aba": (lambda: pyoptc.aba(model, q[i], v[i], a[i]), lambda: pin.aba(pm, pd, qp[i], v[i], a[i])),
            "crba": (lambda: pyoptc.crba(model, q[i]), lambda: pin.crba(pm, pd, qp[i])),
        }
        batched = {
            "rnea": lambda: pyoptc.rnea(model, q, v, a),
            "aba": lambda: pyoptc.aba(model, q, v, a),
            "crba": lambda: pyoptc.crba(model, q),
        }
        for algo, (ours, theirs) in single.items():
            t_ours, t_pin = best_time(ours), best_time(theirs)
            t_batch = best_time(batched[algo], number=20) / len(q)
            ref = cpp.get(algo, np.nan) * 1e-6
            print(f"{name:8s} {algo:5s} {t_ours * 1e6:10.2f} {t_pin * 1e6:8.2f} {t_ours / t_pin:6.2f} | "
                  f"{t_batch * 1e6:14.3f} {ref * 1e6:10.3f} {t_batch / ref:6.2f}")


if __name__ == "__main__":
    main()
