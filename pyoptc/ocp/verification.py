"""Checking a Solution with the C++ core, not with the NLP's functions: :func:`verify` and its parts.

The RNEA residual at every collocation point (batched pyoptc.rnea, with the contact wrenches as
fext), the discretization's own equations (its defects) on the stored values, an open-loop RK4
rollout in the C++ simulator, Kelly's collocation error per interval, bounds at the points and
between them on the dense interpolation, boundary conditions, the contacts' cone, slip, height and
penetration (pyoptc.ocp.contacts), the verdict against tolerances scaled to the robot
(pyoptc.ocp.verdict), and the warnings of a converged plan (executing it under feedback is
:mod:`pyoptc.ocp.execution`). Everything here reads a Solution (its spec, trajectory and method object);
it must not import the problem or the transcription.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np

from .._core import aba, frame_pose, rnea
from ..sim.simulation import simulate
from .collision import min_distance_along
from .contacts import contact_checks, contact_fext, contact_measures, rotation_angle
from .floating_base import rotation_defects
from .rotations import quaternion_angle
from .verdict import Tolerances, excess, tolerances, units, where


@dataclass
class Verification:
    """The solution checked with the C++ core (pyoptc.rnea / pyoptc.aba), not with the NLP's functions.

    passed: True when every check below marked (judged) is within its tolerance; failures: one sentence
    per failed check naming the quantity, where (knot k or an interior point of interval k, its time;
    the joint, coordinate or frame), the value and the tolerance; tolerances: the
    :class:`pyoptc.ocp.verdict.Tolerances` used (scaled to the robot; ``verify(tol=...)`` overrides).

    rnea_defect (judged): max over collocation points of |RNEA(q, v, a) - tau| [N m | N]; per_point: (points,)
    defect (judged): {"q", "v" (and "orientation" with a floating base)}: the largest residual of the
        method's own equations (its defects, pyoptc.ocp.methods) on the stored values [rad | m], [rad/s | m/s]:
        0 to IPOPT's tolerance on a solved plan, large when a point was moved
    rollout_q_error / rollout_v_error: max over knots of |x_rollout - x_planned| [rad | m], [rad/s | m/s]
        for the open-loop RK4 rollout of tau(t) (``substeps`` steps per interval) with pyoptc.simulate (C++)
    rollout_q, rollout_v: (N+1, n) rolled-out states at the knots
    collocation_error: (N, nq' + nv) integral over each interval of |d/dt x_interp - f(x_interp, tau_interp)|
        for x = (q, v) (Kelly 2017, sec. 4.3/5.3), with f from C++ ABA (q' the Euclidean part of q)
    bound_violation (judged): {"q", "v", "tau"}: largest excess over the bounds at the collocation points (0 = within)
    boundary_error (judged): {"start_q", "start_v", "goal_q", "goal_v", "goal_position", "goal_orientation",
        "waypoint_<i>_q", ...}: max abs error where the problem specifies a value, on the sampled
        trajectory (orientation: rotation angle [rad]; a floating base's quaternion by its rotation angle)

    With a floating base or contacts, the RNEA residual includes the contact wrenches (C++
    pyoptc.rnea with fext), and:
    base_residual (judged): max over points of |RNEA(q, v, a, fext)[0:6]| [N, N m] (the unactuated base: ~0);
    quaternion_norm_error (judged): max over points of | |quaternion| - 1 |;
    contact: {frame: {"cone_margin": min over its active points of mu f_n - |f_t| [N] (>= 0: inside the
        cone), "normal_force_min": min f_n [N] (>= 0: unilateral), "slip": max distance of the frame
        from its position at the phase's first point [m] (and "rotation_slip" [rad] for a surface
        contact), "height": max |n . p - d| over its phases' points [m] (0: on its plane),
        "penetration": max depth below the plane over all points [m] (0: none), "touchdown_speed": max
        |frame velocity| at the phases' first points [m/s]}} (all judged; the force is also judged 0
        outside the phases).
    Between-point excess, rollout drift and collocation error are measurements, not judged (the plan's
    warnings speak of them). The open-loop rollout needs a fixed base without contacts (an open-loop
    legged motion falls over: execute contact plans in closed loop with Solution.track): it is NaN otherwise.
    min_distance: with ``prob.avoid`` / ``avoid_self_collision``, the smallest signed distance [m] between
        the exact collision geometries (coal) on the dense interpolation (< 0: a penetration, a failure),
        ``closest``: (a, b, t [s]) where it occurs; inf and None without them.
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
    defect: dict = field(default_factory=dict)
    failures: list = field(default_factory=list)
    tolerances: Tolerances | None = None

    @property
    def passed(self) -> bool:
        """True when no judged check fails (see :attr:`failures`)."""
        return not self.failures
    min_distance: float = np.inf
    closest: tuple | None = None

    @property
    def worst_between(self) -> "Excess | None":
        """The largest relative excess on the dense interpolation, or None when every bound holds."""
        over = [e for e in self.between.values() if e.amount > 0]
        return max(over, key=lambda e: e.relative) if over else None

    def verdict(self) -> str:
        """"passed" or "FAILED: <the failures>"."""
        return "passed" if self.passed else "FAILED: " + "; ".join(self.failures)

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
        defects = ", ".join(f"{k} {v:.2e}" for k, v in self.defect.items())
        return (f"{self.verdict()}; {legged}C++ RNEA defect {self.rnea_defect:.2e}; method defects {defects or '-'}; "
                f"{rollout}; collocation error {np.nansum(self.collocation_error):.2e}; bound excess at the "
                f"collocation points: {bounds}; between them ({self.points} points/interval): {dense}; "
                f"boundary errors: {boundary}")

    def __repr__(self) -> str:  # (the dataclass's would print every array)
        first = f", first: {self.failures[0]!r}" if self.failures else ""
        return (f"Verification(passed={self.passed}, failures={len(self.failures)}{first}, "
                f"rnea_defect={self.rnea_defect:.2e})")

    def _repr_html_(self) -> str:
        import html

        head = "passed" if self.passed else f"FAILED ({len(self.failures)})"
        items = "".join(f"<li>{html.escape(f)}</li>" for f in self.failures)
        return (f"<b>Verification: {head}</b>" + (f"<ul>{items}</ul>" if items else "")
                + f"<pre>{html.escape(str(self))}</pre>")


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


def model_of(sol, model=None):
    """``model``, or the model the solution was solved on (ValueError for a loaded solution without one)."""
    if model is not None:
        return model
    if sol.model is None:
        raise ValueError("verification needs the model: pass model= (a loaded solution has no Problem)")
    return sol.model


def collocation_error(sol, model=None, samples_per_interval: int = 11) -> np.ndarray:
    """(N, nq' + nv): integral over each interval of |d/dt x_interp(t) - f(x_interp, tau_interp)| for
    x = (q, v) with f = (rate of q, C++ ABA with the contact wrenches), by Simpson's rule on
    ``samples_per_interval`` (odd) points (Kelly 2017, sec. 4.3/5.3); with a floating base q' is the
    Euclidean part of q (base position, joints; nq' = nq - 4), whose rate is R v_lin."""
    model = model_of(sol, model)
    m = samples_per_interval + (samples_per_interval % 2 == 0)
    h = sol.T / sol.N
    s = np.linspace(0.0, 1.0, m)
    t = ((np.arange(sol.N)[:, None] + s[None, :]) * h).ravel()
    t = np.minimum(t, sol.T * (1 - 1e-15))  # the last sample stays in the last interval
    t[np.arange(sol.N) * m + m - 1] = (np.arange(sol.N) + 1) * h * (1 - 1e-15)
    x = sol.sample(t)
    dq, dv = sol.trajectory.method.state_rates(sol.trajectory, t, sol.layout)
    a = aba(model, x.q, x.v, x.tau, fext=trajectory_fext(model, x.q, x.contact_forces))
    err = np.hstack([np.abs(dq - sol.layout.euclidean_rate(x.q, x.v)), np.abs(dv - a)]).reshape(sol.N, m, -1)
    weights = np.ones(m)
    weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
    return h / (3.0 * (m - 1)) * np.einsum("j,kjc->kc", weights, err)


def trajectory_fext(model, q, forces: dict) -> dict | None:
    """The contact forces {frame: (P, 3 | 6)} at the configurations q (P, nq) as the C++ core's fext, one
    wrench per point (see contact_fext); None without contacts."""
    return contact_fext(model, q, forces) if forces else None


def rollout(sol, model=None, substeps: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """Open-loop simulation of the planned tau(t) from the planned start, in C++
    (pyoptc.simulate, RK4 with ``substeps`` steps per interval, tau sampled on that grid and
    interpolated linearly). Returns q, v at the knots (N+1, n)."""
    model = model_of(sol, model)
    steps = sol.N * substeps
    tau = sol.sample(np.linspace(0.0, sol.T, steps + 1)).tau
    sim = simulate(model, sol.q[0], sol.v[0], dt=sol.T / steps, steps=steps, torque=tau,
                   method="rk4", interpolation="linear", energy=False)
    knots = np.arange(sol.N + 1) * substeps  # simulation step index of each knot
    return sim.q[knots], sim.v[knots]


def between_excess(sol, points: int = 10) -> dict:
    """{"q" | "v" | "tau" | "path_<name>": Excess}: the worst excess over each kind of bound and each
    path constraint on the dense interpolation (``points`` samples per interval, the knots and
    interval ends included), which is what a controller tracking the plan executes. Empty without
    bounds (a loaded solution)."""
    if sol.bounds is None or not np.isfinite(sol.T):
        return {}
    points = int(points)
    if points < 1:
        raise ValueError(f"points must be >= 1, got {points}")
    x = sol.sample(np.linspace(0.0, sol.T, sol.N * points + 1))
    b = sol.bounds
    q_names, names = sol.q_names, sol.v_names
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
    for c in sol.path_constraints:
        values = np.asarray(c.function.map(len(x.t))(x.q.T, x.v.T, x.tau.T), dtype=float).T.reshape(len(x.t), -1)
        below, above = c.lower - values, values - c.upper
        limit = np.where(below >= above, c.lower, c.upper)
        worst(f"path_{c.name}", np.maximum(below, above), limit, limit,
              [f"path constraint {c.name}[{r}]" for r in range(values.shape[1])])
    return out


def quality_warnings(sol, model=None, points: int = 10, check: Verification | None = None) -> list[str]:
    """Why a converged plan may still not be what it seems, in words (empty when none applies):

    - a bound or path constraint broken by more than 1% of its limit between the collocation
      points (the constraints hold only at the points): raise N or solve with enforce_between=k;
    - a collocation error large relative to the motion (the integral of |d/dt x_interp -
      f(x_interp)| summed over the intervals above 5% of a coordinate's range of motion, 25% of a
      velocity's; with a floating base the base position is such a coordinate): N is too small to
      resolve the dynamics. A coordinate that barely moves is measured against a tenth of the largest
      range of the coordinates of its unit, and none against less than 1e-6 of the largest of all (its
      own range would make round-off an alarm);
    - torque chattering (the sign of a joint's torque alternating between nearly every pair of
      consecutive collocation points) in a minimum-time problem: add minimize_torque_rate.

    check: the plan's Verification when already made (its between-point excess and collocation error)."""
    if not np.all(np.isfinite(sol.q)) or sol.model is None and model is None:
        return []
    model = model_of(sol, model)
    between = sol.between_excess(points) if check is None else check.between
    out = []
    for e in between.values():
        if e.amount > 0 and e.relative > 0.01:
            out.append(f"between the collocation points the planned {e}: raise N" + (
                "" if sol.floating_base else " or solve with enforce_between=k to add the bounds at k "
                "points inside every interval"))
    error = (sol.collocation_error(model) if check is None else check.collocation_error).sum(axis=0)
    if np.all(np.isfinite(error)):
        out += _collocation_warning(sol, model, error)
    if sol.cost_weights.get("time"):
        tau = sol.points()["tau"]
        big = np.abs(tau) > 0.01 * np.max(np.abs(tau), axis=0, initial=0.0)
        flips = (np.sign(tau[1:]) * np.sign(tau[:-1]) < 0) & big[1:] & big[:-1]
        chatter = np.flatnonzero(flips.mean(axis=0) > 0.8) if len(tau) > 4 else []
        if len(chatter):
            out.append(f"the torque of {', '.join(sol.v_names[j] for j in chatter)} changes sign between "
                       "nearly every pair of collocation points (chatter, typical of minimum-time plans): "
                       "add prob.minimize_torque_rate(w) with a small weight")
    return out


def _collocation_warning(sol, model, error) -> list[str]:
    """The collocation-error warning of quality_warnings (error: (nq' + nv,) summed over the intervals)."""
    E, Ev = sol.layout.euclidean, sol.layout.euclidean_v  # (q[E]'s rates are v[Ev]; the rest is angular)
    q = sol.q[:, E]
    names = [f"position of {sol.q_names[i]}" for i in E] + [f"velocity of {n}" for n in sol.v_names]
    types = dict(zip(model.body_joint_names, model.body_joint_types))
    kind = ["m" if types.get(sol.q_names[i]) == "prismatic" or i < 3 and sol.floating_base else "rad" for i in E]
    v_kind = np.full(sol.v.shape[1], "rad", dtype=object)
    v_kind[Ev] = kind
    q_range, v_range = np.ptp(q, axis=0), np.ptp(sol.v, axis=0)

    def floored(ranges, kinds):  # each range at least a tenth of the largest of its unit
        kinds = np.array(kinds)
        return np.array([max(r, 0.1 * ranges[kinds == k].max(initial=0.0)) for r, k in zip(ranges, kinds)])

    q_scale = floored(q_range, kind)
    v_scale = floored(v_range, v_kind)
    along = np.zeros(len(v_scale))  # the velocity a coordinate's travel over T implies
    along[Ev] = q_scale / sol.T
    motion = np.concatenate([q_scale, np.maximum(v_scale, along)])
    motion = np.maximum(motion, 1e-6 * motion.max(initial=0.0))  # (round-off of what does not move at all)
    limits = np.array([0.05] * len(q_scale) + [0.25] * len(v_scale))
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(motion > 0, error / motion, np.where(error > 1e-9, np.inf, 0.0))
    if not np.any(ratio > limits):
        return []
    c = int(np.argmax(ratio / limits))
    return [f"the collocation error of the {names[c]} is {ratio[c]:.0%} of its range of motion: "
            f"N = {sol.N} intervals do not resolve the dynamics (raise N)"]


def method_defects(sol, model=None) -> dict:
    """The method's own equations (its defects, as the NLP imposes them) on the stored values, per interval:
    {"q": (N, m, nq'), "v": (N, m, nv), and with a floating base or ball joints "orientation": (N, m, 4 per
    quaternion)}, m the points of an interval after its first (q' the Euclidean part of q, whose rate is
    R v_lin for a base; the contacts' velocity slack in the quadrature of q as in
    pyoptc.ocp.pieces.add_defects); a method whose equations need the problem and the model gives its own
    (Discretization.trajectory_defects, e.g. multiple shooting's step). 0 to the solver's tolerance on a solved
    plan."""
    method, layout, trajectory = sol.trajectory.method, sol.layout, sol.trajectory
    own = method.trajectory_defects(trajectory, layout, sol.spec, model_of(sol, model))
    if own is not None:
        return own
    k = np.arange(sol.N)
    h = sol.T / sol.N
    q, v, a = (method.interval_values(trajectory, name, k) for name in ("q", "v", "a"))
    slack = method.slack(trajectory, k)
    rate = [v[0]] + [vj if slack is None else vj + slack for vj in v[1:-1]] + [v[-1]]
    E = layout.euclidean
    f = [layout.euclidean_rate(qj, vj) for qj, vj in zip(q, rate)]
    out = {"q": np.stack(method.defects([qj[:, E] for qj in q], f, h), axis=1),
           "v": np.stack(method.defects(v, a, h), axis=1)}
    if layout.rotations:
        out["orientation"] = np.stack(rotation_defects(method, layout, q, v, h, slack), axis=1)
    return out


def _non_finite(sol, pts) -> list[str]:
    """Where the plan holds NaN or inf (a failure: nothing else can be checked)."""
    out = [] if np.isfinite(sol.T) else [f"the horizon T = {sol.T}"]
    names = {"q": sol.q_names, "v": sol.v_names, "a": sol.v_names, "tau": sol.v_names}
    for name in ("q", "v", "a", "tau"):
        bad = np.argwhere(~np.isfinite(pts[name]))
        if len(bad):
            i, j = bad[0]
            out.append(f"{name} of {names[name][j]} at t = {pts['t'][i]:.4g} s ({len(bad)} entries)")
    for frame, f in pts["contact_forces"].items():
        if not np.all(np.isfinite(f)):
            out.append(f"the contact force of {frame}")
    return out


def verify(sol, model=None, substeps: int = 10, points: int = 10, tol=None) -> Verification:
    """Check the solution with the C++ core and judge it (see :class:`Verification`): RNEA defect at every
    collocation point (batched pyoptc.rnea), the method's defects, bounds at the collocation points,
    boundary conditions, the floating base and the contacts (judged against tolerances scaled to the
    robot, pyoptc.ocp.verdict; ``tol``: a relative tolerance instead of 1e-6, or a dict of tolerances,
    or a Tolerances); open-loop rollout drift (pyoptc.simulate), collocation error, bounds between the
    points (``points`` samples per interval, see :meth:`between_excess`): measured. ``model``: the model
    solved on (default: the solution's)."""
    model = model_of(sol, model)
    if (model.nq, model.nv) != (sol.q.shape[1], sol.v.shape[1]):
        raise ValueError(f"verify: the model has nq = {model.nq}, nv = {model.nv}, the plan {sol.q.shape[1]}, "
                         f"{sol.v.shape[1]}: give the model the plan was solved on")
    pts = sol.points()
    bad = _non_finite(sol, pts)
    if bad:
        nan = float("nan")
        return Verification(nan, np.full(len(pts["t"]), nan), nan, nan, np.full_like(sol.q, nan),
                            np.full_like(sol.v, nan), np.full((sol.N, 1), nan), {}, {}, substeps, {}, points,
                            floating_base=sol.floating_base, failures=["non-finite values in the plan: " + "; ".join(bad)])
    T, N = sol.T, sol.N
    joints = slice(6, None) if sol.floating_base else slice(None)
    types = [model.body_joint_types[list(model.body_joint_names).index(j)] for j in sol.joint_names]
    q_units, v_units, tau_units = units(model, sol.floating_base, types)
    tols = tolerances(model, pts["q"], pts["tau"], ["m" if t == "prismatic" else "rad" for t in types], T, tol)
    places = [where(t, m, T, N) for t, m in zip(pts["t"], pts["midpoint"])]
    failures = []

    def judge(*args):
        text = excess(*args)
        if text:
            failures.append(text)

    legged = {}
    forces = pts["contact_forces"]
    residual = rnea(model, pts["q"], pts["v"], pts["a"], fext=trajectory_fext(model, pts["q"], forces)) - pts["tau"]
    if sol.floating_base or sol.contacts:
        measures = contact_measures(model, sol.contacts, pts, T, sol.trajectory.method)
        legged["contact"] = contact_checks(measures, sol.contacts)
        _judge_contacts(judge, sol.contacts, measures, tols, places)
        if sol.floating_base:
            legged["floating_base"] = True
            legged["base_residual"] = float(np.abs(residual[:, :6]).max())
            norm = np.abs(np.linalg.norm(pts["q"][:, 3:7], axis=1) - 1)
            legged["quaternion_norm_error"] = float(norm.max())
            judge("base residual (the unactuated base's rows of RNEA with the contact forces)", residual[:, :6],
                  tols.of(tau_units[:6]), places, sol.v_names[:6], tau_units[:6])
            judge("| |quaternion| - 1 |", norm, tols.quaternion, places, None, "")
    defect = np.abs(residual).max(axis=1)
    judge("RNEA defect |rnea(q, v, a) - tau|", residual[:, joints], tols.of(tau_units[joints]), places,
          sol.v_names[joints], tau_units[joints])
    defects = _judge_defects(judge, sol, model, tols, q_units, v_units)
    if sol.floating_base or sol.contacts:  # (open loop, a legged motion falls over: Solution.track runs it)
        q_roll, v_roll = np.full_like(sol.q, np.nan), np.full_like(sol.v, np.nan)
    else:
        try:
            q_roll, v_roll = sol.rollout(model, substeps)
        except ValueError:  # the open-loop rollout diverged (an unstable or badly resolved motion)
            q_roll, v_roll = np.full_like(sol.q, np.inf), np.full_like(sol.v, np.inf)
    violation = {}
    if sol.bounds is not None:
        b = sol.bounds
        over = {"q": np.maximum(np.maximum(b.q_min - pts["q"], pts["q"] - b.q_max), 0.0),
                "v": np.maximum(np.abs(pts["v"]) - b.v_max, 0.0), "tau": np.maximum(np.abs(pts["tau"]) - b.tau_max, 0.0)}
        limits = {"q": np.where(b.q_min - pts["q"] > pts["q"] - b.q_max, b.q_min, b.q_max), "v": b.v_max,
                  "tau": b.tau_max}
        names = {"q": (sol.q_names, q_units), "v": (sol.v_names, v_units), "tau": (sol.v_names, tau_units)}
        for what, amount in over.items():
            violation[what] = float(amount.max(initial=0.0))
            scale = np.maximum(1.0, np.abs(np.where(np.isfinite(limits[what]), limits[what], 0.0)))
            judge(f"{what} beyond its bound", amount, tols.bound * scale, places, *names[what])
    boundary = _boundary(sol, model, judge, tols, q_units, v_units)
    distance, closest = min_distance_along(sol, points)
    if distance < 0:
        failures.append(f"collision: {closest[0]} and {closest[1]} penetrate by {-distance:.3g} m at "
                        f"t = {closest[2]:.4g} s (exact geometry, coal)")
    return Verification(
        rnea_defect=float(defect.max()), rnea_defect_per_point=defect,
        rollout_q_error=float(np.abs(q_roll - sol.q).max()), rollout_v_error=float(np.abs(v_roll - sol.v).max()),
        rollout_q=q_roll, rollout_v=v_roll, collocation_error=sol.collocation_error(model),
        bound_violation=violation, boundary_error=boundary, substeps=substeps,
        between=sol.between_excess(points), points=points, defect=defects, failures=failures, tolerances=tols,
        min_distance=distance, closest=closest, **legged)


def _judge_contacts(judge, contacts, measures, tols, places) -> None:
    """The contacts' failures: position (height in a phase, slip, penetration) where the NLP holds it to
    tols.length, elsewhere in a phase to tols.length_between; cone, unilateral and zero force outside the
    phases to tols.force; touchdown at rest to tols.speed."""
    for c in contacts:
        m, frame = measures[c.frame], c.frame
        stance, held = m["stance"], m["held"]
        position = np.where(held, tols.length, tols.length_between)
        judge(f"height of {frame} above its plane during its contact phase", np.where(stance, m["height"], 0.0),
              position, places, None, "m")
        judge(f"slip of {frame} from where its contact phase began", m["slip"], position, places, None, "m")
        depth = np.maximum(-m["height"], 0.0)
        judge(f"penetration of {frame} below its plane", np.where(stance, 0.0, depth), tols.length, places, None, "m")
        if c.kind == "surface":
            judge(f"rotation of {frame} from its orientation when its contact phase began", m["rotation_slip"],
                  np.where(held, tols.angle, tols.angle_between), places, None, "rad")
        judge(f"friction cone of {frame} exceeded (|f_t| - mu f_n)", np.where(stance, np.maximum(-m["cone_margin"], 0),
                                                                             0.0), tols.force, places, None, "N")
        judge(f"normal force of {frame} pulling (-f_n)", np.where(stance, np.maximum(-m["normal_force"], 0), 0.0),
              tols.force, places, None, "N")
        judge(f"contact force of {frame} outside its phases", np.where(stance, 0.0, m["force"]), tols.force, places,
              None, "N")
        for i, speed in m["touchdown"].items():
            judge(f"speed of {frame} when put down", [speed], tols.speed, [places[i]], None, "m/s")


def _judge_defects(judge, sol, model, tols, q_units, v_units) -> dict:
    """The method's defects (:func:`method_defects`) judged per interval; returns their maxima."""
    d = method_defects(sol, model)
    method, N, h = sol.trajectory.method, sol.N, sol.T / sol.N
    ends = [f"s = {s:g}" for _, s in method.interior] + ["its end"]
    intervals = [f"interval {k} (t = {k * h:.4g} to {(k + 1) * h:.4g} s)" for k in range(N)]
    E = sol.layout.euclidean
    q_units_e = [q_units[i] for i in E]
    for what, values, names, tol, unit in (
            ("q", d["q"], [sol.q_names[i] for i in E], tols.of(q_units_e), q_units_e), ("v", d["v"], sol.v_names, tols.of(v_units), v_units),
            ("orientation", d.get("orientation"), [sol.q_names[i] for i in sol.layout.quaternion],
             np.full(len(sol.layout.quaternion), tols.angle), ["1"] * len(sol.layout.quaternion))):
        if values is None:
            continue
        judge(f"defect of {what} (the {method.name} equations)", values.reshape(N, -1), np.tile(tol, len(ends)),
              intervals, [f"{name} at {end}" for end in ends for name in names], list(unit) * len(ends))
    return {k: float(np.abs(v).max(initial=0.0)) for k, v in d.items()}


def _boundary(sol, model, judge, tols, q_units, v_units) -> dict:
    """The boundary-condition errors (maxima per condition), judged per coordinate; each quaternion (a
    floating base's, a ball joint's) by its rotation angle (either sign is the same orientation)."""
    boundary = {}
    if sol.start is None:
        return boundary
    layout = sol.layout
    E = layout.euclidean

    def configuration(name, q, target, place):
        if layout.rotations:  # (a quaternion by its angle: q and -q are one orientation)
            error = np.abs(q[E] - target[E])
            judge(f"{name} error", error[None, :], tols.of([q_units[i] for i in E]), [place],
                  [sol.q_names[i] for i in E], [q_units[i] for i in E])
            worst = float(error.max(initial=0.0))
            for i, _ in layout.rotations:
                a, b = q[i:i + 4], target[i:i + 4]
                angle = float(quaternion_angle(a / np.linalg.norm(a), b / np.linalg.norm(b)))
                what = "the base orientation" if sol.floating_base and i == 3 else f"ball joint {sol.q_names[i][:-3]}"
                judge(f"{name} error of {what}", [angle], tols.angle, [place], None, "rad")
                worst = max(worst, angle)
            return worst
        error = np.abs(q - target)
        judge(f"{name} error", error[None, :], tols.of(q_units), [place], sol.q_names, q_units)
        return float(error.max(initial=0.0))

    def velocity(name, v, target, place):
        error = np.abs(v - target)
        judge(f"{name} error", error[None, :], tols.of(v_units), [place], sol.v_names, v_units)
        return float(error.max(initial=0.0))

    boundary["start_q"] = configuration("start configuration", sol.q[0], sol.start[0], "t = 0 (the start)")
    boundary["start_v"] = velocity("start velocity", sol.v[0], sol.start[1], "t = 0 (the start)")
    checks = [("goal", 1.0, sol.goal)] if sol.goal is not None else []
    checks += [(f"waypoint_{i}", wp.fraction, wp) for i, wp in enumerate(sol.waypoints)]
    for name, fraction, spec in checks:
        at = sol.sample(fraction * sol.T)
        place = f"t = {fraction * sol.T:.4g} s (the {name.replace('_', ' ')})"
        if spec.q is not None:
            boundary[f"{name}_q"] = configuration(f"{name} configuration", at.q, spec.q, place)
        if getattr(spec, "v", None) is not None:
            boundary[f"{name}_v"] = velocity(f"{name} velocity", at.v, spec.v, place)
        if spec.target is not None:
            pose = frame_pose(model, at.q, spec.target.frame)
            if spec.target.position is not None:
                error = np.abs(pose[:3, 3] - spec.target.position)
                boundary[f"{name}_position"] = float(error.max())
                judge(f"{name} position error of {spec.target.frame}", error[None, :], tols.length, [place],
                      ["x", "y", "z"], "m")
            if spec.target.rotation is not None:
                angle = rotation_angle(spec.target.rotation.T @ pose[:3, :3])
                boundary[f"{name}_orientation"] = angle
                judge(f"{name} orientation error of {spec.target.frame}", [angle], tols.angle, [place], None, "rad")
    return boundary

# ---------------------------------------------------------------- reporting
