"""Checking a Solution with the C++ core, not with the NLP's functions: :func:`verify` and its parts.

The RNEA residual at every collocation point (batched pyoptc.rnea, with the contact wrenches as
fext), an open-loop RK4 rollout in the C++ simulator, Kelly's collocation error per interval, bounds
at the points and between them on the dense interpolation, boundary conditions, the contacts' cone,
slip and penetration (pyoptc.ocp.contacts), and the warnings of a converged plan; :func:`track` and
:func:`report` execute it under feedback. Everything here reads a Solution (its spec, trajectory and
method object); it must not import the problem or the transcription.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._core import aba, crba, frame_pose, rnea
from ..sim.control import ComputedTorque, PDFeedforward
from ..sim.simulation import SimulationResult, simulate
from .contacts import contact_checks, contact_fext, rotation_angle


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
    if sol.floating_base or sol.contacts:
        a = np.array([aba(model, x.q[i], x.v[i], x.tau[i], fext=fext_at(model, x.q[i], x.contact_forces, i))
                      for i in range(len(t))])
    else:
        a = aba(model, x.q, x.v, x.tau)
    err = np.hstack([np.abs(dq - sol.layout.euclidean_rate(x.q, x.v)), np.abs(dv - a)]).reshape(sol.N, m, -1)
    weights = np.ones(m)
    weights[1:-1:2], weights[2:-1:2] = 4.0, 2.0
    return h / (3.0 * (m - 1)) * np.einsum("j,kjc->kc", weights, err)


def fext_at(model, q, forces: dict, i: int) -> dict | None:
    """The contact forces at point i as the C++ core's fext (see contact_fext)."""
    return contact_fext(model, q, {k: f[i] for k, f in forces.items()}) if forces else None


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


def track(sol, model=None, dt: float = 1e-3, kp=400.0, kd=None, method: str = "rk4",
          saturate: bool = False, controller: str = "auto") -> SimulationResult:
    """Execute the plan in the C++ simulator under feedback around it, the reference sampled from
    the collocation interpolation every dt [s] (the control period, about 1e-3), from the
    planned start. Returns the simulation (t, q, v, a, tau, energy on the dt grid); compare with
    ``sol.sample(result.t)``.

    controller: "computed-torque": tau = M(q) (a_ref + Kp e + Kd de) + h(q, v), e = q_ref - q
        (needs a motor on every joint: ValueError on an underactuated model);
        "pd-feedforward": tau = tau_ref + M0 (Kp e + Kd de) on the actuated joints, 0 on passive
        ones, with M0 the diagonal of M(q_start) (so the gains keep their 1/s^2 meaning);
        "auto" (default): computed torque when every joint is actuated, else pd-feedforward.
    kp [1/s^2] scalar or (n,), kd default 2 sqrt(kp). saturate: clip to the model's effort limits
    (see pyoptc.simulate).

    Not for a floating base: executing a legged plan needs a simulation of its contacts, which
    pyoptc.simulate does not have (ValueError)."""
    model = model_of(sol, model)
    if sol.floating_base or sol.contacts:
        raise ValueError("track() needs a fixed-base plan without contacts: pyoptc.simulate has no contact "
                         "model, so a floating-base motion cannot be executed here (check it with verify())")
    if controller not in ("auto", "computed-torque", "pd-feedforward"):
        raise ValueError(f"controller must be 'auto', 'computed-torque' or 'pd-feedforward', got {controller!r}")
    if controller == "auto":
        controller = "pd-feedforward" if not np.all(model.actuated) else "computed-torque"
    steps = max(1, round(sol.T / dt))
    ref = sol.sample(np.linspace(0.0, sol.T, steps + 1))
    kd = 2.0 * np.sqrt(np.asarray(kp, dtype=float)) if kd is None else kd
    if controller == "computed-torque":
        law = ComputedTorque(model, ref.q, ref.v, ref.a, kp=kp, kd=kd)
    else:
        scale = np.diag(crba(model, sol.q[0]))
        law = PDFeedforward(model, ref.q, ref.tau, v_ref=ref.v, kp=scale * kp, kd=scale * kd)
    return simulate(model, sol.q[0], sol.v[0], dt=sol.T / steps, steps=steps, controller=law,
                    method=method, saturate=saturate)


