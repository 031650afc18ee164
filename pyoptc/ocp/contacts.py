"""Contacts with the ground in the OCP: one model in every place it appears.

A contact (:class:`pyoptc.ocp.spec.Contact`) is a frame touching a plane during phases, with a force (3,)
or wrench (6,) in the world frame at the frame's origin, in the linearized friction cone. This module
holds all of it: the checks of its definition (:func:`make_contact`), the friction pyramid, which
collocation points a phase holds, the NLP rows that hold a phase (:func:`add_contact_pieces`, on the
transcription's builder API), their bounds and the forces fixed outside the phases
(:func:`contact_bounds`), the forces as the C++ core's external forces (:func:`contact_fext`), the
first guess of the forces, the checks of a solution with the C++ kinematics (:func:`contact_checks`)
and the diagnosis before a solve (:func:`contact_hints`). How a phase is held (at the knots with a
velocity slack, or at every point) is the method's choice (pyoptc.ocp.methods: ``holds_at_knots``,
``slack_contacts``). It must not import the problem, the transcription or the solution.
"""
from __future__ import annotations

import math

import casadi as cs
import numpy as np

from .._core import frame_jacobian, frame_pose
from .checks import vector
from .nlp import sx_piece
from .spec import CONTACT_KINDS, Contact

#: Sides of the linearized friction cone: the pyramid inscribed in |f_t| <= mu f_n (its edges on the
#: cone), d_k . f <= mu cos(pi / sides) f_n for the unit tangent directions d_k at angles 2 pi k / sides,
#: so a force in it is in the exact cone (at most 1 - cos(pi / 8) = 7.6% conservative) and f_n >= 0
#: follows. Not the exact cone as mu^2 f_n^2 >= |f_t|^2, f_n >= 0: at f = 0 (lift-off) its gradient
#: vanishes, no direction satisfies both strictly (Mangasarian-Fromovitz fails), and IPOPT's multipliers
#: diverge; the pyramid's faces have constant gradients.
FRICTION_PYRAMID_SIDES = 8

#: The names of the contacts' constraint blocks ("<kind>_<c>"), for readable violations.
ROW_KINDS = ("cone", "contact", "touchdown", "hold", "rest", "clearance")


# --------------------------------------------------------------------------- the definition


def make_contact(model, frame: str, phases, *, kind: str, friction, normal, height, T: float, free_time: bool,
                 defined=()) -> Contact:
    """A checked Contact (see Problem.contact), or ValueError naming what is wrong; defined: the contacts
    given before (a frame has one contact, all its phases in one call); model None: the frame is checked
    by the caller."""
    if not isinstance(frame, str) or model is not None and not model.has_frame(frame):
        raise ValueError(f"contact: unknown frame {frame!r}; frames: {', '.join(model.frame_names)}")
    if kind not in CONTACT_KINDS:
        raise ValueError(f"contact {frame!r}: kind must be one of {', '.join(CONTACT_KINDS)}, got {kind!r}")
    if any(c.frame == frame for c in defined):
        raise ValueError(f"contact {frame!r} is already defined: give all its phases in one call")
    if free_time:
        raise ValueError("contacts need a fixed horizon: Problem(model, N, T=<seconds>), not (t_min, t_max)")
    try:
        mu = float(friction)
    except (TypeError, ValueError):
        raise ValueError(f"contact {frame!r}: friction must be a number, got {friction!r}") from None
    if not (math.isfinite(mu) and mu > 0):
        raise ValueError(f"contact {frame!r}: friction coefficient must be finite and > 0, got {friction!r}")
    n = vector(normal, 3, f"contact {frame!r} normal")
    if abs(np.linalg.norm(n) - 1.0) > 1e-9:
        raise ValueError(f"contact {frame!r}: normal must be a unit vector, got norm {np.linalg.norm(n):.6g}")
    h = float(height)
    if not math.isfinite(h):
        raise ValueError(f"contact {frame!r}: height must be finite, got {height!r}")
    try:
        spans = [(float(t0), float(t1)) for t0, t1 in phases]
    except (TypeError, ValueError):
        raise ValueError(f"contact {frame!r}: phases must be a list of (t0, t1) pairs [s], got {phases!r}") from None
    if not spans:
        raise ValueError(f"contact {frame!r}: give at least one phase (t0, t1)")
    tol = 1e-9 * T
    for t0, t1 in spans:
        if not (math.isfinite(t0) and math.isfinite(t1)) or t0 > t1:
            raise ValueError(f"contact {frame!r}: phase ({t0:g}, {t1:g}) must have t0 <= t1")
        if t0 < -tol or t1 > T + tol:
            raise ValueError(f"contact {frame!r}: phase ({t0:g}, {t1:g}) lies outside the horizon [0, {T:g}] s")
    spans.sort()
    for (a0, a1), (b0, b1) in zip(spans, spans[1:]):
        if b0 <= a1 + tol:
            raise ValueError(f"contact {frame!r}: phases ({a0:g}, {a1:g}) and ({b0:g}, {b1:g}) overlap (or touch: "
                             "merge them into one)")
    return Contact(frame, tuple(spans), kind, mu, tuple(float(x) for x in n / np.linalg.norm(n)), h)


