"""The Hermite-Simpson method (separated form): knots and interval midpoints carry values.

Per interval a state x is the cubic Hermite through (x_k, f_k) and (x_{k+1}, f_{k+1}), constrained to
pass through the midpoint value x_m, and x_{k+1} - x_k is Simpson's quadrature of f; an input is the
quadratic through its knot, midpoint and knot values; running costs are integrated by Simpson's rule.
Fourth order in h for the states (Kelly 2017, sec. 4; Betts 2010, sec. 4.6). Formulas on lists over the
interval's three points [k, m, k + 1] (see :mod:`pyoptc.ocp.methods.discretization`).

It also owns two things only this method has: the fourth-order Magnus term of a floating base's
Lie-group step, and holding a contact phase at the knots with a velocity slack per interval (DIRCON,
see :mod:`pyoptc.ocp.contacts`). This module must not import the problem, the transcription or the
solution.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..rotations import cross
from .discretization import Discretization


@dataclass(frozen=True)
class HermiteSimpson(Discretization):
    """Hermite-Simpson collocation, separated form, on N uniform intervals."""

    name = "hermite-simpson"
    interior = (("_mid", 0.5),)
    degree = (3, 2)
    point_kinds = "a knot or a midpoint"

    def defects(self, x, f, h):
        """[x_m - (x_k + x_{k+1})/2 - h/8 (f_k - f_{k+1}) (the midpoint on the cubic Hermite),
        x_{k+1} - x_k - h/6 (f_k + 4 f_m + f_{k+1}) (Simpson)]."""
        (x_k, x_m, x_k1), (f_k, f_m, f_k1) = x, f
        return [x_m - 0.5 * (x_k + x_k1) - 0.125 * h * (f_k - f_k1),
                x_k1 - x_k - h / 6.0 * (f_k + 4.0 * f_m + f_k1)]

    def quadrature(self, L, h):
        """Simpson's rule h/6 (L_k + 4 L_m + L_{k+1})."""
        return h / 6.0 * (L[0] + 4.0 * L[1] + L[2])

    def rate_squared_integral(self, u, h, dot):
        """Exact for the quadratic u: h/3 (d0.d0 + d0.d1 + d1.d1), d0, d1 = du/dt at the ends."""
        u_k, u_m, u_k1 = u
        d0 = (-3.0 * u_k + 4.0 * u_m - u_k1) / h  # du/dt at the start (linear in time on the interval)
        d1 = (u_k - 4.0 * u_m + 3.0 * u_k1) / h  # ... and at the end
        return h / 3.0 * (dot(d0, d0) + dot(d0, d1) + dot(d1, d1))

    def state_at(self, s, x, f, h):
        """The cubic Hermite through (x_k, f_k) and (x_{k+1}, f_{k+1}); on a solution it passes through x_m
        with slope f_m (neither is used here)."""
        x_k, x_k1, f_k, f_k1 = x[0], x[-1], f[0], f[-1]
        s2, s3 = s * s, s * s * s
        return ((2 * s3 - 3 * s2 + 1) * x_k + (s3 - 2 * s2 + s) * h * f_k
                + (-2 * s3 + 3 * s2) * x_k1 + (s3 - s2) * h * f_k1)

    def state_rate_at(self, s, x, f, h):
        """d/dt of the cubic Hermite."""
        x_k, x_k1, f_k, f_k1 = x[0], x[-1], f[0], f[-1]
        s2 = s * s
        return ((6 * s2 - 6 * s) * x_k / h + (3 * s2 - 4 * s + 1) * f_k
                + (-6 * s2 + 6 * s) * x_k1 / h + (3 * s2 - 2 * s) * f_k1)

    def input_at(self, s, u):
        """The quadratic through u_k, u_m, u_{k+1} at s = 0, 1/2, 1."""
        u_k, u_m, u_k1 = u
        return (2 * s - 1) * (s - 1) * u_k + 4 * s * (1 - s) * u_m + s * (2 * s - 1) * u_k1

    def input_rate_at(self, s, u):
        u_k, u_m, u_k1 = u
        return (4 * s - 3) * u_k + (4 - 8 * s) * u_m + (4 * s - 1) * u_k1

    def rotation_increment(self, s, w, w_s, h, slack=None):
        """The order-2 Lie-group step plus the fourth-order Magnus commutator term (s h)^2 / 12 w_k x w(s)
        (Blanes, Casas & Ros, "Improved high order integrators based on the Magnus expansion", BIT 40,
        2000): order 4, as the Euclidean states."""
        return super().rotation_increment(s, w, w_s, h, slack) + (s * h) ** 2 / 12.0 * cross(w[0], w_s)

    # ---------------------------------------------------------------- contacts (DIRCON)

    def holds_at_knots(self, phase) -> bool:
        """contact_constraints="knots" and the phase from a knot to a later knot (a phase that begins or ends
        at a midpoint is held at every point)."""
        return (self.contact_constraints == "knots" and len(phase) >= 3
                and not phase[0][0] and not phase[-1][0])

    def slack_contacts(self, contacts: int) -> list[int]:
        """All contacts with contact_constraints="knots" (so that the defects are the same function for every
        N and T; the slacks are fixed to zero outside the intervals of knot-held phases), none otherwise."""
        return list(range(contacts)) if self.contact_constraints == "knots" else []

    def contact_scheme(self) -> str:
        if self.contact_constraints == "knots":
            return ("contacts held at the knots (position, velocity, acceleration) with a velocity slack per interval "
                    "(DIRCON; phases that begin or end at a midpoint: at every point)")
        return super().contact_scheme()

    def slack(self, trajectory, k):
        return None if trajectory.velocity_slack_mid is None else trajectory.velocity_slack_mid[k]
