"""Speed of the contact derivatives and of the shooting step, as ratios in one run (not a test).

    .venv/bin/python benchmarks/bench_contact_derivatives.py [--batch 100] [--sections dynamics,impulses,steps]

Per contact set (Solo12 on four feet, Talos on its two soles as points and as surfaces), microseconds per state of
a batch of --batch random states (GIL released, as a multiple-shooting OCP evaluates its knots):
- derivatives: pyoptc.constrained_dynamics_derivatives (the six Jacobians, analytical);
- dynamics: pyoptc.constrained_dynamics (a and the forces only); the ratio derivatives / dynamics;
- 2 nv FD: the 2 nv constrained_dynamics calls of one-sided finite differences in q and v (batched), the ratio;
- CasADi AD: the Jacobians of pyoptc.symbolic's twin by casadi.jacobian (an SX Function, not compiled), per state;
- Pinocchio: pin.constraintDynamics + pin.computeConstraintDynamicsDerivatives from Python, per state (Python's
  call overhead included), the ratio.
Then impulse_dynamics_derivatives (restitution 0) per state of a batch, against impulse_dynamics (the ratio) and
Pinocchio's impulseDynamics + computeImpulseDynamicsDerivatives from Python (the ratio).
Then the shooting step with exact contacts per interval kind (Solo12 stance on four feet and on a diagonal pair, a
touchdown after a flight; Talos' soles as surfaces), per state of a batch of states near the standing posture (the
states of tests/dynamics/test_shooting_step.py; random ones put Solo12's feet where the projection has no solution):
- step: pyoptc.shooting_step (dynamics, Euler, position projection, impulse);
- derivatives: pyoptc.shooting_step_derivatives (the step and its six Jacobians), the ratio derivatives / step;
- pieces: constrained_dynamics_derivatives + impulse_dynamics_derivatives on the same states (what the step's
  Jacobians cannot do without), the ratio derivatives / pieces;
- Pinocchio's pieces from Python: constraintDynamics + computeConstraintDynamicsDerivatives, impulseDynamics +
  computeImpulseDynamicsDerivatives, two computeRNEADerivatives (the correction's curvature) and two dIntegrate
  (computeABADerivatives and one dIntegrate in flight), per state, the ratio;
- all cores: shooting_step_derivatives(threads=0) (as pyoptc.ocp.shooting.step calls it), per state, the ratio to
  one thread.
Values are compared first (else the timing means nothing; for the step: the held frames back where they
started). Times are the best of 5 rounds; the machine is shared, so compare ratios from one run.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import casadi as cs
import numpy as np
import pinocchio as pin
from timing import best_time

import pyoptc
import pyoptc.symbolic as ps

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from held_frames import SOLO_FEET, TALOS_SOLES, pin_contacts  # noqa: E402
from oracles import robot_pair  # noqa: E402

CASES = [("solo12", SOLO_FEET, "point"), ("talos", TALOS_SOLES, "point"), ("talos", TALOS_SOLES, "surface")]
SOLO_STANDING = [0.0, 0.8, -1.6] * 2 + [0.0, -0.8, 1.6] * 2
H = 0.01  # [s] the interval
# (name, robot, held over the interval, touching at its end, kind)
STEP_CASES = [("stance 4", "solo12", SOLO_FEET, SOLO_FEET, "point"),
              ("stance 2", "solo12", ["FL_FOOT", "HR_FOOT"], ["FL_FOOT", "HR_FOOT"], "point"),
              ("touchdown", "solo12", [], SOLO_FEET, "point"),
              ("double", "talos", TALOS_SOLES, TALOS_SOLES, "surface")]


def casadi_jacobians(model, frames, kind):
    """The Jacobians of the symbolic twin's (a, forces) in (q, v, tau) (d/dq in q's coordinates: the cost is
    the same as in the tangent space)."""
    q, v, tau = cs.SX.sym("q", model.nq), cs.SX.sym("v", model.nv), cs.SX.sym("tau", model.nv)
    a, forces = ps.functions(model).constrained_dynamics(frames, kind)(q, v, tau)
    y = cs.vertcat(a, cs.reshape(forces.T, -1, 1))
    return cs.Function("twin_jacobian", [q, v, tau], [cs.jacobian(y, cs.vertcat(q, v, tau))])


def random_states(pair, n: int, rng):
    """(Q (n, nq), V (n, nv)) random states of a robot pair."""
    return np.array([pair.random_q(rng) for _ in range(n)]), rng.normal(size=(n, pair.model.nv))


def pin_setup(pair, frames, kind):
    """(Data, constraint models, their datas, proximal settings) for Pinocchio's contact algorithms."""
    pd = pair.pin.createData()
    models, datas = pin_contacts(pair, frames, kind, pd)
    return pd, models, datas, pin.ProximalSettings(1e-14, 0.0, 1)


