"""Exoskeleton study: joint torques of a 7-DOF human arm during activities of daily living.

After Rosen, Perry, Manning, Burns & Hannaford, "The Human Arm Kinematics and Dynamics During
Daily Activities - Toward a 7 DOF Upper Limb Powered Exoskeleton", ICAR 2005: each activity is
planned as a minimum-effort, smooth motion (pyoptc.ocp) of the shipped human arm (pyoptc.models.human_arm,
de Leva 1996 segments, 1.75 m / 75 kg, right arm), and its joint torques are split into the
gravitational part and the inertial + centrifugal + Coriolis part (pyoptc.torque_decomposition).
Their finding, that gravity dominates the shoulder and elbow torques, is checked at the end.

Activities (seated subject; positions of the hand's grip point relative to the shoulder joint
centre, world axes x forward, y left, z up):
  1. arm in lap -> reach to head level (forward)
  2. arm in lap -> reach to the right, head level
  3. drinking from a cup: cup on the table -> mouth
  4. the same holding a 0.5 kg cup (a point mass at the hand)

    .venv/bin/python examples/exoskeleton_adl.py                 # figures and CSV in adl_output/
    .venv/bin/python examples/exoskeleton_adl.py --N 30 --out /tmp/adl
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import pyoptc
from pyoptc.models import human_arm
from pyoptc.ocp import Problem

DEG = np.pi / 180
# joints: shoulder_flexion, shoulder_abduction, shoulder_rotation, elbow_flexion,
#         forearm_pronation, wrist_flexion, wrist_deviation  [deg]
ARM_IN_LAP = np.array([15, 10, 30, 75, 60, 0, 0]) * DEG     # forearm resting on the thigh, palm down
CUP_ON_TABLE = np.array([35, 5, 0, 70, 0, 0, 0]) * DEG      # hand around a cup in front (thumb up)
HEAD_LEVEL_FORWARD = np.array([0.45, -0.05, 0.20])          # [m] from the shoulder
HEAD_LEVEL_RIGHT = np.array([0.10, -0.50, 0.20])
MOUTH = np.array([0.15, 0.17, 0.10])

ACTIVITIES = {  # name: (start posture, hand target, payload [kg], horizon [s])
    "reach_head_level": (ARM_IN_LAP, HEAD_LEVEL_FORWARD, 0.0, 1.5),
    "reach_right_head_level": (ARM_IN_LAP, HEAD_LEVEL_RIGHT, 0.0, 1.5),
    "drink_from_cup": (CUP_ON_TABLE, MOUTH, 0.0, 1.5),
    "drink_from_cup_0.5kg": (CUP_ON_TABLE, MOUTH, 0.5, 1.5),
}
ACCELERATION_WEIGHT = 1.0  # [N^2 m^2 s^4 / rad^2]: a^T a against tau^T tau
SHOULDER = ("shoulder_flexion", "shoulder_abduction", "shoulder_rotation")
ELBOW = ("elbow_flexion",)


def plan(name: str, N: int = 40, height: float = 1.75, mass: float = 75.0):
    """(model, Solution, TorqueDecomposition) of one activity: minimum effort plus a smoothness term.

    Minimum effort alone (integral of tau^T tau) lets the optimizer swing the arm like a chain of
    pendulums, gravity and inertia cancelling, with whip-like velocities no person uses; the
    acceleration term (integral of a^T a, weight ACCELERATION_WEIGHT) keeps the reach smooth, in the
    spirit of the minimum-jerk model of human reaching (Flash & Hogan, J. Neurosci. 5(7), 1985)."""
    q0, target, payload, T = ACTIVITIES[name]
    model = human_arm(height=height, mass=mass, side="right", payload=payload)
    sol = (Problem(model, N, T).start(q0).goal(frame="hand", position=target)
           .minimize_effort().minimize_acceleration(ACCELERATION_WEIGHT).solve())
    if not sol.success:
        raise RuntimeError(f"{name}: the plan failed ({sol.status}: {sol.message})")
    return model, sol, pyoptc.torque_decomposition(model, sol)


def joint_group_rms(parts, names, joints) -> float:
    """RMS over time of the Euclidean norm of a part's torques at a group of joints [N m]."""
    idx = [names.index(j) for j in joints]
    return float(np.sqrt(np.mean(np.sum(parts[:, idx] ** 2, axis=1))))


def gravity_dominates(d) -> dict:
    """{group: (RMS gravity, RMS inertial + Coriolis)} at the shoulder and the elbow [N m]."""
    return {group: (joint_group_rms(d.gravity, d.names, joints), joint_group_rms(d.inertial_coriolis, d.names, joints))
            for group, joints in (("shoulder", SHOULDER), ("elbow", ELBOW))}


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--N", type=int, default=40, help="collocation intervals per activity")
    parser.add_argument("--out", default="adl_output", help="folder for the figures and CSV files")
    parser.add_argument("--no-plots", action="store_true")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results = {}
    for name in ACTIVITIES:
        model, sol, d = plan(name, args.N)
        hand = pyoptc.frame_pose(model, sol.q[-1], "hand")[:3, 3]
        print(f"\n=== {name}: T = {sol.T} s, {sol.iterations} IPOPT iterations, hand at the end {np.round(hand, 3)} m")
        print(d.table())
        ratio = gravity_dominates(d)
        for group, (g, ic) in ratio.items():
            print(f"{group}: RMS gravity {g:.2f} N m vs inertial + Coriolis {ic:.2f} N m "
                  f"-> gravity {'dominates' if g > ic else 'does NOT dominate'} ({g / ic:.1f}x)")
        d.to_csv(out / f"{name}.csv")
        if not args.no_plots:
            d.plot(out / f"{name}.png", title=f"{name} (total cyan, gravity black, inertial + Coriolis magenta)")
        results[name] = (model, sol, d, ratio)
    cup, empty = results["drink_from_cup_0.5kg"][2], results["drink_from_cup"][2]
    print("\nholding a 0.5 kg cup: peak gravity torque at the shoulder flexion "
          f"{empty.peaks()['gravity'][0]:.2f} -> {cup.peaks()['gravity'][0]:.2f} N m, at the elbow "
          f"{empty.peaks()['gravity'][3]:.2f} -> {cup.peaks()['gravity'][3]:.2f} N m")
    print(f"\nfigures and CSV files in {out}/")
    return results


if __name__ == "__main__":
    main()
