"""What came out: the optimized trajectory, its interpolation, checks against the C++ core, plots, files.

A :class:`Solution` holds the values at the knots (and, for Hermite-Simpson, at the interval
midpoints), samples them with the interpolation the collocation method implies
(:meth:`Solution.sample`), verifies them with the C++ core (:meth:`Solution.verify`), plots them
against the bounds and saves them as CSV or JSON. Arrays are (points, n) in SI units
(see :mod:`pyoptc.ocp.problem`).
"""
from __future__ import annotations

import csv
import json
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._core import aba, frame_jacobian, frame_pose, rnea
from .._core import crba
from ..sim.control import ComputedTorque, PDFeedforward
from ..sim.simulation import SimulationResult, simulate
from . import base as fb
from . import collocation as col
from ..model.locking import full_configuration
from .serialization import dumps, targets_from_data, targets_to_data
from .spec import Collocation, contact_scheme

#: IPOPT return status -> what it means for the user.
STATUS_MESSAGES = {
    "Solve_Succeeded": "optimal solution found",
    "Solved_To_Acceptable_Level": "solved to IPOPT's acceptable tolerance only (less accurate than requested)",
    "Infeasible_Problem_Detected": "IPOPT found the constraints locally infeasible: no motion satisfies the "
                                   "boundary conditions, bounds and dynamics from this start",
    "Restoration_Failed": "IPOPT's restoration phase failed: the problem is probably infeasible "
                          "(or badly scaled)",
    "Maximum_Iterations_Exceeded": "IPOPT stopped at its iteration limit (max_iter) before converging",
    "Maximum_CpuTime_Exceeded": "IPOPT stopped at its CPU-time limit before converging",
    "Maximum_WallTime_Exceeded": "IPOPT stopped at its wall-time limit before converging",
    "Search_Direction_Becomes_Too_Small": "IPOPT's steps became too small to make progress",
    "Diverging_Iterates": "the iterates diverged (unbounded problem or very bad scaling)",
    "Not_Enough_Degrees_Of_Freedom": "more equality constraints than free variables",
    "Invalid_Number_Detected": "a function returned NaN or inf during the solve",
    "Error_In_Step_Computation": "IPOPT could not compute a step (singular KKT system)",
    "Feasible_Point_Found": "a feasible point was found (not optimized)",
    "User_Requested_Stop": "stopped by a callback",
    "Invalid_Option": "an IPOPT option is invalid",
}


