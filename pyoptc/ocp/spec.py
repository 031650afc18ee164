"""The value types of a trajectory-optimization problem: what a Problem is made of, as plain data.

This module imports nothing else of :mod:`pyoptc.ocp` (it is the leaf every other module may
use): bounds, frame targets, goals, waypoints, path constraints, cost terms, and the
discretization choices (:class:`Collocation`: method, N and dynamics form, validated where
they are given). Sizes are (n,) for the n joints that move; SI units.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as cs
import numpy as np

TRAPEZOIDAL = "trapezoidal"
HERMITE_SIMPSON = "hermite-simpson"
METHODS = (TRAPEZOIDAL, HERMITE_SIMPSON)

FORWARD = "forward"  # a = ABA(q, v, tau) inside the defects
INVERSE = "inverse"  # a is a decision variable, tau = RNEA(q, v, a) a constraint at every point
FORMS = (FORWARD, INVERSE)

#: How a contact phase is held (the transcription option contact_constraints, see
#: pyoptc.ocp.transcription.Transcription._contact_pieces): "knots" (Hermite-Simpson: position, velocity
#: and acceleration at the knots, a velocity slack per interval, as DIRCON) or "points" (the position at
#: every collocation point, the acceleration at the phase's first one). The first is the default.
CONTACT_CONSTRAINTS = ("knots", "points")


def check_contact_constraints(value) -> str:
    """The contact_constraints option, or ValueError naming the allowed values."""
    if not isinstance(value, str) or value not in CONTACT_CONSTRAINTS:
        raise ValueError(f"contact_constraints must be one of {', '.join(map(repr, CONTACT_CONSTRAINTS))} "
                         f"(how a contact phase is held), got {value!r}")
    return value


def contact_scheme(method: str, contact_constraints: str) -> str:
    """One line saying how contact phases are held with this method and option (for summaries)."""
    if method == HERMITE_SIMPSON and contact_constraints == "knots":
        return ("contacts held at the knots (position, velocity, acceleration) with a velocity slack per interval "
                "(DIRCON; phases that begin or end at a midpoint: at every point)")
    why = " (trapezoidal)" if contact_constraints == "knots" else ""
    return f"contacts held by their position at every collocation point{why}"


def check_method(method: str) -> str:
    """The method name, or ValueError listing the known ones."""
    if method not in METHODS:
        raise ValueError(f"unknown collocation method {method!r}; use one of {', '.join(METHODS)}")
    return method


def check_form(form: str) -> str:
    """The dynamics form, or ValueError listing the known ones."""
    if form not in FORMS:
        raise ValueError(f"unknown dynamics form {form!r}; use one of {', '.join(FORMS)}")
    return form


@dataclass(frozen=True)
class Collocation:
    """How a problem is discretized (as Drake's DirectCollocation or rockit's method objects).

    method: "hermite-simpson" (separated form, default) or "trapezoidal";
    N: number of uniform intervals (>= 1);
    form: "inverse" (default: tau = RNEA(q, v, a) as constraints, linear defects) or "forward"
        (a = ABA(q, v, tau) inside the defects). Both reach the same optimum for the same method and N.
    """

    method: str = HERMITE_SIMPSON
    N: int = 50
    form: str = INVERSE

    def __post_init__(self):
        check_method(self.method)
        check_form(self.form)
        if isinstance(self.N, bool) or not isinstance(self.N, (int, np.integer)) or self.N < 1:
            raise ValueError(f"N (number of intervals) must be an integer >= 1, got {self.N!r}")
        object.__setattr__(self, "N", int(self.N))

    @property
    def midpoints(self) -> bool:
        """True when the method carries values at interval midpoints (Hermite-Simpson)."""
        return self.method == HERMITE_SIMPSON


@dataclass(frozen=True)
class Bounds:
    """Box bounds on the joint trajectories, (nv,) arrays; inf where unbounded.

    q_min <= q <= q_max [rad | m], |v| <= v_max [rad/s | m/s], |tau| <= tau_max [N m | N]."""

    q_min: np.ndarray
    q_max: np.ndarray
    v_max: np.ndarray
    tau_max: np.ndarray


@dataclass(frozen=True)
class FrameTarget:
    """A frame's origin at ``position`` (3,) [m] and/or its orientation ``rotation`` (3, 3) in the world."""

    frame: str
    position: np.ndarray | None = None
    rotation: np.ndarray | None = None


