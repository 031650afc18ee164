"""The trapezoidal method: knots only, x' integrated by the trapezoidal rule between them.

Per interval a state x is quadratic (the integral of its linear rate f) and an input u linear; a running
cost is integrated by the trapezoidal rule. Second order in h. Formulas on lists over the interval's two
points [k, k + 1] (see :mod:`pyoptc.ocp.methods.discretization`); this module must not import the
problem, the transcription or the solution.
"""
from __future__ import annotations

from dataclasses import dataclass

from .discretization import Discretization


@dataclass(frozen=True)
class Trapezoidal(Discretization):
    """Trapezoidal collocation on N uniform intervals (Kelly 2017, sec. 3; Betts 2010, sec. 4.6)."""

    name = "trapezoidal"
    interior = ()
    degree = (2, 1)

    def defects(self, x, f, h):
        """[x_{k+1} - x_k - h/2 (f_k + f_{k+1})]."""
        return [x[1] - x[0] - 0.5 * h * (f[0] + f[1])]

    def quadrature(self, L, h):
        """h/2 (L_k + L_{k+1})."""
        return 0.5 * h * (L[0] + L[1])

    def rate_squared_integral(self, u, h, dot):
        """|u_{k+1} - u_k|^2 / h (u linear)."""
        d = u[1] - u[0]
        return dot(d, d) / h

    def state_at(self, s, x, f, h):
        """x_k + h f_k s + h (f_{k+1} - f_k) s^2 / 2 (the integral of the linear f)."""
        return x[0] + h * f[0] * s + 0.5 * h * (f[1] - f[0]) * s * s

    def state_rate_at(self, s, x, f, h):
        """f_k + (f_{k+1} - f_k) s."""
        return f[0] + (f[1] - f[0]) * s

    def input_at(self, s, u):
        """u_k + (u_{k+1} - u_k) s."""
        return u[0] + (u[1] - u[0]) * s

    def input_rate_at(self, s, u):
        """u_{k+1} - u_k (per unit s)."""
        return u[1] - u[0] + 0 * s