@dataclass(frozen=True)
class Sample:
    """Trajectory values at times t (k,) [s]: q (k, nq), v, a, tau (k, nv) — or (nq,), (nv,) for a scalar t;
    contact_forces {frame: (k, 3 | 6)} in the world frame [N, N m] (empty without contacts)."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray
    contact_forces: dict = field(default_factory=dict)


@dataclass
class Verification:
    """The solution checked with the C++ core (pyoptc.rnea / pyoptc.aba), not with the NLP's functions.

    rnea_defect: max over collocation points of |RNEA(q, v, a) - tau| [N m | N]; per_point: (points,)
    rollout_q_error / rollout_v_error: max over knots of |x_rollout - x_planned| [rad | m], [rad/s | m/s]
        for the open-loop RK4 rollout of tau(t) (``substeps`` steps per interval) with pyoptc.simulate (C++)
    rollout_q, rollout_v: (N+1, n) rolled-out states at the knots
    collocation_error: (N, 2n) integral over each interval of |d/dt x_interp - f(x_interp, tau_interp)|
        for x = (q, v) (Kelly 2017, sec. 4.3/5.3), with f from C++ ABA
    bound_violation: {"q", "v", "tau"}: largest excess over the bounds at the collocation points (0 = within)
    boundary_error: {"start_q", "start_v", "goal_q", "goal_v", "goal_position", "goal_orientation",
        "waypoint_<i>_q", ...}: max abs error where the problem specifies a value, on the sampled
        trajectory (orientation: rotation angle [rad])

    With a floating base or contacts, the RNEA residual includes the contact wrenches (C++
    pyoptc.rnea with fext), and:
    base_residual: max over points of |RNEA(q, v, a, fext)[0:6]| [N, N m] (the unactuated base: ~0);
    quaternion_norm_error: max over points of | |quaternion| - 1 |;
    contact: {frame: {"cone_margin": min over its active points of mu f_n - |f_t| [N] (>= 0: inside the
        cone), "normal_force_min": min f_n [N] (>= 0: unilateral), "slip": max distance of the frame
        from its position at the phase's first point [m] (and "rotation_slip" [rad] for a surface
        contact), "penetration": max depth below the plane over all points [m] (0: none),
        "touchdown_speed": max |frame velocity| at the phases' first points [m/s]}}.
    The open-loop rollout needs a fixed base without contacts (pyoptc.simulate has no contact model): it
    is NaN otherwise.
    """

    rnea_defect: float
    rnea_defect_per_point: np.ndarray
    rollout_q_error: float
    rollout_v_error: float
    rollout_q: np.ndarray
    rollout_v: np.ndarray
    collocation_error: np.ndarray
    bound_violation: dict
    boundary_error: dict
    substeps: int = 10
    between: dict = field(default_factory=dict)
    points: int = 10
    base_residual: float = 0.0
    quaternion_norm_error: float = 0.0
    contact: dict = field(default_factory=dict)
    floating_base: bool = False

    @property
    def worst_between(self) -> "Excess | None":
        """The largest relative excess on the dense interpolation, or None when every bound holds."""
        over = [e for e in self.between.values() if e.amount > 0]
        return max(over, key=lambda e: e.relative) if over else None

    def __str__(self) -> str:
        bounds = ", ".join(f"{k} {v:.2e}" for k, v in self.bound_violation.items())
        boundary = ", ".join(f"{k} {v:.2e}" for k, v in self.boundary_error.items())
        worst = self.worst_between
        dense = f"worst {worst}" if worst else "none"
        legged = ""
        if self.contact or self.floating_base:
            contacts = "; ".join(f"{frame}: " + ", ".join(f"{k} {v:.2e}" for k, v in c.items())
                                 for frame, c in self.contact.items())
            legged = (f"base residual {self.base_residual:.2e}; |quaternion| - 1 {self.quaternion_norm_error:.2e}"
                      + (f"; contacts {contacts}" if contacts else "") + "; ")
        rollout = (f"RK4 rollout drift q {self.rollout_q_error:.2e}, v {self.rollout_v_error:.2e} "
                   f"({self.substeps} substeps/interval)" if not np.isnan(self.rollout_q_error) else
                   "no RK4 rollout (it needs a fixed base without contacts)")
        return (f"{legged}C++ RNEA defect {self.rnea_defect:.2e}; {rollout}; collocation error "
                f"{self.collocation_error.sum():.2e}; bound excess at the collocation points: {bounds}; "
                f"between them ({self.points} points/interval): {dense}; boundary errors: {boundary}")


@dataclass(frozen=True)
class Excess:
    """How far a trajectory goes past one bound: ``amount`` (in the bound's unit, 0 = within), ``relative``
    = amount / |limit| (inf for a limit of 0), at time ``t`` [s], ``where`` (a joint, or a path
    constraint's row), past ``limit``."""

    what: str
    amount: float
    relative: float
    t: float
    where: str
    limit: float

    def __str__(self) -> str:
        rel = f" ({100 * self.relative:.3g}% of the limit)" if np.isfinite(self.relative) else ""
        return (f"{self.what} of {self.where} past its limit {self.limit:.6g} by {self.amount:.3g}{rel} "
                f"at t = {self.t:.4g} s")


def contact_fext(model, q, forces: dict) -> dict:
    """World contact forces as the C++ core's fext at configuration q (nq,): {frame: f (3,) or [f; torque]
    (6,) at the frame's origin, world axes} -> {link: wrench (6,) in the link's frame about its origin},
    [R_L^T f; R_L^T (torque + (p - p_L) x f)] (Featherstone 2008, sec. 2.8: moving a force's reference
    point). Frames fixed to the world (no link) feel nothing."""
    out = {}
    for frame, f in forces.items():
        body = model.frame_body(frame)
        if body < 0:
            continue
        link = model.body_names[body]
        w = np.zeros(6)
        w[:len(f)] = f
        T_link = frame_pose(model, q, link)
        R, r = T_link[:3, :3], frame_pose(model, q, frame)[:3, 3] - T_link[:3, 3]
        out[link] = out.get(link, 0.0) + np.concatenate([R.T @ w[:3], R.T @ (w[3:] + np.cross(r, w[:3]))])
    return out


def _rotation_angle(R: np.ndarray) -> float:
    return float(np.arccos(np.clip(0.5 * (np.trace(R) - 1.0), -1.0, 1.0)))


class Solution:
    """Result of Problem.solve: a (possibly failed) optimized trajectory, as plain data.

    success (bool), status (IPOPT's return status), message (readable), iterations,
    solve_time [s] (the solver call), build_time [s] (spent building the NLP and the solver for
    this solve: 0 when a cached NLP and solver were reused),
    cost (objective value), cost_terms ({term: unweighted value}), cost_weights ({term: weight}), T [s],
    t (N+1,), q, v, a, tau (N+1, n) at the knots; t_mid, q_mid, v_mid, a_mid, tau_mid (N, n)
    at the interval midpoints (Hermite-Simpson, else None); collocation (method, N, form),
    joint_names, stats (IPOPT/CasADi statistics), timing ({"nlp_functions", "ipopt", ...} [s]).

    What verify(), plot() and full_q() need is kept as it was at solve time: ``model`` (the model
    solved on: the reduced one when joints are locked), ``full_model`` and ``locked_joints``
    ({name: position}), ``bounds``, ``start`` (q0, v0), ``goal``, ``waypoints`` and ``path_constraints``.
    A solution read from JSON (:meth:`from_json`) has them all but the models (give ``model=``) and the
    path constraints. ``passive_joints``: the
    joints without a motor, whose tau is 0 in the plan (their rows of tau are not decisions).

    ``warnings``: what makes the plan doubtful although IPOPT converged (found by
    :meth:`quality_warnings` at solve time, also issued as UserWarning): the interpolation breaking a
    bound between collocation points, a large collocation error (N too small), torque chatter.

    A floating base (``floating_base``): q (., nq) = [base position, quaternion [qx qy qz qw], joints],
    v, a, tau (., nv) with the base rows first (v_lin, w in the base frame; tau's base rows are 0, the base
    has no motor). ``contacts`` (pyoptc.ocp.spec.Contact) and ``contact_forces`` {frame: (N+1, 3 | 6)}:
    each contact's force (or wrench [f; torque]) in the world frame [N, N m] at the frame's origin, zero
    outside its phases (``contact_forces_mid`` at the midpoints). ``velocity_slack_mid`` (N, nv) or None:
    with Hermite-Simpson and contacts held at the knots (DIRCON, see pyoptc.ocp.transcription), the
    correction sum_c J_c(q_m)^T gamma_c of the configuration's rate at each midpoint in the Simpson
    quadrature of q (the rate there is v_mid + velocity_slack_mid; it vanishes as N grows); None: zero.
    ``contact_constraints``: the transcription option the contacts were held with ("knots" or "points",
    pyoptc.ocp.spec.CONTACT_CONSTRAINTS; None without contacts), saved with the plan; :meth:`summary`
    says what it meant for this method.

    A failed solve keeps IPOPT's last iterate (all NaN if CasADi itself failed).
    """

    def __init__(self, *, collocation: Collocation, T: float, t, q, v, a, tau, t_mid=None, q_mid=None,
                 v_mid=None, a_mid=None, tau_mid=None, success=False, status="", message="", iterations=0,
                 solve_time=0.0, build_time=0.0, cost=float("nan"), cost_terms=None, cost_weights=None,
                 joint_names=None, stats=None, model=None, full_model=None, locked_joints=None, bounds=None,
                 start=None, goal=None, waypoints=(), path_constraints=(), warnings=(), passive_joints=(),
                 floating_base=False, contacts=(), contact_forces=None, contact_forces_mid=None,
                 velocity_slack_mid=None, contact_constraints=None):
        self.collocation = collocation
        self.contact_constraints = None if contact_constraints is None else str(contact_constraints)
        self.T = float(T)
        self.t, self.q, self.v, self.a, self.tau = (np.asarray(x, dtype=float) for x in (t, q, v, a, tau))
        mids = (t_mid, q_mid, v_mid, a_mid, tau_mid)
        self.t_mid, self.q_mid, self.v_mid, self.a_mid, self.tau_mid = (
            None if x is None else np.asarray(x, dtype=float) for x in mids)
        self.velocity_slack_mid = None if velocity_slack_mid is None else np.asarray(velocity_slack_mid, dtype=float)
        self.success, self.status, self.message = bool(success), str(status), str(message)
        self.iterations, self.solve_time, self.build_time = int(iterations), float(solve_time), float(build_time)
        self.cost = float(cost)
        self.cost_terms = dict(cost_terms or {})
        self.cost_weights = dict(cost_weights or {})
        joints = self.q.shape[1] - (7 if floating_base else 0)
        self.joint_names = list(joint_names or [f"joint{j}" for j in range(joints)])
        self.stats = dict(stats or {})
        self.model = model
        self.full_model = full_model if full_model is not None else model
        self.locked_joints = dict(locked_joints or {})
        self.bounds = bounds
        self.start = start
        self.goal = goal
        self.waypoints = list(waypoints)
        self.path_constraints = list(path_constraints)
        self.passive_joints = list(passive_joints)
        self.warnings = list(warnings)
        self.floating_base = bool(floating_base)
        self.contacts = list(contacts)
        #: {frame: (N+1, 3) force or (N+1, 6) wrench [f; torque]} in the world frame [N, N m], acting at the
        #: frame's origin (the torque is about that origin); zero outside the contact's phases
        self.contact_forces = {k: np.asarray(v, dtype=float) for k, v in (contact_forces or {}).items()}
        self.contact_forces_mid = None if contact_forces_mid is None else \
            {k: np.asarray(v, dtype=float) for k, v in contact_forces_mid.items()}
        self.layout = fb.Layout(self.q.shape[1], self.v.shape[1], self.floating_base)

    @property
    def method(self) -> str:
        """The collocation method, "hermite-simpson" or "trapezoidal"."""
        return self.collocation.method

    @property
    def form(self) -> str:
        """The dynamics form, "inverse" or "forward"."""
        return self.collocation.form

    @property
    def dynamics(self) -> str:
        """Deprecated spelling of :attr:`form`."""
        warnings.warn("Solution.dynamics is now Solution.form", DeprecationWarning, stacklevel=2)
        return self.form

    # ---------------------------------------------------------------- derived

    @property
    def N(self) -> int:
        """Number of intervals."""
        return len(self.t) - 1

    @property
    def timing(self) -> dict:
        """Seconds: "solve" (wall, the solver call), "nlp_functions" (sum of CasADi's t_wall_nlp_*:
        function and derivative evaluations), "ipopt" (solve - nlp_functions: IPOPT itself,
        mostly the linear algebra), "build", and each t_wall_nlp_* entry."""
        nlp = {k[len("t_wall_"):]: float(v) for k, v in self.stats.items()
               if k.startswith("t_wall_nlp_") and isinstance(v, (int, float))}
        total_nlp = sum(nlp.values())
        return {"solve": self.solve_time, "build": self.build_time, "nlp_functions": total_nlp,
                "ipopt": max(self.solve_time - total_nlp, 0.0), **nlp}

    def points(self) -> dict:
        """All collocation points in time order: {"t": (P,), "q", "v", "a", "tau": (P, n), "midpoint": (P,) bool}."""
        if self.t_mid is None:
            return {"t": self.t, "q": self.q, "v": self.v, "a": self.a, "tau": self.tau,
                    "midpoint": np.zeros(len(self.t), dtype=bool), "contact_forces": dict(self.contact_forces)}
        order = np.argsort(np.concatenate([self.t, self.t_mid]), kind="stable")
        out = {name: np.concatenate([getattr(self, name), getattr(self, name + "_mid")])[order]
               for name in ("t", "q", "v", "a", "tau")}
        out["midpoint"] = np.concatenate([np.zeros(len(self.t), bool), np.ones(len(self.t_mid), bool)])[order]
        out["contact_forces"] = {k: np.concatenate([f, self.contact_forces_mid[k]])[order]
                                 for k, f in self.contact_forces.items()}
        return out

    def full_q(self, q=None) -> np.ndarray:
        """Configurations of the original model (locked joints filled in), (N+1, full_model.nq)."""
        if self.full_model is None:
            raise ValueError("full_q needs the model (a loaded solution has none: Solution.from_json(path, model=...))")
        return full_configuration(self.full_model, self.locked_joints, self.q if q is None else q)

    # ---------------------------------------------------------------- interpolation

    def sample(self, t, extrapolate: str = "raise") -> Sample:
        """The trajectory at time(s) t [s], interpolated as the collocation method implies.

        Trapezoidal: q, v quadratic per interval (integrals of the linear v, a), a and tau linear.
        Hermite-Simpson: q, v cubic Hermite (slopes v, a at the knots), a and tau quadratic through the
        knot, midpoint and knot values. Returns a Sample; its arrays are (len(t), n), or (n,) for a
        scalar t. Times outside [0, T] (beyond round-off, 1e-9 T): ``extrapolate="raise"`` (default)
        raises ValueError; ``"clamp"`` returns the values at 0 or T (the polynomials are not
        continued past the ends: a held end state, not a prediction)."""
        if extrapolate not in ("raise", "clamp"):
            raise ValueError(f"extrapolate must be 'raise' or 'clamp', got {extrapolate!r}")
        scalar = np.ndim(t) == 0
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if not np.all(np.isfinite(t)):
            raise ValueError("sample: t contains a non-finite time")
        slack = 1e-9 * max(self.T, 1e-300)
        if extrapolate == "raise" and (np.any(t < -slack) or np.any(t > self.T + slack)):
            bad = t[(t < -slack) | (t > self.T + slack)][0]
            raise ValueError(f"sample: t = {bad:.6g} s is outside the trajectory [0, {self.T:.6g}] s "
                             "(pass extrapolate='clamp' to hold the end values)")
        t = np.clip(t, 0.0, self.T)
        h = self.T / self.N
        k = np.clip(np.floor(t / h).astype(int), 0, self.N - 1)
        s = (t / h - k)[:, None]
        mid = self.t_mid is not None
        at = lambda x: None if x is None else x[k]  # noqa: E731  (values at the start of each sample's interval)
        after = lambda x: x[k + 1]  # noqa: E731
        m = self.method
        v = col.state_at(m, s, at(self.v), at(self.a), at(self.a_mid) if mid else None, after(self.v), after(self.a), h)
        if self.floating_base:
            q = fb.sample_configuration(self.layout, m, s, at(self.q), at(self.v), at(self.a), at(self.v_mid),
                                        at(self.a_mid), after(self.q), after(self.v), after(self.a), v[:, 3:6], h,
                                        at(self.velocity_slack_mid) if mid else None)
        else:
            q = col.state_at(m, s, at(self.q), at(self.v), at(self.v_mid) if mid else None, after(self.q),
                             after(self.v), h)
        a = col.input_at(m, s, at(self.a), at(self.a_mid) if mid else None, after(self.a))
        tau = col.input_at(m, s, at(self.tau), at(self.tau_mid) if mid else None, after(self.tau))
        forces = {name: col.input_at(m, s, f[k], self.contact_forces_mid[name][k] if mid else None, f[k + 1])
                  for name, f in self.contact_forces.items()}
        if scalar:
            return Sample(t[0], q[0], v[0], a[0], tau[0], {name: f[0] for name, f in forces.items()})
        return Sample(t, q, v, a, tau, forces)

    def _state_rates(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Slopes of the q and v interpolants at times t: (len(t), n) each."""
        h = self.T / self.N
        k = np.clip(np.floor(t / h).astype(int), 0, self.N - 1)
        s = (t / h - k)[:, None]
        mid = self.t_mid is not None
        m = self.method
        dq = col.state_rate_at(m, s, self.q[k], self.v[k], self.v_mid[k] if mid else None,
                               self.q[k + 1], self.v[k + 1], h)
        dv = col.state_rate_at(m, s, self.v[k], self.a[k], self.a_mid[k] if mid else None,
                               self.v[k + 1], self.a[k + 1], h)
        return dq, dv

    # ---------------------------------------------------------------- verification with the C++ core

    def _model(self, model=None):
        if model is not None:
            return model
        if self.model is None:
            raise ValueError("verification needs the model: pass model= (a loaded solution has no Problem)")
        return self.model

    def collocation_error(self, model=None, samples_per_interval: int = 11) -> np.ndarray:
        """(N, 2n): integral over each interval of |d/dt x_interp(t) - f(x_interp, tau_interp)| for
        x = (q, v) with f = (v, C++ ABA), by Simpson's rule on ``samples_per_interval`` (odd) points."""
        model = self._model(model)
        m = samples_per_interval + (samples_per_interval % 2 == 0)
        h = self.T / self.N
        s = np.linspace(0.0, 1.0, m)
        t = ((np.arange(self.N)[:, None] + s[None, :]) * h).ravel()
        t = np.minimum(t, self.T * (1 - 1e-15))  # the last sample stays in the last interval
        t[np.arange(self.N) * m + m - 1] = (np.arange(self.N) + 1) * h * (1 - 1e-15)
        x = self.sample(t)
        if self.floating_base or self.contacts:
            err = self._legged_rate_errors(model, t, x).reshape(self.N, m, -1)
        else:
            dq, dv = self._state_rates(t)
            err = np.hstack([np.abs(dq - x.v), np.abs(dv - aba(model, x.q, x.v, x.tau))]).reshape(self.N, m, -1)
        weights = np.ones(m)
        weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
        return h / (3.0 * (m - 1)) * np.einsum("j,kjc->kc", weights, err)

    def _legged_rate_errors(self, model, t, x) -> np.ndarray:
        """(len(t), nq - 4 + nv) with a floating base ((len(t), 2 n) without): |d/dt of the interpolated
        Euclidean q (base position, joints) - its rate| and |d/dt v_interp - ABA(q, v, tau, fext)| (C++)."""
        L, h = self.layout, self.T / self.N
        k = np.clip(np.floor(t / h).astype(int), 0, self.N - 1)
        s = (t / h - k)[:, None]
        E, m = L.euclidean, self.method
        dq = col.state_rate_at(m, s, self.q[k][:, E], L.euclidean_rate(self.q[k], self.v[k]), None,
                               self.q[k + 1][:, E], L.euclidean_rate(self.q[k + 1], self.v[k + 1]), h)
        mid = self.t_mid is not None
        dv = col.state_rate_at(m, s, self.v[k], self.a[k], self.a_mid[k] if mid else None, self.v[k + 1],
                               self.a[k + 1], h)
        a = np.array([aba(model, x.q[i], x.v[i], x.tau[i], fext=self._fext(model, x.q[i], x.contact_forces, i))
                      for i in range(len(t))])
        return np.hstack([np.abs(dq - L.euclidean_rate(x.q, x.v)), np.abs(dv - a)])

    def _fext(self, model, q, forces: dict, i: int) -> dict | None:
        """The contact forces at point i as the C++ core's fext (see contact_fext)."""
        return contact_fext(model, q, {k: f[i] for k, f in forces.items()}) if forces else None

    def _contact_checks(self, model, pts) -> dict:
        """Verification.contact (see there), with the C++ kinematics."""
        out = {}
        tol = 1e-9 * self.T
        for contact in self.contacts:
            n = np.asarray(contact.normal, dtype=float)
            f = pts["contact_forces"][contact.frame]
            active = np.array([contact.active(t, tol) for t in pts["t"]])
            fn = f[:, :3] @ n
            ft = np.linalg.norm(f[:, :3] - fn[:, None] * n, axis=1)
            poses = np.array([frame_pose(model, q, contact.frame) for q in pts["q"]])
            height = poses[:, :3, 3] @ n - contact.height
            slip, turn, speed = 0.0, 0.0, 0.0
            for t0, t1 in contact.phases:
                inside = np.flatnonzero([t0 - tol <= t <= t1 + tol for t in pts["t"]])
                if not len(inside):
                    continue
                first = inside[0]
                slip = max(slip, float(np.linalg.norm(poses[inside, :3, 3] - poses[first, :3, 3], axis=1).max()))
                turn = max(turn, max(_rotation_angle(poses[first, :3, :3].T @ poses[i, :3, :3]) for i in inside))
                J = frame_jacobian(model, pts["q"][first], contact.frame)[:contact.size]
                speed = max(speed, float(np.linalg.norm(J @ pts["v"][first])))
            checks = {"cone_margin": float(np.min(contact.friction * fn[active] - ft[active], initial=np.inf)),
                      "normal_force_min": float(np.min(fn[active], initial=np.inf)),
                      "slip": slip, "penetration": float(max(0.0, -height.min())), "touchdown_speed": speed}
            if contact.kind == "surface":
                checks["rotation_slip"] = turn
            out[contact.frame] = checks
        return out

    def rollout(self, model=None, substeps: int = 10) -> tuple[np.ndarray, np.ndarray]:
        """Open-loop simulation of the planned tau(t) from the planned start, in C++
        (pyoptc.simulate, RK4 with ``substeps`` steps per interval, tau sampled on that grid and
        interpolated linearly). Returns q, v at the knots (N+1, n)."""
        model = self._model(model)
        steps = self.N * substeps
        tau = self.sample(np.linspace(0.0, self.T, steps + 1)).tau
        sim = simulate(model, self.q[0], self.v[0], dt=self.T / steps, steps=steps, torque=tau,
                       method="rk4", interpolation="linear", energy=False)
        knots = np.arange(self.N + 1) * substeps  # simulation step index of each knot
        return sim.q[knots], sim.v[knots]

    def track(self, model=None, dt: float = 1e-3, kp=400.0, kd=None, method: str = "rk4",
              saturate: bool = False, controller: str = "auto") -> SimulationResult:
        """Execute the plan in the C++ simulator under feedback around it, the reference sampled from
        the collocation interpolation every dt [s] (the control period, about 1e-3), from the
        planned start. Returns the simulation (t, q, v, a, tau, energy on the dt grid); compare with
        ``self.sample(result.t)``.

        controller: "computed-torque": tau = M(q) (a_ref + Kp e + Kd de) + h(q, v), e = q_ref - q
            (needs a motor on every joint: ValueError on an underactuated model);
            "pd-feedforward": tau = tau_ref + M0 (Kp e + Kd de) on the actuated joints, 0 on passive
            ones, with M0 the diagonal of M(q_start) (so the gains keep their 1/s^2 meaning);
            "auto" (default): computed torque when every joint is actuated, else pd-feedforward.
        kp [1/s^2] scalar or (n,), kd default 2 sqrt(kp). saturate: clip to the model's effort limits
        (see pyoptc.simulate).

        Not for a floating base: executing a legged plan needs a simulation of its contacts, which
        pyoptc.simulate does not have (ValueError)."""
        model = self._model(model)
        if self.floating_base or self.contacts:
            raise ValueError("track() needs a fixed-base plan without contacts: pyoptc.simulate has no contact "
                             "model, so a floating-base motion cannot be executed here (check it with verify())")
        if controller not in ("auto", "computed-torque", "pd-feedforward"):
            raise ValueError(f"controller must be 'auto', 'computed-torque' or 'pd-feedforward', got {controller!r}")
        if controller == "auto":
            controller = "pd-feedforward" if not np.all(model.actuated) else "computed-torque"
        steps = max(1, round(self.T / dt))
        ref = self.sample(np.linspace(0.0, self.T, steps + 1))
        kd = 2.0 * np.sqrt(np.asarray(kp, dtype=float)) if kd is None else kd
        if controller == "computed-torque":
            law = ComputedTorque(model, ref.q, ref.v, ref.a, kp=kp, kd=kd)
        else:
            scale = np.diag(crba(model, self.q[0]))
            law = PDFeedforward(model, ref.q, ref.tau, v_ref=ref.v, kp=scale * kp, kd=scale * kd)
        return simulate(model, self.q[0], self.v[0], dt=self.T / steps, steps=steps, controller=law,
                        method=method, saturate=saturate)

    def report(self, model=None, dt: float = 1e-3) -> str:
        """What a user can trust the plan by: verify() with the C++ core; the plan executed by
        track(dt) (feedback in the C++ simulator: computed torque, or PD around the planned torques
        when joints are passive) with its largest |q - q_plan| and the largest torque it put on a
        passive joint (0 by construction); and the plan's warnings, if any."""
        model = self._model(model)
        run = self.track(model, dt=dt)
        error = np.abs(run.q - self.sample(run.t).q).max()
        actuated = np.asarray(model.actuated, dtype=bool)
        law = "computed-torque" if actuated.all() else "PD + planned-torque"
        motion = max(float(np.ptp(self.q, axis=0).max()), 1e-3)
        held = error <= 0.05 * motion
        lines = [f"verification with the C++ core: {self.verify(model)}",
                 f"executed every {dt * 1e3:g} ms with {law} feedback: max |q - q_plan| = {error:.1e} "
                 + ("(an open-loop rollout may drift; feedback holds the plan)" if held else
                    f"= {error / motion:.0%} of the motion: joint feedback does NOT hold this plan (an unstable "
                    "motion of an underactuated robot needs a model-based stabilizer, e.g. time-varying LQR)")]
        if not actuated.all():
            lines.append(f"passive joints {', '.join(self.passive_joints)}: tau = 0 in the plan, max |tau| applied "
                         f"when executing = {np.abs(run.tau[:, ~actuated]).max():.1e}")
        lines += [f"warning: {w}" for w in self.warnings]
        return "\n".join(lines)

    def between_excess(self, points: int = 10) -> dict:
        """{"q" | "v" | "tau" | "path_<name>": Excess}: the worst excess over each kind of bound and each
        path constraint on the dense interpolation (``points`` samples per interval, the knots and
        interval ends included), which is what a controller tracking the plan executes. Empty without
        bounds (a loaded solution)."""
        if self.bounds is None or not np.isfinite(self.T):
            return {}
        points = int(points)
        if points < 1:
            raise ValueError(f"points must be >= 1, got {points}")
        x = self.sample(np.linspace(0.0, self.T, self.N * points + 1))
        b = self.bounds
        q_names, names = fb.coordinate_names(self.joint_names, self.floating_base)
        out = {}

        def worst(what, amount, limit, scale, where):
            """Record the largest relative excess: amount, limit, scale of shape (samples, rows)."""
            amount, limit, scale = np.broadcast_arrays(amount, limit, np.abs(scale))
            if amount.size == 0:
                return
            with np.errstate(divide="ignore", invalid="ignore"):
                rel = np.where(amount > 0, np.where(scale > 0, amount / scale, np.inf), 0.0)
            gap = np.minimum(np.where(amount > 0, 0.0, -amount), 1e300)  # distance to the bound when within
            rank = np.where(amount > 0, np.minimum(rel, 1e300) + 1.0, -gap / (1.0 + gap))
            i, j = np.unravel_index(np.argmax(rank), rank.shape)
            out[what] = Excess(what, float(max(amount[i, j], 0.0)), float(rel[i, j]), float(x.t[i]), where[j],
                               float(limit[i, j]))

        width = b.q_max - b.q_min  # position excess relative to the joint's range (or the limit itself)
        below, above = b.q_min - x.q, x.q - b.q_max
        limit = np.where(below >= above, b.q_min, b.q_max)
        worst("q", np.maximum(below, above), limit, np.where(np.isfinite(width) & (width > 0), width, limit), q_names)
        worst("v", np.abs(x.v) - b.v_max, b.v_max, b.v_max, names)
        worst("tau", np.abs(x.tau) - b.tau_max, b.tau_max, b.tau_max, names)
        for c in self.path_constraints:
            values = np.asarray(c.function.map(len(x.t))(x.q.T, x.v.T, x.tau.T), dtype=float).T.reshape(len(x.t), -1)
            below, above = c.lower - values, values - c.upper
            limit = np.where(below >= above, c.lower, c.upper)
            worst(f"path_{c.name}", np.maximum(below, above), limit, limit,
                  [f"path constraint {c.name}[{r}]" for r in range(values.shape[1])])
        return out

    def quality_warnings(self, model=None, points: int = 10) -> list[str]:
        """Why a converged plan may still not be what it seems, in words (empty when none applies):

        - a bound or path constraint broken by more than 1% of its limit between the collocation
          points (the constraints hold only at the points): raise N or solve with enforce_between=k;
        - a collocation error large relative to the motion (the integral of |d/dt x_interp -
          f(x_interp)| summed over the intervals above 5% of a position's range, 25% of a
          velocity's): N is too small to resolve the dynamics;
        - torque chattering (the sign of a joint's torque alternating between nearly every pair of
          consecutive collocation points) in a minimum-time problem: add minimize_torque_rate."""
        if not np.all(np.isfinite(self.q)) or self.model is None and model is None:
            return []
        model = self._model(model)
        out = []
        for e in self.between_excess(points).values():
            if e.amount > 0 and e.relative > 0.01:
                out.append(f"between the collocation points the planned {e}: raise N" + (
                    "" if self.floating_base else " or solve with enforce_between=k to add the bounds at k "
                    "points inside every interval"))
        n = self.q.shape[1]
        if self.floating_base or self.contacts:
            return out  # (the collocation-error test below reads columns as joints: fixed base only)
        error = self.collocation_error(model).sum(axis=0)
        # each joint's range of motion, floored at a tenth of the largest one (a joint that barely
        # moves has no meaningful relative error of its own); velocities also at range(q) / T
        q_range, v_range = np.ptp(self.q, axis=0), np.ptp(self.v, axis=0)
        q_scale = np.maximum(q_range, 0.1 * q_range.max(initial=0.0))
        v_scale = np.maximum(np.maximum(v_range, 0.1 * v_range.max(initial=0.0)), q_scale / self.T)
        motion = np.concatenate([q_scale, v_scale])
        limits = np.array([0.05] * n + [0.25] * n)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(motion > 0, error / motion, np.where(error > 1e-9, np.inf, 0.0))
        if np.any(ratio > limits):
            c = int(np.argmax(ratio / limits))
            what = ("position" if c < n else "velocity") + f" of {self.joint_names[c % n]}"
            out.append(f"the collocation error of the {what} is {ratio[c]:.0%} of its range of motion: "
                       f"N = {self.N} intervals do not resolve the dynamics (raise N)")
        if self.cost_weights.get("time"):
            tau = self.points()["tau"]
            big = np.abs(tau) > 0.01 * np.max(np.abs(tau), axis=0, initial=0.0)
            flips = (np.sign(tau[1:]) * np.sign(tau[:-1]) < 0) & big[1:] & big[:-1]
            chatter = np.flatnonzero(flips.mean(axis=0) > 0.8) if len(tau) > 4 else []
            if len(chatter):
                out.append(f"the torque of {', '.join(self.joint_names[j] for j in chatter)} changes sign between "
                           "nearly every pair of collocation points (chatter, typical of minimum-time plans): "
                           "add prob.minimize_torque_rate(w) with a small weight")
        return out

    def verify(self, model=None, substeps: int = 10, points: int = 10) -> Verification:
        """Check the solution with the C++ core: RNEA defect at every collocation point (batched
        pyoptc.rnea), open-loop rollout drift (pyoptc.simulate), collocation error, bounds at the
        collocation points and between them (``points`` samples per interval of the interpolation,
        see :meth:`between_excess`), boundary conditions. ``model``: the model solved on (default:
        the problem's)."""
        model = self._model(model)
        pts = self.points()
        legged = {}
        if self.floating_base or self.contacts:
            forces = pts["contact_forces"]
            residual = np.array([rnea(model, pts["q"][i], pts["v"][i], pts["a"][i],
                                      fext=self._fext(model, pts["q"][i], forces, i)) - pts["tau"][i]
                                 for i in range(len(pts["t"]))])
            defect = np.abs(residual).max(axis=1)
            legged["contact"] = self._contact_checks(model, pts)
            if self.floating_base:
                legged["floating_base"] = True
                legged["base_residual"] = float(np.abs(residual[:, :6]).max())
                legged["quaternion_norm_error"] = float(np.abs(np.linalg.norm(pts["q"][:, 3:7], axis=1) - 1).max())
        else:
            defect = np.abs(rnea(model, pts["q"], pts["v"], pts["a"]) - pts["tau"]).max(axis=1)
        if self.floating_base or self.contacts:  # pyoptc.simulate has no contact model
            q_roll, v_roll = np.full_like(self.q, np.nan), np.full_like(self.v, np.nan)
        else:
            try:
                q_roll, v_roll = self.rollout(model, substeps)
            except ValueError:  # the open-loop rollout diverged (an unstable or badly resolved motion)
                q_roll, v_roll = np.full_like(self.q, np.inf), np.full_like(self.v, np.inf)
        violation, boundary = {}, {}
        if self.bounds is not None:
            b = self.bounds
            violation = {
                "q": float(max(np.max(b.q_min - pts["q"]), np.max(pts["q"] - b.q_max), 0.0)),
                "v": float(max(np.max(np.abs(pts["v"]) - b.v_max), 0.0)),
                "tau": float(max(np.max(np.abs(pts["tau"]) - b.tau_max), 0.0)),
            }
        if self.start is not None:
            boundary["start_q"] = float(np.abs(self.q[0] - self.start[0]).max())
            boundary["start_v"] = float(np.abs(self.v[0] - self.start[1]).max())
            checks = [("goal", 1.0, self.goal)] if self.goal is not None else []
            checks += [(f"waypoint_{i}", wp.fraction, wp) for i, wp in enumerate(self.waypoints)]
            for name, fraction, spec in checks:
                at = self.sample(fraction * self.T)
                if spec.q is not None:
                    boundary[f"{name}_q"] = float(np.abs(at.q - spec.q).max())
                if getattr(spec, "v", None) is not None:
                    boundary[f"{name}_v"] = float(np.abs(at.v - spec.v).max())
                if spec.target is not None:
                    pose = frame_pose(model, at.q, spec.target.frame)
                    if spec.target.position is not None:
                        boundary[f"{name}_position"] = float(np.abs(pose[:3, 3] - spec.target.position).max())
                    if spec.target.rotation is not None:
                        boundary[f"{name}_orientation"] = _rotation_angle(spec.target.rotation.T @ pose[:3, :3])
        return Verification(
            rnea_defect=float(defect.max()), rnea_defect_per_point=defect,
            rollout_q_error=float(np.abs(q_roll - self.q).max()), rollout_v_error=float(np.abs(v_roll - self.v).max()),
            rollout_q=q_roll, rollout_v=v_roll, collocation_error=self.collocation_error(model),
            bound_violation=violation, boundary_error=boundary, substeps=substeps,
            between=self.between_excess(points), points=points, **legged)

    # ---------------------------------------------------------------- reporting

    def summary(self) -> str:
        """One paragraph: status, cost, time, iterations."""
        state = "solved" if self.success else "FAILED"
        terms = ", ".join(f"{k} {v:.6g}" for k, v in self.cost_terms.items())
        timing = self.timing
        return (f"{state} [{self.status}] {self.message}\n"
                f"  {self.method}, {self.form} dynamics, N = {self.N}, T = {self.T:.4g} s; "
                f"cost {self.cost:.8g} ({terms})\n"
                f"  {self.iterations} IPOPT iterations, solve {self.solve_time * 1e3:.1f} ms "
                f"(functions {timing['nlp_functions'] * 1e3:.1f} ms, IPOPT {timing['ipopt'] * 1e3:.1f} ms), "
                f"build {self.build_time * 1e3:.1f} ms"
                + (f"\n  {contact_scheme(self.method, self.contact_constraints)}"
                   if self.contacts and self.contact_constraints else ""))

    __str__ = summary

    def __repr__(self) -> str:
        return (f"Solution(success={self.success}, status={self.status!r}, cost={self.cost:.6g}, "
                f"method={self.method!r}, form={self.form!r}, N={self.N}, T={self.T:.4g})")

    def plot(self, path: str | Path | None = None, samples: int = 400):
        """Figure with q, v and tau (rows) against time: interpolated curves, collocation points
        and the finite bounds (dashed); with a floating base also the base position (x, y, z) and with
        contacts each contact's normal force f_n with the tangential |f_t| against mu f_n (the cone's
        edge, dashed). Saved to ``path`` if given. Uses matplotlib's object API (no pyplot, works
        headless). Returns the matplotlib Figure."""
        from matplotlib.figure import Figure

        extra = int(self.floating_base) + int(bool(self.contacts))
        fig = Figure(figsize=(9, 8 + 2.5 * extra), constrained_layout=True)
        axes = fig.subplots(3 + extra, 1, sharex=True)
        dense = self.sample(np.linspace(0.0, self.T, samples))
        pts = self.points()
        bounds = self.bounds
        rows = (("q", "position [rad | m]", None if bounds is None else (bounds.q_min, bounds.q_max)),
                ("v", "velocity [rad/s | m/s]", None if bounds is None else (-bounds.v_max, bounds.v_max)),
                ("tau", "effort [N m | N]", None if bounds is None else (-bounds.tau_max, bounds.tau_max)))
        colors = [f"C{j % 10}" for j in range(len(self.joint_names))]
        offset = {"q": 7, "v": 6, "tau": 6} if self.floating_base else {"q": 0, "v": 0, "tau": 0}
        for ax, (name, label, limits) in zip(axes, rows):
            for j, joint in enumerate(self.joint_names):
                c = j + offset[name]  # (the joints' columns, after a floating base's)
                ax.plot(dense.t, getattr(dense, name)[:, c], color=colors[j], lw=1.2, label=joint)
                ax.plot(pts["t"], pts[name][:, c], ".", color=colors[j], ms=3)
                if limits is not None:
                    for value in (limits[0][c], limits[1][c]):
                        if np.isfinite(value):
                            ax.axhline(value, color=colors[j], ls="--", lw=0.7, alpha=0.6)
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
        row = 3
        if self.floating_base:
            ax = axes[row]
            for c, axis in enumerate("xyz"):
                ax.plot(dense.t, dense.q[:, c], color=f"C{c}", lw=1.2, label=f"base {axis}")
                ax.plot(pts["t"], pts["q"][:, c], ".", color=f"C{c}", ms=3)
            ax.set_ylabel("base position [m]")
            ax.legend(fontsize=7, loc="best")
            ax.grid(alpha=0.3)
            row += 1
        if self.contacts:
            ax = axes[row]
            for i, contact in enumerate(self.contacts):
                f = pts["contact_forces"][contact.frame][:, :3]
                n = np.asarray(contact.normal)
                fn = f @ n
                ft = np.linalg.norm(f - fn[:, None] * n, axis=1)
                color = f"C{i % 10}"
                ax.plot(pts["t"], fn, "-", color=color, lw=1.2, label=f"{contact.frame} f_n")
                ax.plot(pts["t"], ft, ":", color=color, lw=1.2, label=f"{contact.frame} |f_t|")
                ax.plot(pts["t"], contact.friction * fn, "--", color=color, lw=0.7, alpha=0.6)
            ax.set_ylabel("contact force [N]\n(dashed: mu f_n)")
            ax.legend(fontsize=7, ncol=min(4, 2 * len(self.contacts)), loc="best")
            ax.grid(alpha=0.3)
        if self.joint_names:
            axes[0].legend(fontsize=7, ncol=min(4, len(self.joint_names)), loc="best")
        axes[0].set_title(f"{self.method}, {self.form} dynamics, N = {self.N}: {self.status}, "
                          f"cost {self.cost:.4g}", fontsize=9)
        axes[-1].set_xlabel("t [s]")
        if path is not None:
            fig.savefig(path, dpi=120)
        return fig

    def to_csv(self, path: str | Path) -> None:
        """Write the collocation points in time order: t, midpoint (0/1), q_<joint>, v_<joint>,
        a_<joint>, tau_<joint> columns."""
        pts = self.points()
        header = ["t", "midpoint"] + [f"{x}_{j}" for x in ("q", "v", "a", "tau") for j in self.joint_names]
        with open(path, "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(header)
            for i in range(len(pts["t"])):
                writer.writerow([repr(float(pts["t"][i])), int(pts["midpoint"][i])]
                                + [repr(float(x)) for name in ("q", "v", "a", "tau") for x in pts[name][i]])

    def to_dict(self) -> dict:
        """JSON-ready dict of the trajectory and the solve's results (not the model nor raw stats)."""
        arrays = {name: getattr(self, name) for name in ("t", "q", "v", "a", "tau", "t_mid", "q_mid", "v_mid",
                                                        "a_mid", "tau_mid", "velocity_slack_mid")}
        return {"method": self.method, "N": self.N, "form": self.form, "success": self.success,
                "status": self.status, "message": self.message, "iterations": self.iterations,
                "solve_time": self.solve_time, "build_time": self.build_time, "cost": self.cost,
                "cost_terms": self.cost_terms, "cost_weights": self.cost_weights, "T": self.T,
                "joint_names": self.joint_names, "locked_joints": self.locked_joints, "timing": self.timing,
                "floating_base": self.floating_base, "passive_joints": self.passive_joints, "warnings": self.warnings,
                "contact_constraints": self.contact_constraints,
                **targets_to_data(self.bounds, self.start, self.goal, self.waypoints, self.contacts),
                "contact_forces": {k: v.tolist() for k, v in self.contact_forces.items()},
                "contact_forces_mid": None if self.contact_forces_mid is None else
                {k: v.tolist() for k, v in self.contact_forces_mid.items()},
                **{k: None if v is None else v.tolist() for k, v in arrays.items()}}

    def to_json(self, path: str | Path) -> None:
        """Write :meth:`to_dict` as JSON (NaN and inf, which JSON lacks, as the strings "nan", "inf", "-inf",
        as pyoptc.ocp.serialization writes a Problem)."""
        Path(path).write_text(dumps(self.to_dict(), "json"))

    @classmethod
    def from_json(cls, path: str | Path, model=None) -> "Solution":
        """A Solution read from :meth:`to_json`: the trajectory, the results, and the bounds, start, goal,
        waypoints and contacts it was solved with, so that with ``model`` (the model it was solved on)
        verify() and track() check what they check on the solve's own Solution — all but the path
        constraints, which are CasADi functions, not data. Without ``model``: sampling, plotting, and as a
        warm start. null (files of earlier versions) reads as NaN."""
        d = json.loads(Path(path).read_text())
        nan = float("nan")
        scalar = lambda x: nan if x is None else float(x)  # noqa: E731
        array = lambda x: None if x is None else np.array(  # noqa: E731  (null entries -> NaN)
            [[nan if e is None else e for e in row] if isinstance(row, list) else (nan if row is None else row)
             for row in x], dtype=float)
        arrays = {k: array(d[k]) for k in ("t", "q", "v", "a", "tau", "t_mid", "q_mid", "v_mid", "a_mid", "tau_mid")}
        arrays["velocity_slack_mid"] = array(d.get("velocity_slack_mid"))  # (absent from earlier files: none)
        form = d.get("form", d.get("dynamics"))  # (files written before the rename say "dynamics")
        N = d.get("N", len(d["t"]) - 1)
        return cls(collocation=Collocation(d["method"], N, form), T=scalar(d["T"]), success=d["success"],
                   status=d["status"], message=d["message"], iterations=d["iterations"],
                   solve_time=scalar(d["solve_time"]), build_time=scalar(d["build_time"]), cost=scalar(d["cost"]),
                   cost_terms={k: scalar(v) for k, v in d["cost_terms"].items()},
                   cost_weights={k: scalar(v) for k, v in d.get("cost_weights", {}).items()},
                   joint_names=d["joint_names"], model=model, locked_joints=d.get("locked_joints"),
                   floating_base=d.get("floating_base", False), passive_joints=d.get("passive_joints", ()),
                   warnings=d.get("warnings", ()), **targets_from_data(d),
                   contact_constraints=d.get("contact_constraints"),  # (absent from earlier files: unknown)
                   contact_forces={k: array(v) for k, v in (d.get("contact_forces") or {}).items()},
                   contact_forces_mid=None if d.get("contact_forces_mid") is None else
                   {k: array(v) for k, v in d["contact_forces_mid"].items()}, **arrays)

    # ---------------------------------------------------------------- pictures (pyoptc.animation, pyoptc.html_viewer)

    def to_html(self, path: str | Path, **options) -> Path:
        """A self-contained interactive HTML page of the motion (3-D stick figure, play/pause, time
        slider, mouse rotation, torque plots): pyoptc.html_viewer.solution_page. Returns the path."""
        from ..viz.html_viewer import solution_page

        return solution_page(self, path, **options)

    def animate(self, path: str | Path, **options) -> Path:
        """The motion as an animated GIF (3-D stick figure): pyoptc.animation.solution_gif. Returns the path."""
        from ..viz.animation import solution_gif

        return solution_gif(self, path, **options)