def friction_pyramid(normal, mu: float, sides: int = FRICTION_PYRAMID_SIDES) -> np.ndarray:
    """(sides, 3) P with P f >= 0 the pyramid inscribed in the cone |f_t| <= mu n . f: row k is
    mu cos(pi / sides) n - d_k, d_k = cos(2 pi k / sides) t_1 + sin(2 pi k / sides) t_2 for an orthonormal
    tangent pair (t_1, t_2) of the unit normal n (see FRICTION_PYRAMID_SIDES)."""
    n = np.asarray(normal, dtype=float)
    e = np.eye(3)[int(np.argmin(np.abs(n)))]  # the axis least aligned with n
    t1 = np.cross(n, e)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    angles = 2 * np.pi * np.arange(sides) / sides
    d = np.cos(angles)[:, None] * t1 + np.sin(angles)[:, None] * t2
    return mu * np.cos(np.pi / sides) * n[None, :] - d


def phase_points(method, contacts, T: float) -> list[list[list[tuple[int, int]]]]:
    """For each contact, its phases, each the list of its collocation points (group, k) in time order (the
    phase's ends included, within 1e-9 T); ValueError for a phase that holds none."""
    out = []
    times = method.point_times(T)
    for contact in contacts:
        phases = []
        for t0, t1 in contact.phases:
            tol = 1e-9 * T
            points = [(j, k) for t, j, k in times if t0 - tol <= t <= t1 + tol]
            if not points:
                raise ValueError(f"contact {contact.frame}: phase ({t0:g}, {t1:g}) s holds no collocation point "
                                 f"with N = {method.N} (points every {T / method.N / len(method.groups):g} s): "
                                 "lengthen it or raise N")
            phases.append(points)
        out.append(phases)
    return out


# --------------------------------------------------------------------------- the NLP rows


def velocity_slack(tr, q, slacks):
    """sum_c J_c(q)^T gamma_c (nv,) over the contacts with slacks (tr.slack_contacts), J_c the contact
    frame's Jacobian rows of the contact (3 or 6, world axes), gamma_c its slack (3 or 6,)."""
    out = cs.SX.zeros(tr.nv)
    for c, gamma in zip(tr.slack_contacts, slacks):
        J = tr.dynamics.frame_jacobian(tr.contacts[c].frame)(q)[0:tr.contacts[c].size, :]
        out = out + cs.mtimes(J.T, gamma)
    return out


def frame_wrenches(tr, parts) -> list:
    """Each contact's wrench in its frame's axes (6,) from its world force: [R^T f; R^T torque]."""
    out = []
    for c, contact in enumerate(tr.contacts):
        f = parts[f"force_{c}"]
        Rt = tr.dynamics.frame_rotation(contact.frame)(parts["q"]).T
        torque = f[3:6] if contact.size == 6 else cs.SX.zeros(3)
        out.append(cs.vertcat(cs.mtimes(Rt, f[0:3]), cs.mtimes(Rt, torque)))
    return out


