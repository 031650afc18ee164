"""Panda minimum-time point-to-point motion under torque and velocity limits.

The 7 arm joints (fingers locked) go from rest at the "ready" configuration to rest at
ready + [0.8, 0.4, -0.5, 0.6, 0.3, -0.4, 0.5] rad as fast as the limits allow: URDF velocity
limits and the URDF effort limits scaled by --torque-scale (default 0.25, so that the torques,
not only the velocities, limit the motion), with small effort and torque-rate terms: the first
makes the optimum unique, the second damps the ringing of the torques between knots that
bang-bang optima show with Hermite-Simpson (the interpolated tau stays within ~3% of the limits
instead of ~25%, for T about 2% longer). The final time is a decision variable in [t_min, t_max]. With --torque-scale 0.1 the
arm cannot even hold the goal against gravity: the solve reports it infeasible, with the reason.

    .venv/bin/python examples/ocp_panda_min_time.py
    .venv/bin/python examples/ocp_panda_min_time.py --torque-scale 0.15 --plot min_time.png
"""
from __future__ import annotations

import argparse

import numpy as np

import pyoptc
from ocp_panda_reach import FINGERS, READY, panda_urdf
from pyoptc.ocp import Problem

DELTA = np.array([0.8, 0.4, -0.5, 0.6, 0.3, -0.4, 0.5])


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--N", type=int, default=40)
    parser.add_argument("--t-range", type=float, nargs=2, default=[0.2, 3.0], help="bounds of T [s]")
    parser.add_argument("--torque-scale", type=float, default=0.25, help="fraction of the URDF effort limits")
    parser.add_argument("--effort-weight", type=float, default=1e-5, help="weight of the effort term")
    parser.add_argument("--torque-rate-weight", type=float, default=1e-7, help="weight of the torque-rate term")
    parser.add_argument("--method", default="hermite-simpson", choices=["hermite-simpson", "trapezoidal"])
    parser.add_argument("--form", default="inverse", choices=["forward", "inverse"], help="dynamics form")
    parser.add_argument("--plot", help="save a plot of q, v, tau to this file")
    parser.add_argument("--verbose", action="store_true", help="show IPOPT's iteration log")
    args = parser.parse_args(argv)

    model = pyoptc.Model.from_urdf(panda_urdf())
    prob = Problem(model, N=args.N, T=tuple(args.t_range), locked_joints=FINGERS)
    prob.set_bounds(tau_max=args.torque_scale * prob.bounds.tau_max)
    prob.start(READY).goal(READY + DELTA)
    prob.minimize_time().minimize_effort(args.effort_weight).minimize_torque_rate(args.torque_rate_weight)
    print(prob.describe())
    print("torque limits [N m]:", np.round(prob.bounds.tau_max, 2).tolist())

    sol = prob.solve(method=args.method, form=args.form, verbose=args.verbose)
    print(sol.summary())
    if sol.success:
        tau_use = np.abs(sol.points()["tau"]).max(axis=0) / prob.bounds.tau_max
        v_use = np.abs(sol.points()["v"]).max(axis=0) / prob.bounds.v_max
        print(f"minimum time T = {sol.T:.4f} s")
        print("peak |tau| / limit per joint:", np.round(tau_use, 3).tolist())
        print("peak |v| / limit per joint:  ", np.round(v_use, 3).tolist())
        between = np.abs(sol.sample(np.linspace(0.0, sol.T, 2000)).tau).max(axis=0) / prob.bounds.tau_max
        print("peak |tau| / limit between the knots (interpolated):", np.round(between, 3).tolist())
    print(sol.report())  # C++ verification, and the plan executed under feedback in the C++ simulator
    if args.plot:
        sol.plot(args.plot)
        print(f"plot saved to {args.plot}")


if __name__ == "__main__":
    main()