def standing_states(pair, n: int, rng):
    """(Q, V, T) (n, .): postures 0.3 rad (tangent) from standing, velocities N(0, 0.25), torques cancelling
    the nonlinear effects plus N(0, 0.01)."""
    model = pair.model
    q0 = np.r_[0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 1.0, SOLO_STANDING if model.nv == 18 else np.zeros(model.nq - 7)]
    Q = pyoptc.integrate(model, np.tile(q0, (n, 1)), 0.3 * rng.normal(size=(n, model.nv)))
    V = 0.5 * rng.normal(size=(n, model.nv))
    return Q, V, pyoptc.nonlinear_effects(model, Q, V) + 0.1 * rng.normal(size=(n, model.nv))


def pin_pieces(pair, held, touching, kind):
    """f(q, v, tau, q1, v_t) calling Pinocchio's pieces of one step's Jacobians (module docstring)."""
    pm, d, zero = pair.pin, pair.pin.createData(), np.zeros(pair.pin.nv)
    held_setup = pin_setup(pair, held, kind) if held else None
    touch_setup = pin_setup(pair, touching, kind) if touching else None

    def call(q, v, tau, q1, v_t):
        if held_setup:
            pd, models, datas, prox = held_setup
            pin.constraintDynamics(pm, pd, q, v, tau, models, datas, prox)
            pin.computeConstraintDynamicsDerivatives(pm, pd, models, datas)
            pin.computeRNEADerivatives(pm, d, q1, zero, v)
            pin.computeRNEADerivatives(pm, d, q1, zero, zero)
            pin.dIntegrate(pm, q1, v, pin.ARG0)
        else:
            pin.computeABADerivatives(pm, d, q, v, tau)
        pin.dIntegrate(pm, q, v, pin.ARG0)
        if touch_setup:
            pd, models, datas, prox = touch_setup
            pin.impulseDynamics(pm, pd, q1, v_t, models, datas, 0.0, prox)
            pin.computeImpulseDynamicsDerivatives(pm, pd, models, datas, 0.0, prox)

    return call


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--batch", type=int, default=100)
    ap.add_argument("--sections", default="dynamics,impulses,steps", help="which tables, comma-separated")
    args = ap.parse_args()
    n, sections = args.batch, args.sections.split(",")
    rng = np.random.default_rng(0)
    if "dynamics" in sections:
        constrained(n, rng)
    if "impulses" in sections:
        impulses(n, rng)
    if "steps" in sections:
        steps(n, rng)


def constrained(n: int, rng) -> None:
    """The constrained dynamics rows of the module docstring."""
    print(f"{'robot':6s} {'kind':7s} {'nv':>3s} {'m':>3s} | {'deriv us':>8s} {'dyn us':>7s} {'ratio':>5s} | "
          f"{'2nv FD us':>9s} {'ratio':>5s} | {'CasADi AD us':>12s} {'ratio':>5s} | {'pin py us':>9s} {'ratio':>5s}")
    for robot, frames, kind in CASES:
        pair = robot_pair(robot)
        model, nv = pair.model, pair.model.nv
        (Q, V), T = random_states(pair, n, rng), rng.normal(size=(n, nv))
        got = pyoptc.constrained_dynamics_derivatives(model, Q[0], V[0], T[0], frames, kind)
        m = got[3].shape[0]
        pd, models, datas, prox = pin_setup(pair, frames, kind)
        qp, vp, tp = pair.q_to_pin(Q[0]), pair.v_to_pin(V[0]), pair.v_to_pin(T[0])

        def pin_call(qp=qp, vp=vp, tp=tp):
            pin.constraintDynamics(pair.pin, pd, qp, vp, tp, models, datas, prox)
            pin.computeConstraintDynamicsDerivatives(pair.pin, pd, models, datas)

        pin_call()
        assert np.allclose(got[0], pair.v_from_pin(pd.ddq_dq, axes=(0, 1)), rtol=1e-7, atol=1e-7), \
            "differs from Pinocchio"
        # 2 nv perturbed states per state (q along integrate, then v)
        h, E = 1e-7, np.eye(nv)
        QF = np.vstack([pyoptc.integrate(model, Q[0], h * E), np.tile(Q[0], (nv, 1))])
        VF = np.vstack([np.tile(V[0], (nv, 1)), V[0] + h * E])
        TF = np.tile(T[0], (2 * nv, 1))
        jac = casadi_jacobians(model, frames, kind)

        t_der = best_time(lambda: pyoptc.constrained_dynamics_derivatives(model, Q, V, T, frames, kind), number=20) / n
        t_dyn = best_time(lambda: pyoptc.constrained_dynamics(model, Q, V, T, frames, kind), number=20) / n
        t_fd = best_time(lambda: pyoptc.constrained_dynamics(model, QF, VF, TF, frames, kind), number=200)
        t_ad = best_time(lambda: jac(Q[0], V[0], T[0]), number=50)
        t_pin = best_time(pin_call, number=1000)
        print(f"{robot:6s} {kind:7s} {nv:3d} {m:3d} | {t_der * 1e6:8.2f} {t_dyn * 1e6:7.2f} {t_der / t_dyn:5.2f} | "
              f"{t_fd * 1e6:9.2f} {t_der / t_fd:5.2f} | {t_ad * 1e6:12.1f} {t_der / t_ad:5.3f} | "
              f"{t_pin * 1e6:9.2f} {t_der / t_pin:5.2f}")


