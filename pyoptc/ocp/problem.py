"""What is wanted: a trajectory-optimization problem for a robot, as the user builds it.

A :class:`Problem` collects the horizon, the boundary conditions, waypoints, bounds, costs, path
constraints and contacts, checking each at the call that defines it (``ValueError`` naming the
problem; the checks are in :mod:`pyoptc.ocp.checks` and :mod:`pyoptc.ocp.contacts`). It does not build
an NLP: :meth:`Problem.spec` checks that it is complete, diagnoses it and freezes it into a
:class:`pyoptc.ocp.spec.ProblemSpec`, the one thing the rest of the pipeline reads —
spec -> :mod:`pyoptc.ocp.transcription` (on a method of :mod:`pyoptc.ocp.methods`) -> a solver
backend (:mod:`pyoptc.ocp.solver`) -> :class:`pyoptc.ocp.solution.Solution`. :meth:`Problem.solve` runs
that chain. Nothing downstream imports or calls this module.

Sizes: ``nq == nv`` is the number of joints that move (the model's joints minus
``locked_joints``), in ``prob.joint_names`` order. Units are SI: q [rad | m], v [rad/s | m/s],
a [rad/s^2 | m/s^2], tau [N m | N], t and T [s].

A floating base (``Model.from_urdf(path, floating_base=True)``): q (nq = 7 + joints,) = [base
position, unit quaternion [qx qy qz qw], joints], v and tau (nv = 6 + joints,) with the base rows
first (linear and angular velocity in the base frame); the names of the entries are
``prob.q_names`` / ``prob.v_names``. The base has no motor: tau's first six rows are 0, so the
robot moves through its contacts (:meth:`Problem.contact`). The orientation is integrated by a
Lie-group step (see :mod:`pyoptc.ocp.floating_base`); goals on the base are frame goals on the base link
(``goal(frame="base_link", position=..., orientation=...)``), or a whole q (its quaternion's sign
matters: give the one of the start's hemisphere).

Bounds from the URDF (``model.lower_position_limit`` ... ``effort_limit``):

- ``inf`` means unbounded;
- an effort or velocity limit of 0 is read as "not specified" (URDF parsers write 0 when the
  attribute is missing, and a joint that may not move or push would be locked instead): that
  bound is dropped, with a ``UserWarning`` naming the joints;
- a position range of zero width (lower == upper, what URDF parsers write for a revolute joint
  without lower/upper) is read the same way: unbounded, with a warning. Lock such a joint with
  ``locked_joints`` if it really must not move.

Override any of them with :meth:`Problem.set_bounds`.

Dynamics are the model's (as pyoptc.rnea computes them): with ``model.joint_friction`` on, the
URDF damping and friction act; give Coulomb friction a smoothing (``coulomb_smoothing > 0``)
for the NLP, since c sign(v) is not differentiable at rest.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import replace
from pathlib import Path
from typing import Mapping

import casadi as cs
import numpy as np

from .._core import Model
from ..model.locking import check_locked_joints, full_configuration, lock_joints
from . import description, diagnosis, serialization
from .checks import bound_vector, rotation, urdf_bounds, user_function, vector
from .collision import CollisionAvoidance
from .costs import CostTerms
from .contacts import contact_conflicts, make_contact
from .dynamics import RobotDynamics
from .floating_base import coordinate_names
from .backends import backend_for
from .methods import DEFAULT_METHOD, Collocation, check_contact_constraints
from .spec import (INVERSE, Bounds, Contact, CustomCost, FrameTarget, Goal, PathConstraint,
                   ProblemSpec, Waypoint, structure)
from .shooting import ShootingInteriorPoint, ShootingSQP, ShootingTranscription
from .transcription import Transcription

# --------------------------------------------------------------------------- the problem


class Problem(CostTerms, CollisionAvoidance):
    """A point-to-point motion of a robot, to be solved by direct collocation.

    model: the robot (pyoptc.Model; a floating base moves through its contacts, see :meth:`contact`).
    N: number of collocation intervals (>= 1), uniform in time — the default discretization, with
       ``method`` ("hermite-simpson") and ``form`` ("inverse"): ``prob.collocation``, a
       :class:`~pyoptc.ocp.spec.Collocation`; ``prob.solve(N=..., method=..., form=...)`` overrides
       any of them for one solve (no new Problem needed to refine N or switch methods).
    T: horizon [s] — a number (fixed) or (t_min, t_max) for a free final time with
       0 <= t_min <= t_max < inf (t_min = 0 is replaced by 1e-6 * t_max, so the step stays
       positive; t_min = t_max fixes T).
    locked_joints: {joint name: position} — these joints are frozen (turned into fixed joints of
       a reduced model, see ``prob.reduced_model``); q, v, tau of the problem and its solution
       are those of the remaining joints, ``prob.joint_names``.

    Then: ``start`` (required), ``goal``, ``waypoint``, ``set_bounds``, ``minimize_*``,
    ``path_constraint``, ``avoid`` / ``avoid_self_collision`` (:mod:`pyoptc.ocp.collision`), and ``solve``.
    """

    def __init__(self, model: Model, N: int, T, *, locked_joints: Mapping[str, float] | None = None,
                 method: str = DEFAULT_METHOD, form: str = INVERSE):
        if not isinstance(model, Model):
            raise ValueError(f"model must be a pyoptc.Model, got {type(model).__name__}")
        self.floating_base = bool(model.floating_base)
        self.collocation = Collocation(method, N, form)
        self.model = model
        self.locked_joints = check_locked_joints(model, locked_joints or {})
        self.reduced_model = lock_joints(model, self.locked_joints)
        if self.reduced_model.nv == 0:
            raise ValueError(f"the model has no joint that moves (nq = nv = 0: a single fixed body"
                             f"{', or every joint locked' if self.locked_joints else ''}): there is no motion to "
                             "plan (load it with floating_base=True for a free body)")
        self.t_min, self.t_max = self._horizon(T)
        kinds = dict(zip(self.reduced_model.body_joint_names, self.reduced_model.body_joint_types))
        self.joint_names: list[str] = [j for j in self.reduced_model.joint_names if kinds.get(j) != "free_flyer"]
        #: the ball joints (q: a unit quaternion [qx qy qz qw], v: the angular velocity in the child frame)
        self.ball_joints: list[str] = [j for j in self.joint_names if kinds.get(j) == "spherical"]
        self.nq, self.nv = self.reduced_model.nq, self.reduced_model.nv
        #: names of q's and of v's (and tau's) entries: the joints, after the base coordinates if floating
        self.q_names, self.v_names = coordinate_names(self.joint_names, self.floating_base, self.ball_joints)
        self.actuated = np.asarray(self.reduced_model.actuated, dtype=bool)
        joint_of_v = [None] * (6 if self.floating_base else 0) + [  # (the base is no joint)
            j for j in self.joint_names for _ in range(3 if j in self.ball_joints else 1)]
        self.passive_joints = list(dict.fromkeys(j for j, a in zip(joint_of_v, self.actuated) if not a and j))
        self.bounds, self.bound_notes = urdf_bounds(self.reduced_model, self.q_names, self.v_names)
        if self.bound_notes:
            warnings.warn("; ".join(self.bound_notes), UserWarning, stacklevel=2)
        if model.joint_friction and model.coulomb_smoothing == 0 and np.any(np.asarray(model.friction) > 0):
            warnings.warn("the model's Coulomb friction c sign(v) is not differentiable at v = 0, which IPOPT "
                          "needs; use model.copy_with(coulomb_smoothing=eps) (c tanh(v / eps))",
                          UserWarning, stacklevel=2)
        self.q0: np.ndarray | None = None
        self.v0: np.ndarray | None = None
        self.goal_spec: Goal | None = None
        self.waypoints: list[Waypoint] = []
        self.cost_weights: dict[str, float] = {}
        self.custom_costs: list[CustomCost] = []
        self.path_constraints: list[PathConstraint] = []
        self.contacts: list[Contact] = []
        #: the reference orientation (3, 3) of minimize_base_orientation
        self.base_reference = np.eye(3)
        #: the reference and weights of minimize_state_deviation (a spec.StateReference) or None
        self.state_reference = None
        #: defaults for solve(): {"ipopt": {IPOPT options}, "hessian": ..., "contact_constraints": "knots" | "points",
        #: ...} (serialization.SOLVER_OPTIONS; checked by solve(), to_dict() and from_dict())
        self.solver_options: dict = {}
        self._dynamics: RobotDynamics | None = None
        self._transcriptions: dict = {}

    # ---------------------------------------------------------------- horizon and bounds

    @staticmethod
    def _horizon(T) -> tuple[float, float]:
        if isinstance(T, (tuple, list, np.ndarray)):
            if len(T) != 2:
                raise ValueError(f"T: a free final time is given as (t_min, t_max), got {T!r}")
            t_min, t_max = float(T[0]), float(T[1])
            if not (math.isfinite(t_max) and t_max > 0):
                raise ValueError(f"T: t_max must be finite and > 0, got {T[1]!r}")
            if not (math.isfinite(t_min) and 0 <= t_min <= t_max):
                raise ValueError(f"T: need 0 <= t_min <= t_max, got ({T[0]!r}, {T[1]!r})")
            return max(t_min, 1e-6 * t_max), t_max
        try:
            T = float(T)
        except (TypeError, ValueError):
            raise ValueError(f"T must be a number [s] or (t_min, t_max), got {T!r}") from None
        if not (math.isfinite(T) and T > 0):
            raise ValueError(f"T (horizon) must be finite and > 0, got {T!r}")
        return T, T

    @property
    def free_time(self) -> bool:
        """True when the final time is a decision variable (T given as (t_min, t_max))."""
        return self.t_min < self.t_max

    def set_bounds(self, *, q_min=None, q_max=None, v_max=None, tau_max=None) -> "Problem":
        """Override bounds (scalars broadcast; inf = unbounded): q_min <= q <= q_max, |v| <= v_max,
        |tau| <= tau_max. Sizes (nq,) for q, (nv,) for v and tau. A passive joint's tau stays 0 whatever
        tau_max says (declare
        passive joints in the model: ModelBuilder.add_link(actuated=False), copy_with(passive_joints=)).
        Returns self."""
        n = self.nv
        new = {}
        if q_min is not None:
            new["q_min"] = bound_vector(q_min, self.nq, "q_min", nonnegative=False)
        if q_max is not None:
            new["q_max"] = bound_vector(q_max, self.nq, "q_max", nonnegative=False)
        if v_max is not None:
            new["v_max"] = bound_vector(v_max, n, "v_max", nonnegative=True)
        if tau_max is not None:
            new["tau_max"] = np.where(self.actuated, bound_vector(tau_max, n, "tau_max", nonnegative=True), 0.0)
        bounds = replace(self.bounds, **new)
        bad = np.flatnonzero(bounds.q_min > bounds.q_max)
        if bad.size:
            raise ValueError(f"q_min > q_max for joints {[self.q_names[i] for i in bad]}")
        if self.q0 is not None:
            self._check_start(self.q0, self.v0, bounds)
        self.bounds = bounds
        return self

    # ---------------------------------------------------------------- boundary conditions

    def _check_start(self, q0, v0, bounds: Bounds) -> None:
        b = bounds
        tol = 1e-9
        out = np.flatnonzero((q0 < b.q_min - tol) | (q0 > b.q_max + tol))
        if out.size:
            details = "; ".join(f"{self.q_names[i]} = {q0[i]:.6g} not in [{b.q_min[i]:.6g}, {b.q_max[i]:.6g}]"
                                for i in out)
            raise ValueError(f"start configuration outside the position bounds: {details}")
        out = np.flatnonzero(np.abs(v0) > b.v_max + tol)
        if out.size:
            details = "; ".join(f"{self.v_names[i]}: |{v0[i]:.6g}| > {b.v_max[i]:.6g}" for i in out)
            raise ValueError(f"start velocity outside the velocity bounds: {details}")

    def _configuration(self, q, what: str) -> np.ndarray:
        """A (nq,) configuration whose quaternions (base, ball joints) have unit norm (to 1e-6; normalized)."""
        q = vector(q, self.nq, what)
        for k in self.reduced_model.quaternion_indices:
            norm = np.linalg.norm(q[k:k + 4])
            if abs(norm - 1.0) > 1e-6:
                raise ValueError(f"{what}: the quaternion q[{k}:{k + 4}] = [{', '.join(self.q_names[k:k + 4])}] "
                                 f"must have unit norm, got norm {norm:.6g}")
            q[k:k + 4] /= norm
        return q

    def start(self, q0, v0=None) -> "Problem":
        """Initial state: configuration q0 (nq,) and velocity v0 (nv,) (at rest if None). Returns self.

        Raises ValueError if the start lies outside the bounds (the start is the robot's
        current state, not something the optimizer can change)."""
        q0 = self._configuration(q0, "start q0")
        v0 = np.zeros(self.nv) if v0 is None else vector(v0, self.nv, "start v0")
        self._check_start(q0, v0, self.bounds)
        self.q0, self.v0 = q0, v0
        return self

    def _frame_target(self, frame, position, orientation, what: str) -> FrameTarget | None:
        if frame is None:
            if position is not None or orientation is not None:
                raise ValueError(f"{what}: position/orientation given without frame=")
            return None
        if not isinstance(frame, str) or not self.model.has_frame(frame):
            raise ValueError(f"{what}: unknown frame {frame!r}; frames: {', '.join(self.model.frame_names)}")
        if position is None and orientation is None:
            raise ValueError(f"{what}: frame {frame!r} given without position= or orientation=")
        return FrameTarget(frame, None if position is None else vector(position, 3, f"{what} position"),
                           None if orientation is None else rotation(orientation))

    def goal(self, q=None, *, frame: str | None = None, position=None, orientation=None,
             final_velocity="zero") -> "Problem":
        """Final conditions (replacing any earlier goal). Returns self.

        q: final configuration (nq,), and/or
        frame, position (3,) [m], orientation ((3, 3) rotation or quaternion [qx, qy, qz, qw]):
           the pose of a frame of the model in the world at the final time;
        final_velocity: "zero" (at rest), "free", or a velocity (nv,).

        A goal outside the bounds is not an error here: the solve reports it infeasible."""
        q = None if q is None else self._configuration(q, "goal q")
        target = self._frame_target(frame, position, orientation, "goal")
        if isinstance(final_velocity, str):
            if final_velocity not in ("zero", "free"):
                raise ValueError(f"final_velocity must be 'zero', 'free' or a vector, got {final_velocity!r}")
            v = np.zeros(self.nv) if final_velocity == "zero" else None
        else:
            v = vector(final_velocity, self.nv, "goal final_velocity")
        if q is None and target is None and v is None:
            raise ValueError("goal: give q=, or frame= with position=/orientation=, or a final velocity")
        self.goal_spec = Goal(q, target, v)
        return self

    def waypoint(self, fraction: float, q=None, *, frame: str | None = None, position=None,
                 orientation=None) -> "Problem":
        """Pass through configuration q (nq,) and/or put ``frame`` at position/orientation at time
        fraction * T (0 <= fraction <= 1), on the collocation polynomial. Returns self."""
        fraction = float(fraction)
        if not 0.0 <= fraction <= 1.0:
            raise ValueError(f"waypoint: time fraction must be in [0, 1], got {fraction}")
        q = None if q is None else self._configuration(q, "waypoint q")
        target = self._frame_target(frame, position, orientation, "waypoint")
        if q is None and target is None:
            raise ValueError("waypoint: give q= and/or frame= with position=/orientation=")
        self.waypoints.append(Waypoint(fraction, q, target))
        return self

    def path_constraint(self, fn, lower=-np.inf, upper=np.inf, *, name: str | None = None) -> "Problem":
        """Require lower <= fn(q, v, tau) <= upper at every collocation point (knots, and interval
        midpoints for Hermite-Simpson). fn as in :meth:`minimize`, returning (m,); lower/upper
        scalars or (m,). Example: keep the hand above a table at z = 0.1 m:
        ``prob.path_constraint(lambda q, v, tau: prob.frame_position("panda_hand")(q)[2], lower=0.1)``.
        Returns self."""
        name = self._new_name(name or f"path_{len(self.path_constraints)}",
                              [c.name for c in self.path_constraints], "path constraint")
        function = user_function(fn, self.nq, self.nv, f"path constraint {name}")
        m = function.numel_out(0)
        lo = bound_vector(lower, m, f"path constraint {name} lower", nonnegative=False)
        hi = bound_vector(upper, m, f"path constraint {name} upper", nonnegative=False)
        if np.any(lo == np.inf) or np.any(hi == -np.inf):
            raise ValueError(f"path constraint {name}: a lower bound of +inf or an upper bound of -inf "
                             "can never hold (use -inf / +inf for a side without a bound)")
        if np.any(lo > hi):
            raise ValueError(f"path constraint {name}: lower > upper at {np.flatnonzero(lo > hi).tolist()}")
        self.path_constraints.append(PathConstraint(name, function, lo, hi))
        return self

    # ---------------------------------------------------------------- contacts (a floating base)

    def contact(self, frame: str, phases, *, kind: str = "point", friction: float = 1.0, normal=(0.0, 0.0, 1.0),
                height: float = 0.0) -> "Problem":
        """``frame`` touches the ground plane {x : normal . x = height} during ``phases`` [(t0, t1), ...] [s]
        (0 <= t0 <= t1 <= T, not overlapping; a phase holds the collocation points t0 <= t <= t1). Returns self.

        kind "point": a force f (3,) at the frame's origin (a foot ball, a hand); "surface": a wrench
        [f; torque] (6,) about the frame's origin (a flat foot; its torques are not bounded by a foot size).
        During a phase the frame stays where it touched down (position, and for a surface its orientation,
        held; at the first point of the phase it is on the plane, at rest), the force is a decision
        variable in the friction pyramid inscribed in the cone |f_t| <= friction * f_n, f_n = normal . f
        (8 sides: pyoptc.ocp.spec.FRICTION_PYRAMID_SIDES; f_n >= 0 with it), entering the dynamics
        through the frame's Jacobian (RNEA or ABA with the wrench as fext). Outside its phases
        the force is 0 and the frame stays above the plane (normal . p >= height). Forces are in the world
        frame [N, N m]: ``Solution.contact_forces[frame]``. Needs a fixed horizon T."""
        self.contacts.append(make_contact(self.model, frame, phases, kind=kind, friction=friction, normal=normal,
                                          height=height, T=self.t_max, free_time=self.free_time,
                                          defined=self.contacts))
        return self

    # ---------------------------------------------------------------- dynamics and kinematics

    @property
    def dynamics(self) -> RobotDynamics:
        """The CasADi dynamics of the reduced model, from pyoptc.symbolic (built on first use)."""
        if self._dynamics is None:
            self._dynamics = RobotDynamics.from_model(self.reduced_model)
        return self._dynamics

    def frame_position(self, frame: str) -> cs.Function:
        """casadi.Function q (nq,) -> (3,) world position of ``frame`` [m], for user costs/constraints."""
        if not self.model.has_frame(frame):
            raise ValueError(f"unknown frame {frame!r}; frames: {', '.join(self.model.frame_names)}")
        return self.dynamics.frame_position(frame)

    def frame_rotation(self, frame: str) -> cs.Function:
        """casadi.Function q (nq,) -> (3, 3) world rotation of ``frame``."""
        if not self.model.has_frame(frame):
            raise ValueError(f"unknown frame {frame!r}; frames: {', '.join(self.model.frame_names)}")
        return self.dynamics.frame_rotation(frame)

    def full_configuration(self, q) -> np.ndarray:
        """Configurations of the original model from (…, nq) reduced ones (locked joints filled in)."""
        return full_configuration(self.model, self.locked_joints, q)

    @property
    def N(self) -> int:
        """Number of intervals of the default discretization (``prob.collocation.N``)."""
        return self.collocation.N

    # ---------------------------------------------------------------- solving

    def structure(self) -> tuple:
        """What the NLP's structure depends on (which goals, targets, waypoints, cost terms and path
        constraints exist) — not the numbers, which are solve-time data. Transcriptions are cached on it."""
        return structure(self.goal_spec, self.waypoints, self.cost_weights, self.custom_costs, self.path_constraints,
                         self.contacts)

    def check_complete(self) -> None:
        """ValueError if the problem cannot be transcribed yet (no start, no cost and no goal)."""
        if self.q0 is None:
            raise ValueError("no start state: call prob.start(q0) before solving")
        if not any(self.cost_weights.values()) and not self.custom_costs and self.goal_spec is None:
            raise ValueError("nothing to optimize: give a goal or a cost (prob.minimize_effort(), ...)")
        self.check_clearance()

    def _snapshot(self) -> ProblemSpec:
        """The problem as a ProblemSpec, without the checks and the diagnosis (see spec())."""
        return ProblemSpec(
            model=self.model, reduced_model=self.reduced_model, joint_names=self.joint_names, q_names=self.q_names,
            v_names=self.v_names, floating_base=self.floating_base, t_min=self.t_min, t_max=self.t_max,
            bounds=self.bounds, q0=self.q0, v0=self.v0, goal=self.goal_spec, waypoints=self.waypoints,
            cost_weights=self.cost_weights, custom_costs=self.custom_costs, path_constraints=self.path_constraints,
            contacts=self.contacts, base_reference=self.base_reference,
            state_reference=self.state_reference, locked_joints=self.locked_joints,
            actuated=self.actuated, passive_joints=self.passive_joints, ball_joints=self.ball_joints,
            solver_options=serialization.check_solver_options(self.solver_options))

    def spec(self) -> ProblemSpec:
        """The problem checked and frozen (a :class:`pyoptc.ocp.spec.ProblemSpec`): every check and the
        diagnosis run here (ValueError if it is incomplete, see :meth:`check_complete`, or if the start, the
        goal or a waypoint contradicts a contact, naming the frame and the gap: see
        pyoptc.ocp.contacts.contact_conflicts; ``spec.hints``: :meth:`diagnose`), and what comes after — the
        transcription, the solver, the solution — reads only this value, never the Problem. Later edits of
        the Problem do not change it; it pickles."""
        self.check_complete()
        snapshot = self._snapshot()
        conflicts = contact_conflicts(snapshot)
        if conflicts:
            raise ValueError("the contacts conflict with the problem: " + "; ".join(conflicts))
        return replace(snapshot, hints=tuple(diagnosis.hints(snapshot)), notes=tuple(diagnosis.notes(snapshot)))

    def diagnose(self) -> list[str]:
        """Readable reasons why the problem may be infeasible, found on the data without solving (see
        pyoptc.ocp.diagnosis.hints): Problem.solve reports them as a UserWarning before IPOPT starts, and a
        failed Solution's message repeats them."""
        return diagnosis.hints(self._snapshot())

    def discretization(self, method: str | None = None, form: str | None = None, *, N: int | None = None,
                       collocation: Collocation | None = None, dynamics=None, _caller_depth: int = 0) -> Collocation:
        """The Collocation (method, N, form) a solve uses: ``collocation`` (default ``prob.collocation``)
        with the given fields replaced. A string ``dynamics`` is the deprecated spelling of ``form``."""
        if isinstance(dynamics, str):
            warnings.warn("the dynamics= keyword with 'forward' or 'inverse' is now form= (dynamics= means the "
                          "CasADi dynamics, a RobotDynamics)", DeprecationWarning, stacklevel=2 + _caller_depth)
            if form is not None and form != dynamics:
                raise ValueError(f"form={form!r} and dynamics={dynamics!r} disagree")
            form = dynamics
        elif dynamics is not None and not isinstance(dynamics, RobotDynamics):
            raise ValueError(f"dynamics= takes the CasADi dynamics (a pyoptc.ocp.RobotDynamics), got "
                             f"{type(dynamics).__name__}; the dynamics form is form= ('forward' or 'inverse')")
        base = self.collocation if collocation is None else collocation
        if not isinstance(base, Collocation):
            raise ValueError(f"collocation must be a pyoptc.ocp.Collocation, got {type(base).__name__}")
        changes = {k: v for k, v in (("method", method), ("form", form), ("N", N)) if v is not None}
        return replace(base, **changes) if changes else base  # (replace validates the new values)

    def _transcription(self, spec: ProblemSpec, collocation: Collocation, dynamics, options: dict):
        if "contact_constraints" in options:
            check_contact_constraints(options["contact_constraints"])
        method = collocation.discretization(options.get("contact_constraints", "knots"))
        if method.shooting:
            if options or dynamics is not None:
                given = sorted(options) + (["casadi_dynamics"] if dynamics is not None else [])
                raise ValueError(f"method={method.name!r} has no transcription options ({', '.join(given)}): "
                                 "they are the CasADi collocation NLP's")
            return ShootingTranscription(spec, method)
        key = (collocation, spec.structure, id(dynamics), repr(sorted(options.items())))
        if key not in self._transcriptions:
            self._transcriptions = {k: t for k, t in self._transcriptions.items() if k[1] == spec.structure}
            self._transcriptions[key] = Transcription(spec, collocation, dynamics or self.dynamics, **options)
        return self._transcriptions[key]

    def transcribe(self, method: str | None = None, form: str | None = None, *, N: int | None = None,
                   collocation: Collocation | None = None, casadi_dynamics: RobotDynamics | None = None,
                   dynamics=None, _caller_depth: int = 0, **options) -> Transcription:
        """The NLP of this problem (a :class:`pyoptc.ocp.transcription.Transcription` of :meth:`spec`),
        cached: it is rebuilt only when the discretization or the structure changes (start, goal values,
        bounds and weights are data). method / form / N / collocation: see :meth:`discretization`;
        dynamics (or casadi_dynamics): a RobotDynamics to build on instead of pyoptc.symbolic's.

        options: see Transcription (hessian, compile, cache_dir, expand, use_map, map_parallelization,
        enforce_between, contact_constraints)."""
        collocation = self.discretization(method, form, N=N, collocation=collocation, dynamics=dynamics,
                                          _caller_depth=_caller_depth + 1)
        casadi_dynamics = dynamics if isinstance(dynamics, RobotDynamics) else casadi_dynamics
        return self._transcription(self.spec(), collocation, casadi_dynamics, options)

    def solve(self, method: str | None = None, form: str | None = None, *, N: int | None = None,
              collocation: Collocation | None = None, guess=None, verbose: bool = False,
              ipopt_options: dict | None = None, solver=None, dynamics=None, **options):
        """Check and freeze the problem (:meth:`spec`), transcribe it (or reuse the cached NLP), solve it;
        returns a Solution.

        method: "hermite-simpson" or "trapezoidal"; form: "inverse" (a is a decision variable and
            tau = RNEA(q, v, a) a constraint at every collocation point; the defects are linear, the
            NLP functions about 4x cheaper than forward) or "forward" (x' = (v, ABA(q, v, tau))
            inside the defects) — both have the same optimum for the same method and N; N: intervals.
            Each defaults to ``prob.collocation`` (set by Problem(..., N, method=, form=)); or give a
            whole ``collocation=Collocation(method, N, form)``.
        guess: None (linear interpolation start -> goal), or a previous Solution (warm start, also
            across N, method and form).
        solver: the backend, "ipopt" (default), "fatrop" (FATROP on the NLP's stage form, see
            pyoptc.ocp.fatrop) or a :class:`pyoptc.ocp.solver.Solver` (e.g. ``IpoptSolver(options)``,
            ``FatropSolver(options)``, used as given); with method="multiple-shooting" its own
            "interior-point" (the default from its first guess) or "sqp" (the default with ``guess=``: its
            QPs warm start from the last one's active set, where an interior point starts again from its first
            barrier parameter; measured on benchmarks/bench_legged.py, docs/speed.md); verbose: show the
            solver's iteration log.
        ipopt_options: IPOPT options, e.g. {"max_iter": 500, "tol": 1e-6} (over the defaults).
        options: transcription options, see :class:`pyoptc.ocp.transcription.Transcription`:
            hessian="exact"|"gauss-newton"|"limited-memory", compile=False, cache_dir=None, expand=False,
            use_map=True, map_parallelization="serial", enforce_between=0, contact_constraints="knots"
            (or "points": how a contact phase is held), casadi_dynamics=None (a RobotDynamics to
            build on instead of pyoptc.symbolic's).
        dynamics: a RobotDynamics (as casadi_dynamics); a string is the deprecated spelling of form.

        ``prob.solver_options`` gives defaults for ipopt_options ("ipopt") and the options.

        Never raises on solver failure: see Solution.success / status / message."""
        spec = self.spec()
        ipopt_defaults, defaults = spec.options()
        options = {**defaults, **options}
        casadi_dynamics = options.pop("casadi_dynamics", None)
        casadi_dynamics = dynamics if isinstance(dynamics, RobotDynamics) else casadi_dynamics
        collocation = self.discretization(method, form, N=N, collocation=collocation, dynamics=dynamics,
                                          _caller_depth=1)
        if solver is None and collocation.discretization().shooting:  # (an interior point warm starts poorly)
            solver = ShootingInteriorPoint.name if guess is None else ShootingSQP.name
        backend = backend_for(solver, ipopt_options, ipopt_defaults, verbose)
        transcription = self._transcription(spec, collocation, casadi_dynamics, options)
        for text in diagnosis.before_solve(spec):  # cheap checks first: say it now, not after IPOPT's iteration limit
            warnings.warn(text, UserWarning, stacklevel=2)
        return transcription.solve(spec, guess=guess, solver=backend)

    # ---------------------------------------------------------------- as data (see pyoptc.ocp.serialization)

    def __getstate__(self) -> dict:
        return serialization.pickle_state(self)  # (without the caches: rebuilt on first use)

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state, _dynamics=None, _transcriptions={})

    def to_dict(self) -> dict:
        """The whole description as plain data (robot parameters included); ValueError naming a custom
        cost or path constraint, which is not data."""
        return serialization.to_dict(self)

    @classmethod
    def from_dict(cls, d: dict, base_dir=None) -> "Problem":
        """The Problem of :meth:`to_dict` (or a hand-written description: see pyoptc.ocp.serialization)."""
        return serialization.from_dict(cls, d, base_dir)

    def to_json(self, path=None) -> str | None:
        """:meth:`to_dict` as JSON text, written to ``path`` (atomically), or returned when no path is given."""
        return self._write(path, "json")

    @classmethod
    def from_json(cls, path, *, max_bytes: int | None = None) -> "Problem":
        return cls.from_dict(serialization.read(path, "json", max_bytes), base_dir=Path(path).parent)

    def to_yaml(self, path=None) -> str | None:
        """:meth:`to_dict` as YAML text (needs PyYAML), written to ``path`` (atomically), or returned when no
        path is given."""
        return self._write(path, "yaml")

    def _write(self, path, fmt: str) -> str | None:
        text = serialization.dumps(self.to_dict(), fmt)
        if path is None:
            return text
        serialization.write_text(path, text)
        return None

    @classmethod
    def from_yaml(cls, path, *, max_bytes: int | None = None) -> "Problem":
        return cls.from_dict(serialization.read(path, "yaml", max_bytes), base_dir=Path(path).parent)

    def describe(self) -> str:
        """A short text summary of the problem: sizes, horizon, costs, goal, waypoints, contacts, options
        (pyoptc.ocp.description)."""
        return description.describe(self)

    def __repr__(self) -> str:
        return description.short(self)

    def _repr_html_(self) -> str:
        return description.html(self)