def report(sol, model=None, dt: float = 1e-3) -> str:
    """What a user can trust the plan by: verify() with the C++ core; the plan executed by
    track(dt) (feedback in the C++ simulator: computed torque, or PD around the planned torques
    when joints are passive) with its largest |q - q_plan| and the largest torque it put on a
    passive joint (0 by construction); and the plan's warnings, if any."""
    model = model_of(sol, model)
    run = sol.track(model, dt=dt)
    error = np.abs(run.q - sol.sample(run.t).q).max()
    actuated = np.asarray(model.actuated, dtype=bool)
    law = "computed-torque" if actuated.all() else "PD + planned-torque"
    motion = max(float(np.ptp(sol.q, axis=0).max()), 1e-3)
    held = error <= 0.05 * motion
    lines = [f"verification with the C++ core: {sol.verify(model)}",
             f"executed every {dt * 1e3:g} ms with {law} feedback: max |q - q_plan| = {error:.1e} "
             + ("(an open-loop rollout may drift; feedback holds the plan)" if held else
                f"= {error / motion:.0%} of the motion: joint feedback does NOT hold this plan (an unstable "
                "motion of an underactuated robot needs a model-based stabilizer, e.g. time-varying LQR)")]
    if not actuated.all():
        lines.append(f"passive joints {', '.join(sol.passive_joints)}: tau = 0 in the plan, max |tau| applied "
                     f"when executing = {np.abs(run.tau[:, ~actuated]).max():.1e}")
    lines += [f"warning: {w}" for w in sol.warnings]
    return "\n".join(lines)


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


def quality_warnings(sol, model=None, points: int = 10) -> list[str]:
    """Why a converged plan may still not be what it seems, in words (empty when none applies):

    - a bound or path constraint broken by more than 1% of its limit between the collocation
      points (the constraints hold only at the points): raise N or solve with enforce_between=k;
    - a collocation error large relative to the motion (the integral of |d/dt x_interp -
      f(x_interp)| summed over the intervals above 5% of a position's range, 25% of a
      velocity's): N is too small to resolve the dynamics;
    - torque chattering (the sign of a joint's torque alternating between nearly every pair of
      consecutive collocation points) in a minimum-time problem: add minimize_torque_rate."""
    if not np.all(np.isfinite(sol.q)) or sol.model is None and model is None:
        return []
    model = model_of(sol, model)
    out = []
    for e in sol.between_excess(points).values():
        if e.amount > 0 and e.relative > 0.01:
            out.append(f"between the collocation points the planned {e}: raise N" + (
                "" if sol.floating_base else " or solve with enforce_between=k to add the bounds at k "
                "points inside every interval"))
    n = sol.q.shape[1]
    if sol.layout.rotations or sol.contacts:
        return out  # (the collocation-error test below reads columns as joints: no quaternion, no contact)
    error = sol.collocation_error(model).sum(axis=0)
    # each joint's range of motion, floored at a tenth of the largest one (a joint that barely
    # moves has no meaningful relative error of its own); velocities also at range(q) / T
    q_range, v_range = np.ptp(sol.q, axis=0), np.ptp(sol.v, axis=0)
    q_scale = np.maximum(q_range, 0.1 * q_range.max(initial=0.0))
    v_scale = np.maximum(np.maximum(v_range, 0.1 * v_range.max(initial=0.0)), q_scale / sol.T)
    motion = np.concatenate([q_scale, v_scale])
    limits = np.array([0.05] * n + [0.25] * n)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(motion > 0, error / motion, np.where(error > 1e-9, np.inf, 0.0))
    if np.any(ratio > limits):
        c = int(np.argmax(ratio / limits))
        what = ("position" if c < n else "velocity") + f" of {sol.joint_names[c % n]}"
        out.append(f"the collocation error of the {what} is {ratio[c]:.0%} of its range of motion: "
                   f"N = {sol.N} intervals do not resolve the dynamics (raise N)")
    if sol.cost_weights.get("time"):
        tau = sol.points()["tau"]
        big = np.abs(tau) > 0.01 * np.max(np.abs(tau), axis=0, initial=0.0)
        flips = (np.sign(tau[1:]) * np.sign(tau[:-1]) < 0) & big[1:] & big[:-1]
        chatter = np.flatnonzero(flips.mean(axis=0) > 0.8) if len(tau) > 4 else []
        if len(chatter):
            out.append(f"the torque of {', '.join(sol.joint_names[j] for j in chatter)} changes sign between "
                       "nearly every pair of collocation points (chatter, typical of minimum-time plans): "
                       "add prob.minimize_torque_rate(w) with a small weight")
    return out


