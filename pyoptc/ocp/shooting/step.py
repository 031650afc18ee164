"""The exact-contact step of multiple shooting, x_{k+1} = F_k(x_k, tau_k), and its Jacobians.

Semi-implicit Euler on the constrained dynamics, closed on the contact manifold (post-stabilization: Ascher,
Chin & Reich 1994; Cline & Pai 2003), with the feet ``held`` over interval k and those ``touching`` at knot k+1:

    a, lambda = constrained_dynamics(q, v, tau, held)          (aba in flight)
    v~ = v + h a,   q~ = q (+) h v~
    q1 = q~ (+) B mu,  B = M(q~)^-1 G(q~)^T,  mu by Newton: c(q1) = c(q)     (the held feet stay where they were)
    v1 = impulse_dynamics(q1, v~, touching, restitution 0)      (J v1 = 0: the impact, or the drift removed)

c stacks the held frames' positions (point contacts) or poses (surface contacts), G = dc/dq. The position
correction is the mass-metric one (the displacement of a position-level impulse on the feet, the metric of the
velocity projection, Gauss' principle). Jacobians by the implicit function theorem (see step_derivatives). This
module computes; it must not import the problem, the transcription or the solution.
"""
from __future__ import annotations

import numpy as np

from ..._core import aba, aba_derivatives, constrained_dynamics, constrained_dynamics_derivatives, crba, frame_jacobian, frame_pose, impulse_dynamics, impulse_dynamics_derivatives, integrate, integrate_derivatives

NEWTON_TOL = 1e-13  # [m, rad]: the held frames' position error the projection stops at
NEWTON_ITERATIONS = 20


def _log3(R: np.ndarray) -> np.ndarray:
    """log of a rotation matrix (3,), the angle in [0, pi)."""
    c = np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)
    t = np.arccos(c)
    w = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return w / 2.0 if t < 1e-8 else t / (2.0 * np.sin(t)) * w


def _poses(model, q, frames, kind):
    return [frame_pose(model, q, f) for f in frames]


def _error(model, q, ref, frames, kind) -> np.ndarray:
    """c(q) - c(q_ref) (m,): positions; and log(R_ref^T R) for surface contacts."""
    out = []
    for T, Tr in zip(_poses(model, q, frames, kind), ref):
        out.append(T[:3, 3] - Tr[:3, 3])
        if kind == "surface":
            out.append(_log3(Tr[:3, :3].T @ T[:3, :3]))
    return np.concatenate(out)


def _G(model, q, frames, kind) -> np.ndarray:
    """dc/dq (m, nv) in the tangent space: world-aligned linear rows, local angular rows (surface)."""
    rows = []
    for f in frames:
        J = frame_jacobian(model, q, f, "world_aligned")
        rows.append(J[:3])
        if kind == "surface":
            rows.append(frame_pose(model, q, f)[:3, :3].T @ J[3:])
    return np.vstack(rows)


def _B(model, q, frames, kind) -> np.ndarray:
    return np.linalg.solve(crba(model, q), _G(model, q, frames, kind).T)


def _project(model, q_ref, q_tilde, frames, kind):
    """(q1, mu, B): q~ (+) B mu with c(q1) = c(q_ref); ValueError naming the failure."""
    ref = _poses(model, q_ref, frames, kind)
    B = _B(model, q_tilde, frames, kind)
    mu, q = np.zeros(B.shape[1]), q_tilde
    r = _error(model, q, ref, frames, kind)
    for _ in range(NEWTON_ITERATIONS):
        if np.abs(r).max() <= NEWTON_TOL:
            return q, mu, B
        D1 = integrate_derivatives(model, q_tilde, B @ mu)[1]
        mu = mu - np.linalg.solve(_G(model, q, frames, kind) @ D1 @ B, r)
        q = integrate(model, q_tilde, B @ mu)
        if not np.all(np.isfinite(q)):
            break
        r = _error(model, q, ref, frames, kind)
    raise ValueError(f"the held frames' position projection did not converge (|c - c_ref| = {np.abs(r).max():.1e}): "
                     "the step moves the held feet too far; raise N or give a closer first guess")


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


def step(model, h: float, q, v, tau, held, touching, kind):
    """(q1 (nq,), v1 (nv,), a (nv,), lambda (m,)) of one interval (module docstring)."""
    a, lam = dynamics(model, q, v, tau, held, kind)
    v1 = v + h * a
    q1 = integrate(model, q, h * v1)
    if held:
        q1 = _project(model, q, q1, held, kind)[0]
    if touching:
        v1 = impulse_dynamics(model, q1, v1, list(touching), 0.0, kind)[0]
    return q1, v1, a, lam


def step_derivatives(model, h: float, q, v, tau, held, touching, kind, eps: float = 1e-7):
    """(q1, v1, a, lambda, F_x (2nv, 2nv), F_tau (2nv, nv), a_x, a_tau, lambda_x, lambda_tau) of one interval.

    With D0, D1 integrate's Jacobians: the Euler part dq~ = D0 dq + h D1 dv~, dv~ = dv + h da. The projection, by
    the implicit function theorem on c(q~ (+) B(q~) mu) = c(q): with P0, P1 integrate's Jacobians at (q~, B mu),
    K = P1 B, G1 = G(q1), dq1 = (I - K (G1 K)^-1 G1)(P0 + P1 d(B mu)/dq~) dq~ + K (G1 K)^-1 G(q) dq. The velocity
    projection: dv1 = dv+/dq dq1 + dv+/dv- dv~ (impulse_dynamics_derivatives)."""
    nv = len(v)
    a, lam = dynamics(model, q, v, tau, held, kind)
    a_x, a_t, l_x, l_t = dynamics_derivatives(model, q, v, tau, held, kind)
    v_t = v + h * a
    q_t = integrate(model, q, h * v_t)
    D0, D1 = integrate_derivatives(model, q, h * v_t)
    dv_x = np.hstack([np.zeros((nv, nv)), np.eye(nv)]) + h * a_x
    dv_t = h * a_t
    dq_x = np.hstack([D0, np.zeros((nv, nv))]) + h * D1 @ dv_x
    dq_t = h * D1 @ dv_t
    q1 = q_t
    if held:
        q1, mu, B = _project(model, q, q_t, held, kind)
        P0, P1 = integrate_derivatives(model, q_t, B @ mu)
        E = np.eye(nv)
        dBmu = np.array([(_B(model, integrate(model, q_t, eps * E[i]), held, kind)
                          - _B(model, integrate(model, q_t, -eps * E[i]), held, kind)) @ mu / (2 * eps)
                         for i in range(nv)]).T
        K = P1 @ B
        G1 = _G(model, q1, held, kind)
        KS = K @ np.linalg.inv(G1 @ K)
        P = (np.eye(nv) - KS @ G1) @ (P0 + P1 @ dBmu)
        dq_x = P @ dq_x
        dq_x[:, :nv] += KS @ _G(model, q, held, kind)
        dq_t = P @ dq_t
    v1 = v_t
    if touching:
        v1 = impulse_dynamics(model, q1, v_t, list(touching), 0.0, kind)[0]
        Iq, Iv = impulse_dynamics_derivatives(model, q1, v_t, list(touching), 0.0, kind)[:2]
        dv_x = Iq @ dq_x + Iv @ dv_x
        dv_t = Iq @ dq_t + Iv @ dv_t
    return q1, v1, a, lam, np.vstack([dq_x, dv_x]), np.vstack([dq_t, dv_t]), a_x, a_t, l_x, l_t
