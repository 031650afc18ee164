"""Solo12 jumps 0.3 m forward and lands on its four feet (pyoptc.ocp, floating base, contacts).

Four point contacts (FL_FOOT, FR_FOOT, HL_FOOT, HR_FOOT, friction mu = 0.7): stance [0, 0.4] s,
flight, stance [0.6, 1.0] s; the base ends 0.3 m ahead at rest, upright; minimum integral of
|tau|^2 (+ a small contact-force term). The problem is defined in examples/legged_common.py.
Prints status, cost, time and the verification; saves to --out: solo12_jump.png (base height,
|f_t| against mu f_z per foot, joint torques), solo12_jump_joints.png, solo12_jump.gif and .html.

    python examples/legged_solo12_jump.py --out /tmp/solo12 [--N 50] [--form forward] [--compile]

N = 50 on a 2-core machine: optimal in 85 IPOPT iterations, 26 s (cost 12.29; collocation error:
largest entry 0.94, sum 5.0); with --contact-constraints points (the feet held by their position at
every collocation point, the former default) 326 iterations, 76 s (cost 12.25; 1.63, 26.5).
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import legged_common  # noqa: E402


def main(argv=None) -> None:
    legged_common.run_example("Solo12 jump", legged_common.jump_problem, 50, argv)


if __name__ == "__main__":
    main()