def verify(sol, model=None, substeps: int = 10, points: int = 10) -> Verification:
    """Check the solution with the C++ core: RNEA defect at every collocation point (batched
    pyoptc.rnea), open-loop rollout drift (pyoptc.simulate), collocation error, bounds at the
    collocation points and between them (``points`` samples per interval of the interpolation,
    see :meth:`between_excess`), boundary conditions. ``model``: the model solved on (default:
    the problem's)."""
    model = model_of(sol, model)
    pts = sol.points()
    legged = {}
    if sol.floating_base or sol.contacts:
        forces = pts["contact_forces"]
        residual = np.array([rnea(model, pts["q"][i], pts["v"][i], pts["a"][i],
                                  fext=fext_at(model, pts["q"][i], forces, i)) - pts["tau"][i]
                             for i in range(len(pts["t"]))])
        defect = np.abs(residual).max(axis=1)
        legged["contact"] = contact_checks(model, sol.contacts, pts, sol.T)
        if sol.floating_base:
            legged["floating_base"] = True
            legged["base_residual"] = float(np.abs(residual[:, :6]).max())
            legged["quaternion_norm_error"] = float(np.abs(np.linalg.norm(pts["q"][:, 3:7], axis=1) - 1).max())
    else:
        defect = np.abs(rnea(model, pts["q"], pts["v"], pts["a"]) - pts["tau"]).max(axis=1)
    if sol.floating_base or sol.contacts:  # pyoptc.simulate has no contact model
        q_roll, v_roll = np.full_like(sol.q, np.nan), np.full_like(sol.v, np.nan)
    else:
        try:
            q_roll, v_roll = sol.rollout(model, substeps)
        except ValueError:  # the open-loop rollout diverged (an unstable or badly resolved motion)
            q_roll, v_roll = np.full_like(sol.q, np.inf), np.full_like(sol.v, np.inf)
    violation, boundary = {}, {}
    if sol.bounds is not None:
        b = sol.bounds
        violation = {
            "q": float(max(np.max(b.q_min - pts["q"]), np.max(pts["q"] - b.q_max), 0.0)),
            "v": float(max(np.max(np.abs(pts["v"]) - b.v_max), 0.0)),
            "tau": float(max(np.max(np.abs(pts["tau"]) - b.tau_max), 0.0)),
        }
    if sol.start is not None:
        boundary["start_q"] = float(np.abs(sol.q[0] - sol.start[0]).max())
        boundary["start_v"] = float(np.abs(sol.v[0] - sol.start[1]).max())
        checks = [("goal", 1.0, sol.goal)] if sol.goal is not None else []
        checks += [(f"waypoint_{i}", wp.fraction, wp) for i, wp in enumerate(sol.waypoints)]
        for name, fraction, spec in checks:
            at = sol.sample(fraction * sol.T)
            if spec.q is not None:
                boundary[f"{name}_q"] = float(np.abs(at.q - spec.q).max())
            if getattr(spec, "v", None) is not None:
                boundary[f"{name}_v"] = float(np.abs(at.v - spec.v).max())
            if spec.target is not None:
                pose = frame_pose(model, at.q, spec.target.frame)
                if spec.target.position is not None:
                    boundary[f"{name}_position"] = float(np.abs(pose[:3, 3] - spec.target.position).max())
                if spec.target.rotation is not None:
                    boundary[f"{name}_orientation"] = rotation_angle(spec.target.rotation.T @ pose[:3, :3])
    return Verification(
        rnea_defect=float(defect.max()), rnea_defect_per_point=defect,
        rollout_q_error=float(np.abs(q_roll - sol.q).max()), rollout_v_error=float(np.abs(v_roll - sol.v).max()),
        rollout_q=q_roll, rollout_v=v_roll, collocation_error=sol.collocation_error(model),
        bound_violation=violation, boundary_error=boundary, substeps=substeps,
        between=sol.between_excess(points), points=points, **legged)

# ---------------------------------------------------------------- reporting
