"""A first path around the obstacles: when the default guess (straight in joint space through start,
waypoints and goal) breaks a collision constraint of ``avoid`` / ``avoid_self_collision``, the
configurations at the knots are moved by a small kinematic problem before the dynamic one starts,

    min_q  sum_k |q_{k+1} - q_k|^2     (the shortest path in joint space, evenly spaced)
    s.t.   d(q_k) >= margin,  d((q_k + q_{k+1}) / 2) >= margin,  q_min <= q_k <= q_max,
           q_0, the anchors (waypoints, goal) fixed at their knots,

with d the same sphere distances as the plan's constraints, and the Gauss-Newton Hessian (the
cost's: no second derivatives of the kinematics) (TrajOpt's and CHOMP's first step: a
collision-free path, then the dynamics). Started from the straight path, it slides that path off
the obstacles at a fraction of the cost of doing so inside the full NLP, where every iterate also
carries velocities, torques and dynamics defects, and IPOPT's fraction-to-boundary rule cuts the
steps while the sphere constraints are far from holding. Without obstacles on the way the straight
path is its solution and it is not run; when it fails the straight path is kept. Configurations with
quaternions (a floating base, ball joints) keep the straight path. This module computes a guess from a
spec; it must not import the problem or the transcription.
"""
from __future__ import annotations

import casadi as cs
import numpy as np

from .collision import collision_constraints
from .ipopt import NO_OPTION_FILE


def _distances(spec):
    """[(function q -> rows, lower bounds (rows,))] of the spec's collision constraints."""
    out = []
    for c in collision_constraints(spec.path_constraints):
        q = cs.SX.sym("q", c.function.size1_in(0))
        zeros = cs.SX.zeros(c.function.size1_in(1))
        out.append((cs.Function(c.name, [q], [c.function(q, zeros, zeros)]), np.asarray(c.lower, float)))
    return out


def _clear(distances, q: np.ndarray) -> bool:
    return all(np.all(np.asarray(f(q)).ravel() >= lower - 1e-9) for f, lower in distances)


def clear_path(spec, anchors: list, N: int) -> list:
    """(fraction, q) anchors at the N + 1 knots of a path that keeps the collision constraints at the
    knots and half-way between them, or ``anchors`` (the straight path's) unchanged when that already
    does, when there is no collision constraint, when q holds quaternions, or when the small problem
    fails."""
    distances = _distances(spec)
    if not distances or spec.floating_base or spec.ball_joints or N < 2:
        return anchors
    fr, qs = np.array([f for f, _ in anchors]), np.array([q for _, q in anchors])
    straight = np.array([np.interp(np.linspace(0.0, 1.0, 2 * N + 1), fr, qs[:, i]) for i in range(qs.shape[1])]).T
    if all(_clear(distances, q) for q in straight):
        return anchors
    fixed = {int(round(f * N)): q for f, q in anchors}  # (knot -> configuration: start, waypoints, goal)
    nq, free = qs.shape[1], [k for k in range(N + 1) if k not in fixed]
    x = cs.MX.sym("q", nq, len(free))
    knots = [cs.DM(fixed[k]) if k in fixed else x[:, free.index(k)] for k in range(N + 1)]
    cost = sum(cs.sumsqr(knots[k + 1] - knots[k]) for k in range(N))
    points = cs.horzcat(*[knots[k] for k in free], *[0.5 * (knots[k] + knots[k + 1]) for k in range(N)])
    rows = [cs.vec(f.map(points.shape[1])(points)) for f, _ in distances]  # (each function once, mapped)
    lower = np.concatenate([np.tile(lo, points.shape[1]) for _, lo in distances])
    # The Lagrangian's Hessian without the constraints' curvature (Gauss-Newton: the cost's, constant),
    # so no second-order graph of the kinematics is built or evaluated.
    xs = cs.vec(x)
    hessian = cs.sparsify(cs.DM(cs.Function("cost", [xs], [cs.hessian(cost, xs)[0]])(np.zeros(xs.numel()))))
    lam_f = cs.MX.sym("lam_f")
    hess_lag = cs.Function("hess_lag", [xs, cs.MX.sym("p", 0), lam_f, cs.MX.sym("lam_g", len(lower))],
                           [cs.triu(lam_f * hessian)], ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])
    solver = cs.nlpsol("clear_path", "ipopt", {"x": xs, "f": cost, "g": cs.vertcat(*rows)}, {
        "print_time": False, "error_on_fail": False, "hess_lag": hess_lag,
        "ipopt": {"print_level": 0, "sb": "yes", "max_iter": 300, **NO_OPTION_FILE}})
    b = spec.bounds
    x0 = np.clip(straight[[2 * k for k in free]], b.q_min, b.q_max).T.ravel(order="F")
    result = solver(x0=x0, lbx=np.tile(b.q_min, len(free)), ubx=np.tile(b.q_max, len(free)), lbg=lower, ubg=np.inf)
    if not solver.stats()["success"]:
        return anchors
    moved = np.asarray(result["x"]).reshape((nq, len(free)), order="F")
    return [(k / N, np.asarray(fixed[k] if k in fixed else moved[:, free.index(k)], float).ravel())
            for k in range(N + 1)]