@dataclass(frozen=True)
class Waypoint:
    """A configuration q (nq,) and/or a frame target at time fraction ``fraction`` * T (0 <= fraction <= 1)."""

    fraction: float
    q: np.ndarray | None = None
    target: FrameTarget | None = None


@dataclass(frozen=True)
class Goal:
    """Final configuration q (nq,) and/or frame target; final velocity v (nv,), or None if free."""

    q: np.ndarray | None = None
    target: FrameTarget | None = None
    v: np.ndarray | None = None


@dataclass(frozen=True)
class PathConstraint:
    """lower <= function(q, v, tau) <= upper at every collocation point; (m,) arrays."""

    name: str
    function: cs.Function
    lower: np.ndarray
    upper: np.ndarray


@dataclass(frozen=True)
class CustomCost:
    """weight * integral of function(q, v, tau) dt, or weight * function(q_N, v_N, tau_N) if final."""

    name: str
    function: cs.Function
    weight: float
    final: bool = False


#: Names and meaning of the built-in cost terms (the weight multiplies each).
COST_TERMS = {
    "effort": "integral of tau^T tau dt [N^2 m^2 s]",
    "time": "final time T [s]",
    "acceleration": "integral of a^T a dt [rad^2 / s^3]",
    "torque_rate": "integral of (dtau/dt)^T (dtau/dt) dt [N^2 m^2 / s]",
    "contact_forces": "integral of sum_c |f_c|^2 dt over the contacts' forces (world frame) [N^2 s]",
    "base_orientation": "integral of 3 - trace(R_ref^T R_base) dt (~ angle^2 from R_ref) [s]",
}


POINT = "point"  # a force (3,) at the frame origin; the frame's position is held
SURFACE = "surface"  # a wrench (6,) about the frame origin; the frame's position and orientation are held
CONTACT_KINDS = (POINT, SURFACE)

#: Sides of the linearized friction cone: the pyramid inscribed in |f_t| <= mu f_n (its edges on the
#: cone), d_k . f <= mu cos(pi / sides) f_n for the unit tangent directions d_k at angles 2 pi k / sides,
#: so a force in it is in the exact cone (at most 1 - cos(pi / 8) = 7.6% conservative) and f_n >= 0
#: follows. Not the exact cone as mu^2 f_n^2 >= |f_t|^2, f_n >= 0: at f = 0 (lift-off) its gradient
#: vanishes, no direction satisfies both strictly (Mangasarian-Fromovitz fails), and IPOPT's multipliers
#: diverge; the pyramid's faces have constant gradients.
FRICTION_PYRAMID_SIDES = 8


@dataclass(frozen=True)
class Contact:
    """A frame touching the ground plane {x : n . x = height} during ``phases`` [(t0, t1), ...] [s].

    kind: "point" (force (3,) at the frame origin, position held) or "surface" (wrench (6,) about the
    frame origin, position and orientation held: a flat foot); friction: Coulomb coefficient mu > 0
    (the force in the pyramid of FRICTION_PYRAMID_SIDES sides inscribed in |f_t| <= mu f_n; a surface
    contact's torques are left free: its wrench is bounded only through its force); normal: unit (3,)
    tuple; height [m]. Forces are in the
    world frame [N, N m]. Outside its phases the force is zero and the frame stays above the plane."""

    frame: str
    phases: tuple
    kind: str = POINT
    friction: float = 1.0
    normal: tuple = (0.0, 0.0, 1.0)
    height: float = 0.0

    @property
    def size(self) -> int:
        """Entries of its force: 3 (point) or 6 (surface: [f; torque])."""
        return 3 if self.kind == POINT else 6

    def active(self, t: float, tol: float) -> bool:
        """True when t [s] lies in one of its phases (ends included, within tol)."""
        return any(t0 - tol <= t <= t1 + tol for t0, t1 in self.phases)
