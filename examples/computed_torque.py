"""Computed-torque tracking on the shipped two-link arm, with and without model error
(Lynch & Park, *Modern Robotics*, sec. 11.4): the controller's model has the forearm mass off by 30 %.

    .venv/bin/python examples/computed_torque.py [--plot out.png]
"""
import argparse

import numpy as np

import pyoptc
from pyoptc import models as shipped
from pyoptc.control import ComputedTorque


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--plot", help="save a plot of the tracking error to this PNG file")
    args = ap.parse_args()

    urdf = open(shipped.path("two_link_arm")).read()
    plant = pyoptc.Model.from_urdf(urdf)  # the arm moves in the vertical x-z plane
    wrong = pyoptc.Model.from_urdf(urdf.replace('<mass value="1.5"/>', '<mass value="1.05"/>'))

    dt, steps = 1e-3, 3000
    t = np.arange(steps + 1) * dt
    w = 2 * np.pi * 0.5  # a 0.5 Hz swing on both joints
    q_ref = np.stack([0.8 * np.sin(w * t), 0.5 * np.sin(2 * w * t)], axis=1)
    v_ref = np.stack([0.8 * w * np.cos(w * t), 0.5 * 2 * w * np.cos(2 * w * t)], axis=1)
    a_ref = np.stack([-0.8 * w**2 * np.sin(w * t), -0.5 * (2 * w) ** 2 * np.sin(2 * w * t)], axis=1)

    errors = {}
    for label, controller_model in (("nominal model", plant), ("forearm mass -30 %", wrong)):
        ctrl = ComputedTorque(controller_model, q_ref, v_ref, a_ref, kp=100.0)
        sim = pyoptc.simulate(plant, q_ref[0], v_ref[0], dt=dt, steps=steps, controller=ctrl, method="rk4")
        errors[label] = np.abs(sim.q - q_ref).max(axis=1)
        print(f"{label:20s} max tracking error {errors[label].max():.2e} rad, "
              f"max |tau| {np.abs(sim.tau).max(axis=0).round(2)} N m")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 3.5))
        for label, e in errors.items():
            ax.semilogy(t, np.maximum(e, 1e-16), label=label)
        ax.set_xlabel("t [s]"), ax.set_ylabel("max |q - q_ref| [rad]"), ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print("saved", args.plot)


if __name__ == "__main__":
    main()
