"""Speed of constrained_dynamics_derivatives and impulse_dynamics_derivatives, as ratios in one run (not a test).

    .venv/bin/python benchmarks/bench_contact_derivatives.py [--batch 100]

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
Values are compared first (else the timing means nothing). Times are the best of 5 rounds; the machine is shared,
so compare ratios from one run.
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


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--batch", type=int, default=100)
    args = ap.parse_args()
    n = args.batch
    rng = np.random.default_rng(0)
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
    impulses(n, rng)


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


if __name__ == "__main__":
    main()
