"""pyoptc's main job on the shipped two-link arm (vertical plane, gravity on):

1. load the URDF, cross-check every algorithm C++ vs CasADi (and Euler-Lagrange),
2. plan a minimum-effort motion from hanging at rest to the tool at a target point, at rest,
   by Hermite-Simpson collocation on the CasADi dynamics, solved with IPOPT,
3. verify the plan with the C++ core (RNEA defect, open-loop rollout),
4. execute it in the C++ simulator under computed-torque control at 1 kHz.

    bash run.sh demo                 (or .venv/bin/python examples/demo.py [--plot demo.png])
"""
import argparse

import numpy as np

import pyoptc
from pyoptc import models
from pyoptc.ocp import Problem


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--plot", help="save the planned and executed motion to this PNG file")
    args = ap.parse_args()

    model = pyoptc.Model.from_urdf(models.path("two_link_arm"))
    print(f"{model}: joints {model.joint_names}, {model.total_mass:.2f} kg, "
          f"effort limits {model.effort_limit} N m")

    report = pyoptc.crosscheck(model, samples=5, seed=0)
    compared = [row for row in report.rows if not row.skipped]
    print(f"\n[1] cross-check C++ vs CasADi: {'PASSED' if report.passed else 'FAILED'} "
          f"(worst relative error {max(row.max_rel for row in compared):.1e} over {len(compared)} algorithms)")

    q_hang = np.array([-np.pi / 2, 0.0])
    target = np.array([1.2, 0.0, 0.9])  # tool position [m] in the x-z plane
    prob = Problem(model, N=100, T=2.0).start(q_hang).goal(frame="tool", position=target)
    prob.minimize_effort()
    sol = prob.solve(method="hermite-simpson", form="inverse")
    print(f"\n[2] {sol.summary()}")
    if not sol.success:
        raise SystemExit(f"planning failed: {sol.message}")

    check = sol.verify()
    print(f"\n[3] verified with the C++ core: {check}\n    (the open-loop rollout drifts as any open-loop swing does; step 4 closes the loop)")

    run = sol.track(dt=1e-3, kp=400.0)  # C++ simulation under computed torque around the plan
    ref = sol.sample(run.t)
    tool = pyoptc.frame_pose(model, run.q[-1], "tool")[:3, 3]
    print(f"\n[4] executed at 1 kHz with computed torque: max tracking error "
          f"{np.abs(run.q - ref.q).max():.1e} rad, final tool position {tool.round(4)} m "
          f"(target {target}), |v_final| = {np.abs(run.v[-1]).max():.1e} rad/s")

    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
        axes[0].plot(run.t, run.q, lw=2, alpha=0.5)
        axes[0].plot(sol.t, sol.q, "k.", ms=4)
        axes[0].set_ylabel("q [rad] (dots: plan knots)")
        axes[1].plot(run.t, run.tau)
        axes[1].axhline(model.effort_limit[1], ls=":", c="gray")
        axes[1].axhline(-model.effort_limit[1], ls=":", c="gray")
        axes[1].set_ylabel("tau [N m]"), axes[1].set_xlabel("t [s]")
        axes[0].legend(model.joint_names)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=120)
        print(f"plot saved to {args.plot}")


if __name__ == "__main__":
    main()
