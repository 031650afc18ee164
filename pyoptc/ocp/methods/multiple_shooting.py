"""Multiple shooting with exact contacts: knots only, each interval one step of pyoptc.ocp.shooting.step.

The state x_k = (q_k, v_k) at the N + 1 knots; the torques, the acceleration and the contact forces of knot k are
held over interval k (zero-order hold, crocoddyl's convention), and x_{k+1} = F_k(x_k, tau_k) is the semi-implicit
Euler step on the constrained dynamics closed on the contact manifold (the held feet projected back onto their
pose, the velocity onto the contacts' J v = 0). First order in h. Running costs: the left rectangle h L_k (exact
for held inputs). Between the knots a plan is read as the knots joined by straight lines (the Euclidean
coordinates and v) and geodesics (each quaternion), the inputs constant: continuous, and the same at the knots
as the step. Its defects are the step's (:meth:`MultipleShooting.step_defects`), not formulas on lists; the
collocation-only parts of the interface (interior points, torque rate) do not apply. This module must not import
the problem, the transcription or the solution.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..rotations import quaternion_conjugate, quaternion_exp, quaternion_log, quaternion_multiply
from .discretization import Discretization


@dataclass(frozen=True)
class MultipleShooting(Discretization):
    """Multiple shooting on N uniform intervals (Bock & Plitt 1984; crocoddyl's semi-implicit Euler, Mastalli et
    al. 2020), the contacts exact at the knots (module docstring)."""

    name = "multiple-shooting"
    interior = ()
    degree = (1, 0)
    #: solved by pyoptc.ocp.shooting (its own interior point and SQP on the Riccati recursion of pyoptc.solve_ocp_qp), not by a CasADi NLP
    shooting = True
    point_kinds = "a knot"

    def contact_scheme(self) -> str:
        return ("contacts held exactly at the knots: each step projects the held feet back onto their pose and "
                "the velocity onto their J v = 0 (multiple-shooting)")

    def defects(self, x, f, h):
        """[x_{k+1} - x_k - h f_k]: the explicit Euler part only; a plan's defects are :meth:`step_defects`."""
        return [x[1] - x[0] - h * f[0]]

    def quadrature(self, L, h):
        """h L_k (the left rectangle: exact for the inputs held over the interval)."""
        return h * L[0]

    def rate_squared_integral(self, u, h, dot):
        raise ValueError("multiple-shooting holds the torques over each interval: it has no torque-rate cost "
                         "(use method='hermite-simpson')")

    def state_at(self, s, x, f, h):
        """(1 - s) x_k + s x_{k+1}: the knots joined by straight lines."""
        return (1 - s) * x[0] + s * x[1]

    def state_rate_at(self, s, x, f, h):
        """(x_{k+1} - x_k) / h."""
        return (x[1] - x[0]) / h + 0 * s

    def input_at(self, s, u):
        """u_k (held over the interval)."""
        return u[0] + 0 * s

    def input_rate_at(self, s, u):
        return 0 * u[0] + 0 * s

    def rotation_increment(self, s, w, w_s, h, slack=None):
        raise ValueError("multiple-shooting joins the knots' orientations by geodesics (see sample)")

    def trajectory_defects(self, trajectory, layout, spec=None, model=None) -> dict:
        """x_{k+1} against the step F_k(x_k, tau_k) of pyoptc.ocp.shooting.step (the spec's contact schedule, the
        model's C++ dynamics), per interval: {"q": (N, 1, nq') the Euclidean coordinates, "v": (N, 1, nv),
        "orientation": (N, 1, 4 per quaternion) each quaternion's difference (F's sign aligned with the knot's)}."""
        from ..shooting.schedule import ContactSchedule
        from ..shooting.step import step

        if spec is None or model is None:
            raise ValueError("the multiple-shooting defects are the step's: they need the spec and the model")
        schedule = ContactSchedule.of(spec.contacts, trajectory.T, self.N)
        h, E, nq = trajectory.T / self.N, layout.euclidean, trajectory.q.shape[1]
        dq, dv = np.zeros((self.N, 1, len(E))), np.zeros((self.N, 1, trajectory.v.shape[1]))
        dr = np.zeros((self.N, 1, len(layout.quaternion)))
        for k in range(self.N):
            try:
                q1, v1, _, _ = step(model, h, trajectory.q[k], trajectory.v[k], trajectory.tau[k], schedule.held[k],
                                    schedule.touching[k], schedule.kind)
            except ValueError:  # the projection fails: the plan's knots are not consistent at all
                q1, v1 = np.full(nq, np.inf), np.full(trajectory.v.shape[1], np.inf)
            dq[k, 0] = trajectory.q[k + 1, E] - q1[E]
            dv[k, 0] = trajectory.v[k + 1] - v1
            parts = []
            for i, _ in layout.rotations:
                a, b = trajectory.q[k + 1, i:i + 4], q1[i:i + 4]
                parts.append(a - (b if a @ b >= 0 else -b))
            if parts:
                dr[k, 0] = np.concatenate(parts)
        out = {"q": dq, "v": dv}
        if layout.rotations:
            out["orientation"] = dr
        return out

    def sample(self, trajectory, t, layout) -> dict:
        """The knots joined by straight lines (Euclidean coordinates of q, v) and geodesics (each quaternion),
        a, tau and the contact forces those of the interval's first knot."""
        h, k, s = self._where(trajectory, t)
        q0, q1 = trajectory.q[k], trajectory.q[k + 1]
        q = (1 - s) * q0 + s * q1
        for i, _ in layout.rotations:  # (all rows at once: q0 Exp(s Log(q0^-1 q1)))
            relative = quaternion_multiply(quaternion_conjugate(q0[:, i:i + 4]), q1[:, i:i + 4])
            q[:, i:i + 4] = quaternion_multiply(q0[:, i:i + 4], quaternion_exp(s * quaternion_log(relative)))
        return {"q": q, "v": (1 - s) * trajectory.v[k] + s * trajectory.v[k + 1], "a": trajectory.a[k],
                "tau": trajectory.tau[k], "contact_forces": {f: v[k] for f, v in trajectory.contact_forces.items()}}
