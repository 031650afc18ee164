"""The cost terms of a :class:`pyoptc.ocp.problem.Problem`: ``minimize_effort``, ``minimize_time``,
``minimize_acceleration``, ``minimize_torque_rate``, ``minimize_contact_forces``,
``minimize_base_orientation``, ``minimize_centroidal_momentum``, ``minimize_state_deviation`` and user costs
(``minimize``).

Each setter checks its weight (:func:`pyoptc.ocp.checks.cost_weight`) and records it in the problem's
``cost_weights`` (or ``custom_costs``); what the terms mean in the NLP is
:mod:`pyoptc.ocp.transcription`'s. A mixin of Problem: it reads the problem's attributes and must not
transcribe or solve.
"""
from __future__ import annotations

import numpy as np

from .checks import bound_vector, cost_weight, rotation, user_function
from .spec import COST_TERMS, CustomCost, StateReference


#: the largest reference coordinate and weight of minimize_state_deviation: beyond any robot's configuration, and
#: (w (q - q_ref))^2 stays far from overflowing
STATE_DEVIATION_MAX = 1e9


class CostTerms:
    """Problem's cost setters (a mixin of :class:`pyoptc.ocp.problem.Problem`)."""


    def _set_cost(self, term: str, weight) -> "Problem":
        self.cost_weights[term] = cost_weight(weight, f"minimize_{term}")
        return self

    def minimize_effort(self, weight: float = 1.0) -> "Problem":
        """Add weight * integral of tau^T tau dt (replaces an earlier effort weight). Returns self."""
        return self._set_cost("effort", weight)

    def minimize_time(self, weight: float = 1.0) -> "Problem":
        """Add weight * T (needs a free final time, T=(t_min, t_max)). Returns self."""
        if not self.free_time:
            raise ValueError("minimize_time needs a free final time: Problem(model, N, T=(t_min, t_max))")
        return self._set_cost("time", weight)

    def minimize_acceleration(self, weight: float = 1.0) -> "Problem":
        """Smoothness: add weight * integral of a^T a dt. Returns self."""
        return self._set_cost("acceleration", weight)

    def minimize_torque_rate(self, weight: float = 1.0) -> "Problem":
        """Smoothness: add weight * integral of |dtau/dt|^2 dt (exact for the method's tau interpolant).
        Returns self."""
        return self._set_cost("torque_rate", weight)

    @staticmethod
    def _new_name(name: str, taken: list[str], what: str) -> str:
        if not isinstance(name, str) or not name.isidentifier():
            raise ValueError(f"{what} name must be an identifier (letters, digits, _), got {name!r}")
        if name in taken:
            raise ValueError(f"{what} name {name!r} is already used")
        return name

    def minimize(self, fn, weight: float = 1.0, *, final: bool = False, name: str | None = None) -> "Problem":
        """Add a user cost: weight * integral of fn(q, v, tau) dt, or weight * fn(q, v, tau) at the
        final knot if ``final``. fn: a casadi.Function or a callable on CasADi symbols returning a
        scalar (q, v, tau of size nq; ``prob.frame_position(frame)`` helps). Returns self."""
        name = self._new_name(name or f"custom_{len(self.custom_costs)}", list(COST_TERMS) +
                              [c.name for c in self.custom_costs], "cost")
        function = user_function(fn, self.nq, self.nv, f"cost {name}")
        if function.numel_out(0) != 1:
            raise ValueError(f"cost {name}: must be a scalar, got {function.size_out(0)}")
        self.custom_costs.append(CustomCost(name, function, cost_weight(weight, f"cost {name}"), bool(final)))
        return self

    def minimize_contact_forces(self, weight: float = 1.0) -> "Problem":
        """Add weight * integral of sum over contacts of |f_c|^2 dt [N^2 s] (wrenches: |f|^2 + |torque|^2):
        spreads the load over the contacts. Returns self."""
        if not self.contacts:
            raise ValueError("minimize_contact_forces: define contacts first (prob.contact(...))")
        return self._set_cost("contact_forces", weight)

    def minimize_base_orientation(self, weight: float = 1.0, orientation=None) -> "Problem":
        """Base-orientation regularizer: add weight * integral of (3 - trace(R_ref^T R_base)) dt, which is
        2 (1 - cos angle) ~ angle^2 [rad^2 s] for the base's rotation angle away from ``orientation``
        (a (3, 3) rotation or a quaternion [qx qy qz qw]; default upright, the identity). Needs a floating
        base. Returns self."""
        if not self.floating_base:
            raise ValueError("minimize_base_orientation needs a floating base "
                             "(Model.from_urdf(..., floating_base=True))")
        self.base_reference = np.eye(3) if orientation is None else rotation(orientation)
        return self._set_cost("base_orientation", weight)

    def minimize_centroidal_momentum(self, weight: float = 1.0) -> "Problem":
        """Centroidal-momentum regularizer: add weight * integral of h_G^T h_G dt, h_G = [linear momentum
        [kg m/s]; angular momentum about the center of mass [kg m^2/s]] in world axes (Orin, Goswami and
        Lee 2013; pyoptc.centroidal_momentum), which damps the whole robot's motion, e.g. the swing of a
        legged plan. Returns self."""
        return self._set_cost("centroidal_momentum", weight)

    def minimize_state_deviation(self, weight: float = 1.0, *, reference=None, configuration_weights=1.0,
                                 velocity_weights=1.0) -> "Problem":
        """State regularization, the posture and damping term of legged plans (crocoddyl's state residual
        under a weighted quadratic activation): add weight * integral of |w_q * e(q)|^2 + |w_v * v|^2 dt.

        e(q) (nv,) is q's deviation from ``reference`` (nq,; default: the start given so far) in the
        tangent space, as pyoptc.difference(model, reference, q) orders it: a 1-dof joint's q - q_ref; a
        floating base's position R_ref^T (p - p_ref) [m] (the reference base's axes) and rotation 2 vec(
        quat_ref^-1 (x) quat) (the rotation vector to third order in the angle, its squared norm exactly
        2 (1 - cos angle), smooth everywhere and the same for either quaternion sign); a ball joint's
        rotation likewise. configuration_weights w_q, velocity_weights w_v: a number or (nv,) (>= 0, in
        v's order, prob.v_names) [1/m, 1/rad; s/m, s/rad]. The reference velocity is rest. Returns self."""
        if reference is None:
            if self.q0 is None:
                raise ValueError("minimize_state_deviation: give reference= (nq,) or call prob.start(q0) first "
                                 "(the default reference is the start)")
            reference = self.q0
        q_ref = self._configuration(reference, "minimize_state_deviation reference")
        weights = [bound_vector(w, self.nv, f"minimize_state_deviation {what}", nonnegative=True)
                   for w, what in ((configuration_weights, "configuration_weights"),
                                   (velocity_weights, "velocity_weights"))]
        for x, what in zip([q_ref] + weights, ("reference", "configuration_weights", "velocity_weights")):
            if not np.all(np.abs(x) <= STATE_DEVIATION_MAX):
                raise ValueError(f"minimize_state_deviation {what}: entries must be finite and at most "
                                 f"{STATE_DEVIATION_MAX:g} in size (the cost would overflow), got "
                                 f"{x[np.flatnonzero(~(np.abs(x) <= STATE_DEVIATION_MAX))[0]]:g} at "
                                 f"{np.flatnonzero(~(np.abs(x) <= STATE_DEVIATION_MAX)).tolist()}")
        self.state_reference = StateReference(q_ref, *weights)
        return self._set_cost("state_deviation", weight)
