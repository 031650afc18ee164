"""Speed of the structure-of-dynamics functions against Pinocchio, as ratios in one run (not a test).

    .venv/bin/python benchmarks/bench_analysis.py [--pin-bench /tmp/pin_coriolis_bench]

1. coriolis_matrix: single Python call vs pin.computeCoriolisMatrix (Python call, same states);
   batched pyoptc call (N states, GIL released) per state vs Pinocchio's C++ computeCoriolisMatrix
   per call (benchmarks/pin_coriolis_bench.cpp, built with benchmarks/build_pin_reference.sh coriolis).
2. operational_space (full 6-row task at the end effector) vs the equivalent Pinocchio sequence
   in Python: crba + computeGeneralizedGravity + computeCoriolisMatrix + frame Jacobian + frame
   classical acceleration at a = 0, then Cholesky and the products with numpy.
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

ROBOTS = {"ur5": "tool0", "panda": "panda_hand", "talos": "gripper_left_base_link"}
LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def pin_operational_space(pm, pd, fid, q, v):
    """Mx, Vx, Gx, J, Jdot_v the Pinocchio way (same formulas as pyoptc.operational_space)."""
    M = pin.crba(pm, pd, q)
    M = np.triu(M) + np.triu(M, 1).T
    g = pin.computeGeneralizedGravity(pm, pd, q)
    Cv = pin.computeCoriolisMatrix(pm, pd, q, v) @ v
    pin.forwardKinematics(pm, pd, q, v, np.zeros(pm.nv))
    pin.computeJointJacobians(pm, pd, q)
    pin.updateFramePlacements(pm, pd)
    J = pin.getFrameJacobian(pm, pd, fid, LWA)
    Jdv = pin.getFrameClassicalAcceleration(pm, pd, fid, LWA).vector
    L = np.linalg.cholesky(M)
    X = np.linalg.solve(L, J.T)  # (numpy has no triangular solve)
    Lam = np.linalg.inv(X.T @ X)  # 6 x 6
    JbarT = Lam @ np.linalg.solve(L.T, X).T
    return Lam, JbarT @ Cv - Lam @ Jdv, JbarT @ g, J, Jdv


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pin-bench", default="/tmp/pin_coriolis_bench",
                    help="binary from benchmarks/build_pin_reference.sh coriolis")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    print(f"{'robot':6s} {'nv':>3s} | coriolis_matrix: {'pyoptc us':>9s} {'pin us':>7s} {'ratio':>5s} | "
          f"{'batch us/st':>11s} {'pin C++ us':>10s} {'ratio':>5s} | operational_space: {'pyoptc us':>9s} "
          f"{'pin seq us':>10s} {'ratio':>5s}")
    for name, frame in ROBOTS.items():
        pair = robot_pair(name)
        model, pm, pd = pair.model, pair.pin, pair.data
        n = 1000
        Q = np.array([pair.random_q(rng) for _ in range(n)])
        V = rng.normal(size=(n, model.nv))
        Qp = np.array([pair.q_to_pin(q) for q in Q])
        Vp = np.array([pair.v_to_pin(v) for v in V])
        cpp = np.nan
        if os.path.exists(args.pin_bench):
            with tempfile.NamedTemporaryFile(suffix=".txt") as f:
                pm.saveToText(f.name)
                out = subprocess.run([args.pin_bench, f.name, "100000"], capture_output=True, text=True).stdout
            cpp = float(out.split("coriolis_us=")[1].split()[0]) * 1e-6
        state = {"i": 0}

        def nxt():
            state["i"] = (state["i"] + 1) % n
            return state["i"]

        t_ours = best_time(lambda: pyoptc.coriolis_matrix(model, Q[nxt()], V[state["i"]]))
        t_pin = best_time(lambda: pin.computeCoriolisMatrix(pm, pd, Qp[nxt()], Vp[state["i"]]))
        t_batch = best_time(lambda: pyoptc.coriolis_matrix(model, Q, V), number=10) / n
        fid = pair.frame_id(frame)
        regular = []  # operational_space refuses near-singular states: time on the others
        for k in range(n):
            try:
                pyoptc.operational_space(model, Q[k], V[k], frame)
                regular.append(k)
            except ValueError:
                pass
        Qr, Vr, Qpr, Vpr = Q[regular], V[regular], Qp[regular], Vp[regular]
        m = len(regular)
        state["i"] = 0

        def nxt_regular():
            state["i"] = (state["i"] + 1) % m
            return state["i"]

        # same values first (else the timing means nothing)
        ours = pyoptc.operational_space(model, Qr[0], Vr[0], frame)
        theirs = pin_operational_space(pm, pd, fid, Qpr[0], Vpr[0])
        assert np.allclose(ours.Mx, theirs[0], rtol=1e-8, atol=1e-10), "operational_space differs from Pinocchio"
        t_os = best_time(lambda: pyoptc.operational_space(model, Qr[nxt_regular()], Vr[state["i"]], frame), number=300)
        t_pos = best_time(lambda: pin_operational_space(pm, pd, fid, Qpr[nxt_regular()], Vpr[state["i"]]), number=300)
        print(f"{name:6s} {model.nv:3d} | {'':16s} {t_ours * 1e6:9.2f} {t_pin * 1e6:7.2f} {t_ours / t_pin:5.2f} | "
              f"{t_batch * 1e6:11.3f} {cpp * 1e6:10.3f} {t_batch / cpp:5.2f} | {'':18s} {t_os * 1e6:9.2f} "
              f"{t_pos * 1e6:10.2f} {t_os / t_pos:5.2f}")


if __name__ == "__main__":
    main()
