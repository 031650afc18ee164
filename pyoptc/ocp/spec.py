"""The value types of a trajectory-optimization problem, and the problem itself as one frozen value.

The parts (bounds, frame targets, goals, waypoints, path constraints, cost terms, contacts) and
:class:`ProblemSpec`, what :meth:`pyoptc.ocp.Problem.spec` returns once every check and the diagnosis
have run: the whole description a transcription, a solver and a solution need, frozen (its arrays
read-only copies, its sequences tuples) and picklable, so a spec taken from a Problem is not changed
by later edits of that Problem. This module must not import anything else of :mod:`pyoptc.ocp` (it is
the leaf every other module may use) and checks nothing (the Problem checks; a spec is checked data). Sizes
are (n,) for the n joints that move; SI units.
"""
from __future__ import annotations

from dataclasses import dataclass, fields, is_dataclass, replace

import casadi as cs
import numpy as np

FORWARD = "forward"  # a = ABA(q, v, tau) inside the defects
INVERSE = "inverse"  # a is a decision variable, tau = RNEA(q, v, a) a constraint at every point
FORMS = (FORWARD, INVERSE)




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
class StateReference:
    """The reference and weights of the state-deviation cost (Problem.minimize_state_deviation): q (nq,) the
    reference configuration, configuration_weights (nv,) and velocity_weights (nv,), >= 0."""

    q: np.ndarray
    configuration_weights: np.ndarray
    velocity_weights: np.ndarray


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
    "centroidal_momentum": "integral of h_G^T h_G dt, h_G = [linear; angular about the CoM] momentum [kg^2 m^2 / s]",
    "state_deviation": "integral of |w_q e(q)|^2 + |w_v v|^2 dt, e(q) the tangent deviation from a reference "
                       "configuration (Problem.minimize_state_deviation) [s]",
}


POINT = "point"  # a force (3,) at the frame origin; the frame's position is held
SURFACE = "surface"  # a wrench (6,) about the frame origin; the frame's position and orientation are held
CONTACT_KINDS = (POINT, SURFACE)