def add_contact_pieces(tr, points: list, T: float) -> None:
    """The rows that hold the contacts (bounds set per solve in :func:`contact_bounds`), on the transcription's
    builder API (tr.point_symbols, tr.piece, tr.add_constraint); points: per group, the (count,
    point size) decision-vector positions of its points. For contact c with normal n and height d and p, J the
    frame's position and Jacobian (linear rows; and angular ones for a surface contact):

    A phase is held in one of two ways. With Hermite-Simpson and contact_constraints="knots" (the
    default), a phase from a knot to a later knot is held at its KNOTS (the method's holds_at_knots), as
    DIRCON does (Posa, Kuindersma & Tedrake, "Optimization and stabilization of trajectories for constrained
    dynamical systems", ICRA 2016): position, velocity and acceleration at every knot, the midpoint
    force free, and a velocity slack gamma_c per interval (3 or 6,) in the Simpson quadrature of q,
    whose rate at the midpoint is v_m + J(q_m)^T gamma_c (see the defects; gamma -> 0 as N grows).
    Any other phase (trapezoidal, contact_constraints="points", or a phase starting or ending at a
    midpoint) is held at all its collocation POINTS, position only, and at its first point the
    acceleration. The rows:

    cone_<c> at every point of its phases: the inscribed friction pyramid, P f >= 0
        (:func:`friction_pyramid`; unilateral with it);
    touchdown_<c> at the first point of a phase (unless it is the start, which is data): n . p = d
        and the frame at rest, J v = 0;
    contact_<c> the frame's classical acceleration J a + dJ/dt v = 0: at every knot of a knot-held
        phase, at the first point of another;
    rest_<c> at the later knots of a knot-held phase: J v = 0 (not at the last knot when the goal
        fixes v there);
    hold_<c> at the later knots of a knot-held phase, the later points of another: the frame's
        position (and a surface's orientation, vee(R_0^T R - R^T R_0) / 2) equal to those at the
        knot (point) before, so at the phase's first (not at the last ones of a phase ending at the
        last knot whose position the goal's rows already give: :func:`position_held`);
    clearance_<c> at every point outside its phases: n . p >= d.

    Why: the contact is a holonomic constraint of index 3. Held by position at every point, the
    Hermite-Simpson interval (k, m, k+1) leaves a mode of the accelerations a_k = alpha,
    a_m = -alpha / 2 that moves no position and no velocity at any point (v(s) = v_k + h alpha
    (2 s^3 - 3 s^2 + s) returns to v_k at s = 1/2 and 1), pinned only by the acceleration at the
    phase's first point: exact for a frame linear in q, but through the kinematics' nonlinearity the
    optimizer lets alpha grow along the phase (Talos squat, N = 10: the whole robot, soles included,
    accelerating at -2.9 m/s^2 at the knots and +1.45 at the midpoints, the sole loads alternating
    310 / 510 N), and the position rows at consecutive points become nearly dependent (row-scaled
    constraint Jacobian: smallest singular values 1e-13 to 1e-14, rank deficient by 4 at N = 10,
    5 at N = 20), so IPOPT regularizes heavily (N = 40 did not converge). Held at the knots with the
    slack, each interval adds as many unknowns (a_m, a_{k+1}, gamma in the contact's directions) as
    conditions (p, v, a at k+1): for a frame linear in q, gamma = 0 and a = 0 at every point is the
    only solution, and the Jacobian keeps full rank. (Position and acceleration at every point
    without the slack would be dependent; the acceleration alone lets the position drift.)
    Trapezoidal keeps the points: its mode a_{k+1} = -a_k is pinned the same way."""
    if not tr.contacts:
        return
    method, N = tr.method, tr.N
    z, (q, v, a, _) = tr.point_symbols("z", acceleration_input=True)
    z0, (q0, _, _, _) = tr.point_symbols("z0")
    parts = tr.point_parts_of(z)
    at = lambda pts: np.array([points[j][k] for j, k in pts])  # noqa: E731
    q_rate = tr.layout.configuration_rate(q, v)
    for c, (contact, phases) in enumerate(zip(tr.contacts, phase_points(method, tr.contacts, T))):
        n = cs.DM(list(contact.normal))
        f = parts[f"force_{c}"][0:3]
        cone = cs.mtimes(cs.DM(friction_pyramid(contact.normal, contact.friction)), f)
        active = [pt for phase in phases for pt in phase]
        tr.add_constraint(f"cone_{c}", sx_piece(f"cone_{c}", z, cone), at(active))
        J = tr.dynamics.frame_jacobian(contact.frame)(q)[0:contact.size, :]
        velocity = cs.mtimes(J, v)
        acceleration = cs.mtimes(J, a) + cs.mtimes(cs.jacobian(velocity, q), q_rate)  # J a + dJ/dt v
        position = tr.dynamics.frame_position(contact.frame)
        # the points a phase holds: its knots (knot-held phases) or all its points
        knot_held = [method.holds_at_knots(phase) for phase in phases]
        chains = [[pt for pt in phase if not pt[0]] if held else phase for phase, held in zip(phases, knot_held)]
        accelerated = [pt for held, chain in zip(knot_held, chains) for pt in (chain if held else chain[:1])]
        tr.add_constraint(f"contact_{c}", tr.piece(f"contact_{c}", [(z, a)], acceleration), at(accelerated))
        # (not at the last knot when the goal gives v there: J v_N = 0 would repeat it, a dependent row)
        fixed_end = tr.goal is not None and tr.goal.v is not None
        resting = [pt for held, chain in zip(knot_held, chains) if held for pt in chain[1:]
                   if not (fixed_end and pt == (0, N))]
        if resting:
            tr.add_constraint(f"rest_{c}", sx_piece(f"rest_{c}", z, velocity), at(resting))
        firsts = [phase[0] for phase in phases if phase[0] != (0, 0)]
        if firsts:
            touchdown = cs.vertcat(cs.dot(n, position(q)), velocity)
            tr.add_constraint(f"touchdown_{c}", sx_piece(f"touchdown_{c}", z, touchdown), at(firsts))
        hold = [position(q) - position(q0)]
        if contact.kind == "surface":
            rotation = tr.dynamics.frame_rotation(contact.frame)
            E = cs.mtimes(rotation(q0).T, rotation(q))
            hold.append(0.5 * cs.vertcat(E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]))
        # (each point against the one before it: the same equalities as against the first point, with
        # a banded KKT matrix instead of every point coupled to the first)
        held = [position_held(method, tr.goal, phase, chain) for phase, chain in zip(phases, chains)]
        pairs = [np.concatenate([points[j][k], points[before[0]][before[1]]])
                 for chain in held for (j, k), before in zip(chain[1:], chain[:-1])]
        if pairs:
            tr.add_constraint(f"hold_{c}", sx_piece(f"hold_{c}", cs.vertcat(z, z0), cs.vertcat(*hold)),
                              np.array(pairs))
        inside = set(active)
        outside = [(j, k) for _, j, k in method.point_times(T) if (j, k) not in inside]
        if outside:
            tr.add_constraint(f"clearance_{c}", sx_piece(f"clearance_{c}", z, cs.dot(n, position(q))), at(outside))


