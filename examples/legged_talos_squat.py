"""Talos squats 0.15 m with both feet on the ground (pyoptc.ocp, floating base, surface contacts).

Both soles (left_sole_link, right_sole_link) are surface contacts (a wrench each, friction
mu = 0.7) for the whole 1.5 s; every joint but the 12 of the legs is locked at the SRDF
"half_sitting" posture (locked_joints); the base ends 0.15 m lower at rest, upright; minimum
integral of |tau|^2 (+ a small contact-force term). The problem is defined in
examples/legged_common.py. Prints status, cost, time and the verification; saves to --out:
talos_squat.png (base height, |f_t| against mu f_z per sole, joint torques),
talos_squat_joints.png, talos_squat.gif and .html.

    python examples/legged_talos_squat.py --out /tmp/talos [--N 20] [--form forward] [--compile]

N = 20 is solved in about 7 s (to IPOPT's acceptable level: the last iterations crawl along the
almost free split of the vertical load between the two soles). At N = 40 IPOPT needs Hessian
regularization from its third iteration and had not finished after 15 min on a 2-core machine.
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import legged_common  # noqa: E402


def main(argv=None) -> None:
    legged_common.run_example("Talos squat", legged_common.squat_problem, 20, argv)


if __name__ == "__main__":
    main()