def impulses(n: int, rng) -> None:
    """The impulse rows of the module docstring."""
    print(f"\n{'robot':6s} {'kind':7s} | {'impulse deriv us':>16s} {'impulse us':>10s} {'ratio':>5s} | "
          f"{'pin py us':>9s} {'ratio':>5s}")
    for robot, frames, kind in CASES:
        pair = robot_pair(robot)
        model = pair.model
        Q, V = random_states(pair, n, rng)
        got = pyoptc.impulse_dynamics_derivatives(model, Q[0], V[0], frames, 0.0, kind)
        pd, models, datas, prox = pin_setup(pair, frames, kind)
        qp, vp = pair.q_to_pin(Q[0]), pair.v_to_pin(V[0])

        def pin_call(qp=qp, vp=vp):
            pin.impulseDynamics(pair.pin, pd, qp, vp, models, datas, 0.0, prox)
            pin.computeImpulseDynamicsDerivatives(pair.pin, pd, models, datas, 0.0, prox)

        pin_call()
        assert np.allclose(got[0], pair.v_from_pin(pd.ddq_dq, axes=(0, 1)), rtol=1e-7, atol=1e-7), \
            "differs from Pinocchio"
        t_der = best_time(lambda: pyoptc.impulse_dynamics_derivatives(model, Q, V, frames, 0.0, kind), number=20) / n
        t_imp = best_time(lambda: pyoptc.impulse_dynamics(model, Q, V, frames, 0.0, kind), number=20) / n
        t_pin = best_time(pin_call, number=1000)
        print(f"{robot:6s} {kind:7s} | {t_der * 1e6:16.2f} {t_imp * 1e6:10.2f} {t_der / t_imp:5.2f} | "
              f"{t_pin * 1e6:9.2f} {t_der / t_pin:5.2f}")



def steps(n: int, rng) -> None:
    """The shooting-step rows of the module docstring."""
    print(f"\n{'interval':9s} {'robot':6s} {'nv':>3s} | {'step us':>7s} {'deriv us':>8s} {'ratio':>5s} | "
          f"{'pieces us':>9s} {'ratio':>5s} | {'pin py us':>9s} {'ratio':>5s} | {'all cores us':>12s} {'ratio':>5s}")
    for name, robot, held, touching, kind in STEP_CASES:
        pair = robot_pair(robot)
        model, nv = pair.model, pair.model.nv
        Q, V, T = standing_states(pair, n, rng)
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
        t_all = best_time(lambda: pyoptc.shooting_step_derivatives(model, Q, V, T, *args_, threads=0), number=20) / n
        print(f"{name:9s} {robot:6s} {nv:3d} | {t_step * 1e6:7.2f} {t_der * 1e6:8.2f} {t_der / t_step:5.2f} | "
              f"{t_pieces * 1e6:9.2f} {t_der / t_pieces:5.2f} | {t_pin * 1e6:9.2f} {t_der / t_pin:5.2f} | "
              f"{t_all * 1e6:12.2f} {t_all / t_der:5.2f}")


if __name__ == "__main__":
    main()