def position_held(method, goal, phase, chain) -> list:
    """The points of a phase whose position the hold rows tie to the point before: its chain (knots of a
    knot-held phase, all points of another), less the last one when the goal's boundary rows already
    give its position exactly, which would make dependent rows (IPOPT then regularizes): a whole goal
    configuration q_N for a phase that begins at t = 0 and ends at the last knot N. The start fixes the
    frame's position there, the hold rows carry it to N, and the goal gives it again; Problem.spec()
    refuses a goal that puts the frame elsewhere (contact_conflicts), so the dropped row is implied to
    verify()'s tolerance. (A goal velocity v_N is no such case: the hold rows and the defects carry the
    frame's velocity J v from knot to knot only for a frame linear in q, so with a curved kinematic chain
    the last position would be off by the integration error; it keeps its row. The start is data in the
    bounds, so no contact row at t = 0 repeats it: touchdown and rest rows begin after it.)"""
    if goal is None or len(chain) < 2 or chain[-1] != (0, method.N):
        return chain
    implied = goal.q is not None and phase[0] == (0, 0)
    return chain[:-1] if implied else chain


def contact_bounds(tr, T: float, lbx, ubx, lbg, ubg) -> None:
    """Fix the forces to zero outside the contacts' phases (and the velocity slacks outside the intervals of
    knot-held phases); bound the contact rows (see add_contact_pieces)."""
    w, g, method = tr.w_index, tr.g_index, tr.method
    for c, (contact, phases) in enumerate(zip(tr.contacts, phase_points(method, tr.contacts, T))):
        active = {pt for phase in phases for pt in phase}
        for j, (suffix, _) in enumerate(method.groups):
            for k in range(method.count(j)):
                if (j, k) not in active:
                    lbx[w[f"force_{c}{suffix}"][k]] = ubx[w[f"force_{c}{suffix}"][k]] = 0.0
        if c in tr.slack_contacts:  # the velocity slacks: free in the intervals of knot-held phases only
            held = {k for phase in phases for k in method.held_intervals(phase)}
            for k in range(tr.N):
                if k not in held:
                    lbx[w[f"slack_{c}"][k]] = ubx[w[f"slack_{c}"][k]] = 0.0
        lbg[g[f"cone_{c}"]], ubg[g[f"cone_{c}"]] = 0.0, np.inf
        if f"touchdown_{c}" in g:
            rows = g[f"touchdown_{c}"]
            lbg[rows[:, 0]] = ubg[rows[:, 0]] = contact.height
        if f"clearance_{c}" in g:
            lbg[g[f"clearance_{c}"]], ubg[g[f"clearance_{c}"]] = contact.height, np.inf


