"""Swing-up of Craig's two-link planar arm (built with pyoptc.ModelBuilder) by direct collocation.

The arm hangs at rest (q = [-pi/2, 0], gravity along -y in the plane of motion) and must stand
upright at rest (q = [pi/2, 0]) after T seconds, with minimum effort and a shoulder torque too
weak to lift the stretched arm in one go: the optimizer pumps energy by swinging.

    .venv/bin/python examples/ocp_two_link_swing_up.py
    .venv/bin/python examples/ocp_two_link_swing_up.py --method trapezoidal --form inverse --plot swing.png
"""
from __future__ import annotations

import argparse

import numpy as np

import pyoptc
from pyoptc.ocp import Problem

# Craig, Introduction to Robotics, section 6.7: point masses at the distal ends of the links.
L1, L2, M1, M2, G = 0.7, 0.45, 2.3, 1.1, 9.81


def craig_arm(shoulder_torque: float, elbow_torque: float) -> pyoptc.Model:
    """The planar two-link arm; frame "tip" at the end of link 2; joint limits +-2 pi."""
    b = pyoptc.ModelBuilder()
    zero, z = np.zeros((3, 3)), np.array([0.0, 0.0, 1.0])
    b.add_link("link1", parent="base", joint="revolute", axis=z, xyz=np.zeros(3), rpy=np.zeros(3),
               mass=M1, com=np.array([L1, 0, 0]), inertia=zero, joint_name="shoulder",
               lower=-2 * np.pi, upper=2 * np.pi, effort=shoulder_torque, velocity=15.0)
    b.add_link("link2", parent="link1", joint="revolute", axis=z, xyz=np.array([L1, 0, 0]), rpy=np.zeros(3),
               mass=M2, com=np.array([L2, 0, 0]), inertia=zero, joint_name="elbow",
               lower=-2 * np.pi, upper=2 * np.pi, effort=elbow_torque, velocity=15.0)
    b.add_link("tip", parent="link2", joint="fixed", axis=z, xyz=np.array([L2, 0, 0]), rpy=np.zeros(3))
    return b.build(gravity=np.array([0.0, -G, 0.0]))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--N", type=int, default=60, help="number of intervals")
    parser.add_argument("--T", type=float, default=3.0, help="horizon [s]")
    parser.add_argument("--method", default="hermite-simpson", choices=["hermite-simpson", "trapezoidal"])
    parser.add_argument("--form", default="inverse", choices=["forward", "inverse"], help="dynamics form")
    parser.add_argument("--shoulder-torque", type=float, default=15.0, help="|tau_1| limit [N m]")
    parser.add_argument("--elbow-torque", type=float, default=10.0, help="|tau_2| limit [N m]")
    parser.add_argument("--plot", help="save a plot of q, v, tau to this file (png, pdf, ...)")
    parser.add_argument("--verbose", action="store_true", help="show IPOPT's iteration log")
    args = parser.parse_args(argv)

    model = craig_arm(args.shoulder_torque, args.elbow_torque)
    hold = pyoptc.gravity(model, np.array([0.0, 0.0]))  # stretched horizontally: the worst static load
    print(f"static torque to hold the stretched arm horizontal: {np.round(hold, 2)} N m "
          f"(limits {args.shoulder_torque}, {args.elbow_torque})")

    prob = Problem(model, N=args.N, T=args.T)
    prob.start([-np.pi / 2, 0.0]).goal([np.pi / 2, 0.0]).minimize_effort()
    print(prob.describe())
    sol = prob.solve(method=args.method, form=args.form, verbose=args.verbose)
    print(sol.summary())
    print(sol.report())  # C++ verification, and the plan executed under feedback in the C++ simulator
    tip = pyoptc.frame_pose(model, sol.q[-1], "tip")[:3, 3]
    print(f"final tip position {np.round(tip, 6)} m (upright: [0, {L1 + L2}, 0])")
    if args.plot:
        sol.plot(args.plot)
        print(f"plot saved to {args.plot}")


if __name__ == "__main__":
    main()
