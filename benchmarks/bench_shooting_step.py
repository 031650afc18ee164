"""Speed of shooting_step and shooting_step_derivatives per interval, as ratios in one run (not a test).

    .venv/bin/python benchmarks/bench_shooting_step.py [--batch 100]

Per interval kind (Solo12 stance on four feet and on a diagonal pair, a touchdown after a flight; Talos' soles as
surfaces), microseconds per state of a batch of --batch states near the standing posture (the states of
tests/dynamics/test_shooting_step.py; GIL released, as a multiple-shooting solver evaluates its intervals):
- step: pyoptc.shooting_step (dynamics, Euler, position projection, impulse);
- derivatives: pyoptc.shooting_step_derivatives (the step and its six Jacobians), the ratio derivatives / step;
- pieces: the core's constrained_dynamics_derivatives + impulse_dynamics_derivatives on the same states (what the
  step's Jacobians cannot do without), the ratio derivatives / pieces;
- Pinocchio's pieces from Python: constraintDynamics + computeConstraintDynamicsDerivatives, impulseDynamics +
  computeImpulseDynamicsDerivatives, two computeRNEADerivatives (the correction's curvature) and two dIntegrate,
  per state (Python's call overhead included), the ratio.
Values are checked first (the held frames back where they started). Times are the best of 5 rounds; the machine is
shared, so compare ratios from one run.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
from timing import best_time

import pyoptc

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from held_frames import SOLO_FEET, TALOS_SOLES, pin_contacts  # noqa: E402
from oracles import robot_pair  # noqa: E402

SOLO_STANDING = [0.0, 0.8, -1.6] * 2 + [0.0, -0.8, 1.6] * 2
H = 0.01
# (name, robot, held over the interval, touching at its end, kind)
CASES = [("stance 4", "solo12", SOLO_FEET, SOLO_FEET, "point"),
         ("stance 2", "solo12", ["FL_FOOT", "HR_FOOT"], ["FL_FOOT", "HR_FOOT"], "point"),
         ("touchdown", "solo12", [], SOLO_FEET, "point"),
         ("double", "talos", TALOS_SOLES, TALOS_SOLES, "surface")]


def states(pair, n: int, rng):
    """(Q, V, T) (n, .): postures 0.3 rad (tangent) from standing, velocities N(0, 0.25), torques cancelling
    the nonlinear effects plus N(0, 0.01)."""
    model = pair.model
    q0 = np.r_[0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 1.0, SOLO_STANDING if model.nv == 18 else np.zeros(model.nq - 7)]
    Q = pyoptc.integrate(model, np.tile(q0, (n, 1)), 0.3 * rng.normal(size=(n, model.nv)))
    V = 0.5 * rng.normal(size=(n, model.nv))
    return Q, V, pyoptc.nonlinear_effects(model, Q, V) + 0.1 * rng.normal(size=(n, model.nv))


def pin_pieces(pair, held, touching, kind):
    """f(q, v, tau, q1, v_t) calling Pinocchio's pieces of one step's Jacobians (module docstring)."""
    pm = pair.pin
    d_held, d_touch, d = pm.createData(), pm.createData(), pm.createData()
    prox = pin.ProximalSettings(1e-14, 0.0, 1)
    held_models = pin_contacts(pair, held, kind, d_held) if held else None
    touch_models = pin_contacts(pair, touching, kind, d_touch) if touching else None
    zero = np.zeros(pm.nv)

    def call(q, v, tau, q1, v_t):
        if held_models:
            pin.constraintDynamics(pm, d_held, q, v, tau, *held_models, prox)
            pin.computeConstraintDynamicsDerivatives(pm, d_held, *held_models)
            pin.computeRNEADerivatives(pm, d, q1, zero, v)
            pin.computeRNEADerivatives(pm, d, q1, zero, zero)
            pin.dIntegrate(pm, q1, v, pin.ARG0)
        else:
            pin.computeABADerivatives(pm, d, q, v, tau)
        pin.dIntegrate(pm, q, v, pin.ARG0)
        if touch_models:
            pin.impulseDynamics(pm, d_touch, q1, v_t, *touch_models, 0.0, prox)
            pin.computeImpulseDynamicsDerivatives(pm, d_touch, *touch_models, 0.0, prox)

    return call


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--batch", type=int, default=100)
    args = ap.parse_args()
    n = args.batch
    rng = np.random.default_rng(0)
    print(f"{'interval':9s} {'robot':6s} {'nv':>3s} | {'step us':>7s} {'deriv us':>8s} {'ratio':>5s} | "
          f"{'pieces us':>9s} {'ratio':>5s} | {'pin py us':>9s} {'ratio':>5s}")
    for name, robot, held, touching, kind in CASES:
        pair = robot_pair(robot)
        model, nv = pair.model, pair.model.nv
        Q, V, T = states(pair, n, rng)
        args_ = (H, held, touching, kind)
        q1 = pyoptc.shooting_step(model, Q, V, T, *args_)[0]
        for f in held:  # values first: the held frames end the step where they began
            slip = np.abs(pyoptc.frame_pose(model, q1, f)[:, :3, 3] - pyoptc.frame_pose(model, Q, f)[:, :3, 3]).max()
            assert slip < 1e-12, (name, f, slip)

        def pieces():
            if held:
                pyoptc.constrained_dynamics_derivatives(model, Q, V, T, held, kind)
            if touching:
                pyoptc.impulse_dynamics_derivatives(model, q1, V, touching, 0.0, kind)

        call = pin_pieces(pair, held, touching, kind)
        qp, vp, tp, q1p = pair.q_to_pin(Q[0]), pair.v_to_pin(V[0]), pair.v_to_pin(T[0]), pair.q_to_pin(q1[0])
        t_step = best_time(lambda: pyoptc.shooting_step(model, Q, V, T, *args_), number=20) / n
        t_der = best_time(lambda: pyoptc.shooting_step_derivatives(model, Q, V, T, *args_), number=20) / n
        t_pieces = best_time(pieces, number=20) / n
        t_pin = best_time(lambda: call(qp, vp, tp, q1p, vp), number=500)
        print(f"{name:9s} {robot:6s} {nv:3d} | {t_step * 1e6:7.2f} {t_der * 1e6:8.2f} {t_der / t_step:5.2f} | "
              f"{t_pieces * 1e6:9.2f} {t_der / t_pieces:5.2f} | {t_pin * 1e6:9.2f} {t_der / t_pin:5.2f}")


if __name__ == "__main__":
    main()