# --------------------------------------------------------------------------- numbers: guess, C++ checks, hints


def contact_fext(model, q, forces: dict) -> dict:
    """World contact forces as the C++ core's fext at configuration q (nq,): {frame: f (3,) or [f; torque]
    (6,) at the frame's origin, world axes} -> {link: wrench (6,) in the link's frame about its origin},
    [R_L^T f; R_L^T (torque + (p - p_L) x f)] (Featherstone 2008, sec. 2.8: moving a force's reference
    point). Along a trajectory, q (P, nq) and forces {frame: (P, 3 | 6)} give {link: (P, 6)}, one wrench per
    configuration (pyoptc.rnea and pyoptc.aba take them with a batch of states). Frames fixed to the world
    (no link) feel nothing."""
    out = {}
    for frame, f in forces.items():
        body = model.frame_body(frame)
        if body < 0:
            continue
        link = model.body_names[body]
        f = np.asarray(f, dtype=float)
        w = np.zeros(f.shape[:-1] + (6,))
        w[..., :f.shape[-1]] = f
        T_link = frame_pose(model, q, link)
        R, r = T_link[..., :3, :3], frame_pose(model, q, frame)[..., :3, 3] - T_link[..., :3, 3]
        wrench = np.concatenate([_rotate_back(R, w[..., :3]), _rotate_back(R, w[..., 3:] + np.cross(r, w[..., :3]))],
                                axis=-1)
        out[link] = out.get(link, 0.0) + wrench
    return out


def _rotate_back(R, x):
    """R^T x for rotations R (..., 3, 3) and vectors x (..., 3)."""
    return np.einsum("...ji,...j->...i", R, x)


def force_guess(contacts, model, t, T: float) -> dict:
    """{frame: (len(t), 3 | 6)}: m g / (contacts active at t) along each active contact's normal, m the
    model's mass (the first guess of the forces)."""
    if not contacts:
        return {}
    tol = 1e-9 * T
    weight = model.total_mass * float(np.linalg.norm(model.gravity))
    active = np.array([[c.active(ti, tol) for c in contacts] for ti in t], dtype=float)  # (k, contacts)
    share = weight / np.maximum(active.sum(axis=1), 1.0)
    out = {}
    for c, contact in enumerate(contacts):
        f = np.zeros((len(t), contact.size))
        f[:, :3] = (active[:, c] * share)[:, None] * np.asarray(contact.normal)
        out[contact.frame] = f
    return out


def rotation_angle(R: np.ndarray) -> float:
    """The angle [rad] of a rotation matrix."""
    return float(np.arccos(np.clip(0.5 * (np.trace(R) - 1.0), -1.0, 1.0)))


