"""Panda point-to-point reach: move the hand to a position with minimum effort.

The Panda URDF from example-robot-data has 7 arm joints and 2 prismatic finger joints; the
fingers are locked at 0 (``locked_joints``), so the problem moves the 7 arm joints. Start at
rest at the "ready" configuration, goal: the origin of frame panda_hand at a given position
(orientation free), at rest after T seconds, URDF position/velocity/effort limits.

    .venv/bin/python examples/ocp_panda_reach.py
    .venv/bin/python examples/ocp_panda_reach.py --target 0.5 -0.3 0.3 --orientation --plot reach.png
"""
from __future__ import annotations

import argparse
import importlib.metadata
import time
from pathlib import Path

import numpy as np

import pyoptc
from pyoptc.ocp import Problem

READY = np.array([0, -0.785, 0, -2.356, 0, 1.571, 0.785])
FINGERS = {"panda_finger_joint1": 0.0, "panda_finger_joint2": 0.0}


def panda_urdf() -> str:
    """Path of panda.urdf in the installed example-robot-data (a cmeel wheel)."""
    dist = importlib.metadata.distribution("example-robot-data")
    path = Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf"))
    if not path.is_file():
        raise SystemExit(f"panda.urdf not found at {path}: pip install example-robot-data")
    return str(path)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--target", type=float, nargs=3, default=[0.45, 0.3, 0.35], help="hand position [m]")
    parser.add_argument("--orientation", action="store_true",
                        help="also keep the hand's start orientation at the goal")
    parser.add_argument("--N", type=int, default=50)
    parser.add_argument("--T", type=float, default=1.5, help="horizon [s]")
    parser.add_argument("--method", default="hermite-simpson", choices=["hermite-simpson", "trapezoidal"])
    parser.add_argument("--form", default="inverse", choices=["forward", "inverse"], help="dynamics form")
    parser.add_argument("--compile", action="store_true", help="compile the NLP to C (cached on disk)")
    parser.add_argument("--plot", help="save a plot of q, v, tau to this file")
    parser.add_argument("--verbose", action="store_true", help="show IPOPT's iteration log")
    args = parser.parse_args(argv)

    model = pyoptc.Model.from_urdf(panda_urdf())
    prob = Problem(model, N=args.N, T=args.T, locked_joints=FINGERS).start(READY)
    start_pose = pyoptc.frame_pose(prob.reduced_model, READY, "panda_hand")
    orientation = start_pose[:3, :3] if args.orientation else None
    prob.goal(frame="panda_hand", position=args.target, orientation=orientation).minimize_effort()
    print(prob.describe())
    print(f"hand at start {np.round(start_pose[:3, 3], 4)} m, target {args.target} m")

    started = time.perf_counter()
    sol = prob.solve(method=args.method, form=args.form, verbose=args.verbose, compile=args.compile)
    print(sol.summary())
    print(f"wall time of prob.solve (build + guess + solve): {time.perf_counter() - started:.2f} s")
    hand = pyoptc.frame_pose(model, sol.full_q()[-1], "panda_hand")  # the full 9-joint model, C++
    print(f"hand at the end {np.round(hand[:3, 3], 6)} m (C++ frame_pose on the full model)")
    print("final q:", np.round(sol.q[-1], 4).tolist())
    print(sol.report())  # C++ verification, and the plan executed under feedback in the C++ simulator
    if args.plot:
        sol.plot(args.plot)
        print(f"plot saved to {args.plot}")


if __name__ == "__main__":
    main()
