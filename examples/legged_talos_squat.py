"""Talos squats 0.15 m with both feet on the ground (pyoptc.ocp, floating base, surface contacts).

Both soles (left_sole_link, right_sole_link) are surface contacts (a wrench each, friction
mu = 0.7) for the whole 1.5 s; every joint but the 12 of the legs is locked at the SRDF
"half_sitting" posture (locked_joints); the base ends 0.15 m lower at rest, upright; minimum
integral of |tau|^2 (+ a small contact-force term). The problem is defined in
examples/legged_common.py. Prints status, cost, time and the verification; saves to --out:
talos_squat.png (base height, |f_t| against mu f_z per sole, joint torques),
talos_squat_joints.png, talos_squat.gif and .html.

    python examples/legged_talos_squat.py --out /tmp/talos [--N 40] [--form forward] [--compile]
        [--contact-constraints knots|points] [--no-animation]

Measured on a 2-core machine (inverse form, wall time of prob.solve, build included; collocation
error: Solution.verify().collocation_error, its largest entry and its sum over the intervals):

    N    IPOPT                    iterations  time    cost     collocation error (max, sum)  sole off at midpoints
    10   optimal solution found   23          1.8 s   74.892   3.21, 46.3                    1.2 mm
    20   optimal solution found   25          3.9 s   75.877   0.179, 5.0                    36 um
    40   optimal solution found   37          12 s    75.937   0.016, 0.61                   2.8 um

The soles are held at the knots (position, velocity, acceleration) with a velocity slack per interval
in the quadrature of q (DIRCON; pyoptc.ocp.contacts, add_contact_pieces); the midpoints are off
the ground by the integration error, which falls with N, and so does the collocation error (about
h^3.5 for its largest entry). With --contact-constraints points (the position held at every
collocation point, the former default) the accelerations and the sole loads alternate between knots
and midpoints (N = 10: 310 / 510 N per sole, the whole robot accelerating at -2.9 / +1.45 m/s^2), the
constraint Jacobian is rank deficient at the optimum, and IPOPT stops at its acceptable level:
N = 10 in 40 iterations (2.4 s, cost 76.200, collocation error 2.68, 60.3), N = 20 in 103 (6.7 s,
76.105, 0.213, 8.51), N = 40 not in 7 min.
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import legged_common  # noqa: E402


def main(argv=None) -> None:
    legged_common.run_example("Talos squat", legged_common.squat_problem, 40, argv)


if __name__ == "__main__":
    main()