def contact_measures(model, contacts, pts: dict, T: float, method) -> dict:
    """{frame: measures} of a trajectory's collocation points ``pts`` (Solution.points(), in the order of
    ``method.point_times(T)``) with the C++ kinematics, each (P,) over the points: "height" n . p - d [m];
    "stance" (in one of its phases), "held" (a point whose position the NLP holds: every point of a phase
    held at every point, the knots of a knot-held phase; the others are held only through the integration);
    "slip" distance from the position at its phase's first point [m] (0 outside the phases);
    "rotation_slip" [rad] (surface contacts); "normal_force" f . n [N]; "cone_margin" mu f_n - |f_t| [N];
    "force" |f| [N] (f the force, or the force of a wrench); "touchdown": {point index: |J v| [m/s]} at
    the phases' first points after t = 0 (where the NLP puts the frame down at rest)."""
    out = {}
    index = {(j, k): i for i, (_, j, k) in enumerate(method.point_times(T))}
    for contact, phases in zip(contacts, phase_points(method, contacts, T)):
        n = np.asarray(contact.normal, dtype=float)
        f = pts["contact_forces"][contact.frame][:, :3]
        fn = f @ n
        poses = frame_pose(model, pts["q"], contact.frame)
        P = len(poses)
        m = {"height": poses[:, :3, 3] @ n - contact.height, "stance": np.zeros(P, bool), "held": np.zeros(P, bool),
             "slip": np.zeros(P), "rotation_slip": np.zeros(P), "normal_force": fn,
             "cone_margin": contact.friction * fn - np.linalg.norm(f - fn[:, None] * n, axis=1),
             "force": np.linalg.norm(f, axis=1), "touchdown": {}}
        for phase in phases:
            inside = np.array([index[pt] for pt in phase])
            first = inside[0]
            m["stance"][inside] = True
            knots = method.holds_at_knots(phase)
            m["held"][[index[pt] for pt in phase if not (knots and pt[0])]] = True
            m["slip"][inside] = np.linalg.norm(poses[inside, :3, 3] - poses[first, :3, 3], axis=1)
            m["rotation_slip"][inside] = [rotation_angle(poses[first, :3, :3].T @ poses[i, :3, :3]) for i in inside]
            if phase[0] != (0, 0):
                J = frame_jacobian(model, pts["q"][first], contact.frame)[:contact.size]
                m["touchdown"][int(first)] = float(np.linalg.norm(J @ pts["v"][first]))
        out[contact.frame] = m
    return out


def contact_checks(measures: dict, contacts) -> dict:
    """{frame: checks} of :func:`contact_measures`: "cone_margin" (min over the stance points of mu f_n -
    |f_t| [N]), "normal_force_min" [N], "slip" (max distance from the position at the phase's first point
    [m]; "rotation_slip" [rad] for a surface), "height" (max |n . p - d| over the stance points [m]: 0 when
    the frame is on its plane), "penetration" (max depth below the plane over all points [m]),
    "touchdown_speed" (max |J v| at the phases' first points [m/s]); see pyoptc.ocp.Verification."""
    out = {}
    for contact in contacts:
        m = measures[contact.frame]
        stance = m["stance"]
        checks = {"cone_margin": float(np.min(m["cone_margin"][stance], initial=np.inf)),
                  "normal_force_min": float(np.min(m["normal_force"][stance], initial=np.inf)),
                  "slip": float(m["slip"].max(initial=0.0)),
                  "height": float(np.abs(m["height"][stance]).max(initial=0.0)),
                  "penetration": float(max(0.0, -m["height"].min(initial=0.0))),
                  "touchdown_speed": float(max(m["touchdown"].values(), default=0.0))}
        if contact.kind == "surface":
            checks["rotation_slip"] = float(m["rotation_slip"].max(initial=0.0))
        out[contact.frame] = checks
    return out


