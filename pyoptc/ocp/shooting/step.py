"""The exact-contact steps of multiple shooting, x_{k+1} = F_k(x_k, tau_k), and their Jacobians, over a schedule.

Each interval's step is pyoptc.shooting_step (C++): semi-implicit Euler on the constrained dynamics with the feet
held over the interval, the held feet projected back onto their pose in the mass metric and the velocity onto the
contacts' J v = 0 at the interval's end (post-stabilization: Ascher, Chin & Reich 1994; Cline & Pai 2003); its
Jacobians by the implicit function theorem (pyoptc.shooting_step_derivatives). Intervals of multiple shooting
start at their own knots, so the steps of one trajectory are independent: this module batches them by the
intervals' frame sets (one C++ call per set). The last knot has no step, only its dynamics. It computes; this
module must not import the problem, the transcription or the solution.
"""
from __future__ import annotations

import numpy as np

from ..._core import (aba, aba_derivatives, constrained_dynamics, constrained_dynamics_derivatives, shooting_step,
                      shooting_step_derivatives)


def _groups(schedule, ks) -> dict:
    """{(held, touching): [k, ...]} of the intervals ks."""
    out = {}
    for k in ks:
        out.setdefault((schedule.held[k], schedule.touching[k]), []).append(k)
    return out


def step(model, h: float, q, v, tau, held, touching, kind):
    """(q1 (nq,), v1 (nv,), a (nv,), lambda (m,)) of one interval (pyoptc.shooting_step, lambda flattened)."""
    q1, v1, a, forces = shooting_step(model, q, v, tau, h, list(held), list(touching), kind)
    return q1, v1, a, np.asarray(forces).ravel()


def steps(model, schedule, h: float, X, Tau, m: int):
    """(X1 (N, nq + nv), A (N, nv), forces (N, m)) of the intervals k = 0..N-1 from their knots X[:N] (N + 1 or N
    rows) and torques Tau (N, nv), lambda_k in the first entries of forces[k] (zeros after: m >= every held set's
    rows); ValueError where a step refuses its knot."""
    N, nq = schedule.N, model.nq
    X1, A, forces = np.zeros((N, X.shape[1])), np.zeros((N, model.nv)), np.zeros((N, m))
    for (held, touching), ks in _groups(schedule, range(N)).items():
        q1, v1, a, f = shooting_step(model, X[ks, :nq], X[ks, nq:], Tau[ks], h, list(held), list(touching),
                                     schedule.kind)
        X1[ks, :nq], X1[ks, nq:], A[ks] = q1, v1, a
        forces[ks, :f[0].size] = f.reshape(len(ks), f[0].size)
    return X1, A, forces


def derivatives(model, schedule, h: float, X, Tau, m: int) -> tuple:
    """The Jacobians of a trajectory's K = N + 1 knots in the tangent space: the intervals' steps F_x (N, 2 nv, 2 nv),
    F_tau (N, 2 nv, nv) (pyoptc.shooting_step_derivatives) and the knots' dynamics a_x (K, nv, 2 nv), a_tau
    (K, nv, nv), lambda_x (K, m, 2 nv), lambda_tau (K, m, nv) (the last knot's at its own torque, Tau (K, nv)),
    the forces' rows zero-padded to m as in :func:`steps`. A frame set's intervals run on all cores, with the same
    bits on any number (crocoddyl's ShootingProblem also computes its knots' derivatives on all cores by default)."""
    N, nq, nv = schedule.N, model.nq, model.nv
    out = (np.zeros((N, 2 * nv, 2 * nv)), np.zeros((N, 2 * nv, nv)), np.zeros((N + 1, nv, 2 * nv)),
           np.zeros((N + 1, nv, nv)), np.zeros((N + 1, m, 2 * nv)), np.zeros((N + 1, m, nv)))
    for (held, touching), ks in _groups(schedule, range(N)).items():
        parts = shooting_step_derivatives(model, X[ks, :nq], X[ks, nq:], Tau[ks], h, list(held), list(touching),
                                          schedule.kind, threads=0)
        for stacked, part in zip(out, parts):
            stacked[ks, :part.shape[1]] = part
    last = dynamics_derivatives(model, X[N, :nq], X[N, nq:], Tau[N], schedule.held[N], schedule.kind)
    for stacked, part in zip(out[2:], last):
        stacked[N, :len(part)] = part
    return out


def dynamics(model, q, v, tau, held, kind):
    """(a (nv,), lambda (m,)): the constrained dynamics with ``held`` frames, aba without."""
    if held:
        a, f = constrained_dynamics(model, q, v, tau, list(held), kind)
        return a, np.asarray(f).ravel()
    return aba(model, q, v, tau), np.zeros(0)


def dynamics_derivatives(model, q, v, tau, held, kind):
    """(a_x (nv, 2nv), a_tau (nv, nv), lambda_x (m, 2nv), lambda_tau (m, nv))."""
    if held:
        a_q, a_v, a_t, l_q, l_v, l_t = constrained_dynamics_derivatives(model, q, v, tau, list(held), kind)
        return np.hstack([a_q, a_v]), a_t, np.hstack([l_q, l_v]), l_t
    a_q, a_v, a_t = aba_derivatives(model, q, v, tau)
    nv = len(v)
    return np.hstack([a_q, a_v]), a_t, np.zeros((0, 2 * nv)), np.zeros((0, nv))