@dataclass(frozen=True)
class Contact:
    """A frame touching the ground plane {x : n . x = height} during ``phases`` [(t0, t1), ...] [s].

    kind: "point" (force (3,) at the frame origin, position held) or "surface" (wrench (6,) about the
    frame origin, position and orientation held: a flat foot); friction: Coulomb coefficient mu > 0
    (the force in the pyramid of pyoptc.ocp.contacts.FRICTION_PYRAMID_SIDES sides inscribed in
    |f_t| <= mu f_n; a surface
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


# --------------------------------------------------------------------------- the problem as a value


def frozen(value):
    """A read-only copy of a value: arrays copied and made read-only, lists and tuples as tuples, the value
    types above rebuilt from frozen fields; anything else (models, CasADi functions, numbers) as it is."""
    if isinstance(value, np.ndarray):
        out = value.copy()
        out.setflags(write=False)
        return out
    if isinstance(value, (list, tuple)):
        return tuple(frozen(v) for v in value)
    if is_dataclass(value) and not isinstance(value, type) and not isinstance(value, ProblemSpec):
        return replace(value, **{f.name: frozen(getattr(value, f.name)) for f in fields(value)})
    return value


def structure(goal, waypoints, cost_weights: dict, custom_costs, path_constraints, contacts) -> tuple:
    """What an NLP's structure depends on (which goals, targets, waypoints, cost terms, path constraints and
    contacts exist), not the numbers, which are solve-time data: transcriptions are cached on it."""
    def kind(target):
        return None if target is None else (target.frame, target.position is not None, target.rotation is not None)

    return (None if goal is None else (goal.q is not None, goal.v is not None, kind(goal.target)),
            tuple((wp.fraction, wp.q is not None, kind(wp.target)) for wp in waypoints),
            tuple(sorted(term for term, weight in cost_weights.items() if weight)),
            tuple((c.name, id(c.function), c.final) for c in custom_costs),
            tuple((c.name, id(c.function)) for c in path_constraints),
            tuple((c.frame, c.phases, c.kind, c.friction, tuple(c.normal), c.height) for c in contacts))


@dataclass(frozen=True)
class ProblemSpec:
    """A trajectory-optimization problem as a checked, frozen value (see the module docstring).

    model: the robot as given (a pyoptc.Model); reduced_model: the one solved on (``locked_joints``
    fixed); either None only in a spec read from a solution file without a model. locked_joints:
    ((name, position), ...). joint_names: the joints that move; q_names, v_names: the names of q's and
    v's entries (a floating base's coordinates first); actuated (nv,) bool (None when unknown);
    passive_joints: the joints without a motor; ball_joints: those whose q is a unit quaternion [qx qy qz qw]
    (see coordinate_names). t_min, t_max [s]: the horizon (equal: fixed).
    bounds, q0 (nq,), v0 (nv,) (None: no start), goal, waypoints, cost_weights ((term, weight), ...)
    of the built-in terms, custom_costs, path_constraints, contacts, base_reference (3, 3) (the
    base-orientation cost's), state_reference (the state-deviation cost's :class:`StateReference`, or None).
    solver_options: Problem.solver_options frozen (see :meth:`options`).
    hints: the diagnosis (why the problem may be infeasible, found without solving); notes: facts about the
    ends that may explain a failed solve (pyoptc.ocp.diagnosis.notes)."""

    model: object
    reduced_model: object
    joint_names: tuple
    q_names: tuple
    v_names: tuple
    floating_base: bool
    t_min: float
    t_max: float
    bounds: Bounds | None = None
    q0: np.ndarray | None = None
    v0: np.ndarray | None = None
    goal: Goal | None = None
    waypoints: tuple = ()
    cost_weights: tuple = ()
    custom_costs: tuple = ()
    path_constraints: tuple = ()
    contacts: tuple = ()
    base_reference: np.ndarray | None = None
    state_reference: StateReference | None = None
    locked_joints: tuple = ()
    actuated: np.ndarray | None = None
    passive_joints: tuple = ()
    ball_joints: tuple = ()
    solver_options: tuple = ()
    hints: tuple = ()
    notes: tuple = ()

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, dict):
                value = tuple((k, tuple(v.items()) if isinstance(v, dict) else v) for k, v in value.items())
            object.__setattr__(self, f.name, frozen(value))
        if self.base_reference is None:
            object.__setattr__(self, "base_reference", frozen(np.eye(3)))

    def __setstate__(self, state: dict) -> None:  # (unpickled arrays are writable: freeze them again)
        for name, value in state.items():
            object.__setattr__(self, name, frozen(value))

    @property
    def nq(self) -> int:
        """Position coordinates of the model solved on (len(q_names))."""
        return len(self.q_names)

    @property
    def nv(self) -> int:
        """Velocity coordinates of the model solved on (len(v_names))."""
        return len(self.v_names)

    @property
    def ball_quaternions(self) -> list[int]:
        """The q index of each ball joint's quaternion (its entries named <joint>_qx ... <joint>_qw)."""
        first = {f"{j}_qx" for j in self.ball_joints}
        return [i for i, name in enumerate(self.q_names) if name in first]

    @property
    def free_time(self) -> bool:
        """True when the final time is a decision variable (t_min < t_max)."""
        return self.t_min < self.t_max

    @property
    def weights(self) -> dict[str, float]:
        """{term: weight} of every cost term, the built-in ones and the custom ones."""
        return {**dict(self.cost_weights), **{c.name: c.weight for c in self.custom_costs}}

    @property
    def locked(self) -> dict[str, float]:
        """{joint: position} of the locked joints."""
        return dict(self.locked_joints)

    def options(self) -> tuple[dict, dict]:
        """(IPOPT options, transcription options) of the solver options, as fresh dicts."""
        options = {k: dict(v) if k == "ipopt" else v for k, v in self.solver_options}
        return options.pop("ipopt", {}), options

    @property
    def structure(self) -> tuple:
        """See :func:`structure`."""
        return structure(self.goal, self.waypoints, dict(self.cost_weights), self.custom_costs,
                         self.path_constraints, self.contacts)