def contact_conflicts(spec) -> list[str]:
    """What the contacts make impossible, found on the data (each a sentence naming the frame and the
    gap): a phase from t = 0 whose frame the start puts off its plane or moves (it cannot get there:
    the start is data); a goal or a waypoint (a whole configuration, a final velocity with it, or a
    target on the contact frame) at a time of a phase that puts the frame off its plane, or away from
    where the phase holds it since t = 0. Compared with verify()'s tolerances (pyoptc.ocp.verdict) at
    the start: Problem.spec() refuses them (ValueError)."""
    from .verdict import RELATIVE, robot_size

    if spec.q0 is None or not spec.contacts:
        return []
    model, T = spec.reduced_model, spec.t_max
    length = RELATIVE * max(robot_size(model, spec.q0), 1.0)
    angle, speed = RELATIVE, RELATIVE * max(robot_size(model, spec.q0), 1.0) * max(1.0, 1.0 / T)
    out = []
    checks = [("the goal", 1.0, spec.goal)] if spec.goal is not None else []
    checks += [(f"the waypoint at {wp.fraction:g} T", wp.fraction, wp) for wp in spec.waypoints]
    for c in spec.contacts:
        n = np.asarray(c.normal, dtype=float)
        start = frame_pose(model, spec.q0, c.frame)
        from_start = c.phases[0][0] <= 1e-9 * T
        if from_start:
            gap = float(n @ start[:3, 3] - c.height)
            if abs(gap) > length:
                out.append(f"contact {c.frame} is in contact at t = 0 but the start puts it {abs(gap):.4g} m "
                           f"{'above' if gap > 0 else 'below'} its plane (height {c.height:g} m, normal "
                           f"{np.round(n, 6).tolist()}): start with {c.frame} on the plane or begin the phase later")
            J = frame_jacobian(model, spec.q0, c.frame)[:c.size]
            moving = float(np.linalg.norm(J @ spec.v0))
            if moving > speed:
                out.append(f"the start velocity moves {c.frame} at {moving:.4g} m/s, but its contact holds it "
                           "from t = 0: start it at rest")
        for what, fraction, target in checks:
            phase = next(((t0, t1) for t0, t1 in c.phases if t0 - 1e-9 * T <= fraction * T <= t1 + 1e-9 * T), None)
            if phase is None:
                continue
            held = "since t = 0" if phase[0] <= 1e-9 * T else f"from t = {phase[0]:g} s"
            poses = []
            if target.q is not None:
                poses.append(("configuration", frame_pose(model, target.q, c.frame)))
            if target.target is not None and target.target.frame == c.frame:
                pose = np.full((4, 4), np.nan)
                if target.target.position is not None:
                    pose[:3, 3] = target.target.position
                if target.target.rotation is not None:
                    pose[:3, :3] = target.target.rotation
                poses.append((f"target of {c.frame}", pose))
            for kind, pose in poses:
                p = pose[:3, 3]
                if np.all(np.isfinite(p)):
                    if phase[0] <= 1e-9 * T:
                        gap = float(np.linalg.norm(p - start[:3, 3]))
                        if gap > length:
                            out.append(f"{what}'s {kind} puts {c.frame} {gap:.4g} m from where its contact holds it "
                                       f"{held} (its start position {np.round(start[:3, 3], 6).tolist()} m)")
                    else:
                        gap = float(n @ p - c.height)
                        if abs(gap) > length:
                            out.append(f"{what}'s {kind} puts {c.frame} {abs(gap):.4g} m "
                                       f"{'above' if gap > 0 else 'below'} its plane, where its contact holds it "
                                       f"{held} (height {c.height:g} m)")
                if c.kind == "surface" and phase[0] <= 1e-9 * T and np.all(np.isfinite(pose[:3, :3])):
                    turn = rotation_angle(start[:3, :3].T @ pose[:3, :3])
                    if turn > angle:
                        out.append(f"{what}'s {kind} turns {c.frame} by {turn:.4g} rad from the orientation its "
                                   f"surface contact holds {held}")
            v = getattr(target, "v", None)
            if target.q is not None and v is not None:
                moving = float(np.linalg.norm(frame_jacobian(model, target.q, c.frame)[:c.size] @ v))
                if moving > speed:
                    out.append(f"{what}'s final velocity moves {c.frame} at {moving:.4g} m/s, but its contact holds "
                               f"it {held} to the end")
    return out


def contact_hints(spec) -> list[str]:
    """Why the contacts may make a problem infeasible, found on the data: the conflicts of
    :func:`contact_conflicts` (which Problem.spec() refuses), and a whole goal configuration that
    over-determines a phase put down during the horizon and held to the end."""
    hints = contact_conflicts(spec)
    if spec.q0 is None:
        return hints
    goal = spec.goal
    held = [c.frame for c in spec.contacts if c.phases[-1][1] >= spec.t_max * (1 - 1e-9) and c.phases[-1][0] > 0]
    if goal is not None and goal.q is not None and held:
        hints.append(f"a whole goal configuration with {', '.join(held)} put down during the last phase "
                     "over-determines the end (the touchdown already fixes the foot's height), so IPOPT "
                     "relaxes the fixed start by ~1e-8; give the goal as a frame pose (goal(frame=...)) instead")
    return hints
