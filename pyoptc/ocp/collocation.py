"""The two collocation methods as formulas: defects, quadrature, interpolants.

Written once with plain arithmetic so the same code runs on numpy arrays (sampling and
verifying a solution) and on CasADi symbols (building the NLP). Notation follows Kelly,
"An Introduction to Trajectory Optimization" (SIAM Review 2017), and Betts, "Practical
Methods for Optimal Control" (2010):

- one interval [t_k, t_k + h]; the normalized time inside it is s = (t - t_k) / h in [0, 1];
- x is a state component and f its time derivative (for x = q, f = v; for x = v, f = a);
- u is an input-like quantity (tau, and a as a function of time).

Trapezoidal: x quadratic and u linear per interval; knots only.
Hermite-Simpson (separated form): x cubic Hermite and u quadratic per interval; knots and
interval midpoints (subscript m) carry values.
"""
from __future__ import annotations

import numpy as np

from .spec import HERMITE_SIMPSON, TRAPEZOIDAL

# (method names are validated once, where they are given: pyoptc.ocp.spec.Collocation)


# --------------------------------------------------------------------------- defects


def trapezoidal_defect(x_k, f_k, x_k1, f_k1, h):
    """x_{k+1} - x_k - h/2 (f_k + f_{k+1}) (zero on a feasible trajectory)."""
    return x_k1 - x_k - 0.5 * h * (f_k + f_k1)


def hermite_midpoint_defect(x_k, f_k, x_m, x_k1, f_k1, h):
    """x_m - [(x_k + x_{k+1})/2 + h/8 (f_k - f_{k+1})]: the midpoint lies on the cubic Hermite."""
    return x_m - 0.5 * (x_k + x_k1) - 0.125 * h * (f_k - f_k1)


def simpson_defect(x_k, f_k, f_m, x_k1, f_k1, h):
    """x_{k+1} - x_k - h/6 (f_k + 4 f_m + f_{k+1}): Simpson quadrature of the derivative."""
    return x_k1 - x_k - h / 6.0 * (f_k + 4.0 * f_m + f_k1)


# --------------------------------------------------------------------------- quadrature


def quadrature(method: str, L_k, L_m, L_k1, h):
    """Integral over one interval of a running cost with values L_k, (L_m), L_{k+1} [unit*s].

    Trapezoidal rule, or Simpson's rule for Hermite-Simpson (L_m is ignored by trapezoidal)."""
    if method == TRAPEZOIDAL:
        return 0.5 * h * (L_k + L_k1)
    return h / 6.0 * (L_k + 4.0 * L_m + L_k1)


def rate_squared_integral(method: str, u_k, u_m, u_k1, h, dot):
    """Exact integral over one interval of |du/dt|^2 for the method's input interpolant.

    dot(a, b) is the inner product for the array type at hand (numpy or CasADi)."""
    if method == TRAPEZOIDAL:
        d = u_k1 - u_k
        return dot(d, d) / h
    d0 = (-3.0 * u_k + 4.0 * u_m - u_k1) / h  # du/dt at the start (linear in time on the interval)
    d1 = (u_k - 4.0 * u_m + 3.0 * u_k1) / h  # ... and at the end
    return h / 3.0 * (dot(d0, d0) + dot(d0, d1) + dot(d1, d1))


# --------------------------------------------------------------------------- interpolants


def state_at(method: str, s, x_k, f_k, f_m, x_k1, f_k1, h):
    """The collocation polynomial of a state at normalized time s (scalar or broadcastable).

    Trapezoidal: x_k + h f_k s + h (f_{k+1} - f_k) s^2 / 2 (the integral of the linear f).
    Hermite-Simpson: the cubic Hermite through (x_k, f_k) and (x_{k+1}, f_{k+1}); on a solution
    it passes through x_m with slope f_m (f_m is unused here)."""
    if method == TRAPEZOIDAL:
        return x_k + h * f_k * s + 0.5 * h * (f_k1 - f_k) * s * s
    s2, s3 = s * s, s * s * s
    return ((2 * s3 - 3 * s2 + 1) * x_k + (s3 - 2 * s2 + s) * h * f_k
            + (-2 * s3 + 3 * s2) * x_k1 + (s3 - s2) * h * f_k1)


def state_rate_at(method: str, s, x_k, f_k, f_m, x_k1, f_k1, h):
    """d/dt of :func:`state_at` (the interpolant's own slope, compared with f for the collocation error)."""
    if method == TRAPEZOIDAL:
        return f_k + (f_k1 - f_k) * s
    s2 = s * s
    return ((6 * s2 - 6 * s) * x_k / h + (3 * s2 - 4 * s + 1) * f_k
            + (-6 * s2 + 6 * s) * x_k1 / h + (3 * s2 - 2 * s) * f_k1)


def input_at(method: str, s, u_k, u_m, u_k1):
    """The input interpolant at normalized time s: linear (trapezoidal) or the quadratic through
    u_k, u_m, u_{k+1} at s = 0, 1/2, 1 (Hermite-Simpson)."""
    if method == TRAPEZOIDAL:
        return u_k + (u_k1 - u_k) * s
    return (2 * s - 1) * (s - 1) * u_k + 4 * s * (1 - s) * u_m + s * (2 * s - 1) * u_k1


def input_rate_at(method: str, s, u_k, u_m, u_k1):
    """d/ds of :func:`input_at` (per unit normalized time; divide by h for d/dt)."""
    if method == TRAPEZOIDAL:
        return u_k1 - u_k + 0 * s
    return (4 * s - 3) * u_k + (4 - 8 * s) * u_m + (4 * s - 1) * u_k1


def degree(method: str) -> tuple[int, int]:
    """Polynomial degree per interval of the (state, input) interpolants: (2, 1) or (3, 2)."""
    return (2, 1) if method == TRAPEZOIDAL else (3, 2)


def bernstein_interior(d: int, x_a, dx_a, x_b, dx_b, ds):
    """Interior Bernstein control points of a polynomial of degree d <= 3 on a piece of length ds in
    s, from its values x and slopes dx = dx/ds at the piece's ends: [] (d = 1), [x_a + ds/2 dx_a]
    (d = 2), [x_a + ds/3 dx_a, x_b - ds/3 dx_b] (d = 3). The polynomial lies in the convex hull of
    its control points (Farouki, "The Bernstein polynomial basis: a centennial retrospective",
    CAGD 2012), so bounding them bounds the whole piece."""
    if d == 1:
        return []
    if d == 2:
        return [x_a + ds / 2 * dx_a]
    return [x_a + ds / 3 * dx_a, x_b - ds / 3 * dx_b]


def quadrature_weights(method: str, N: int):
    """Weights (per unit step h) of :func:`quadrature` over N intervals: (knot (N+1,), midpoint (N,)).

    The integral of a running cost is h * (knot_weights @ L_knots + mid_weights @ L_mids)."""
    knots, mids = np.zeros(N + 1), np.zeros(N)
    for k in range(N):  # the rule applied to unit values, interval by interval
        knots[k] += quadrature(method, 1.0, 0.0, 0.0, 1.0)
        knots[k + 1] += quadrature(method, 0.0, 0.0, 1.0, 1.0)
        mids[k] += quadrature(method, 0.0, 1.0, 0.0, 1.0) if method == HERMITE_SIMPSON else 0.0
    return knots, mids
