"""The pieces of the collocation NLP other than the contacts': dynamics, defects, path constraints, bounds
between the points, goal and waypoints, and the cost terms.

Each ``add_*`` function declares one kind of piece on a transcription under construction through its
builder API (``tr.point_symbols``, ``tr.interval_symbols``, ``tr.piece``, ``tr.add_constraint``,
``tr.add_objective``, ``tr.parameters``): one small SX function per kind, instanced over points or
intervals (see :mod:`pyoptc.ocp.nlp`). The method object (``tr.method``) gives every formula that
depends on the discretization — defects, quadrature, interpolants, control points — so nothing here
branches on it; the ``*_bounds`` functions give the bounds of these rows for one solve. It must not
import the problem, the transcription or the solution (the transcription calls it).
"""
from __future__ import annotations

import casadi as cs
import numpy as np

from . import floating_base as fb
from .contacts import frame_wrenches, velocity_slack
from .nlp import sx_piece
from .rotations import quaternion_multiply, quaternion_rotation
from .spec import INVERSE, FrameTarget


def frame_errors(dynamics, target: FrameTarget, q, R_target):
    """Constraint expressions of a frame target at configuration q: {kind: expression}.

    position (3,) [m]: equal to target.position (the value goes in the bounds);
    orientation (3,): vee(R_t^T R - R^T R_t) / 2 = 0 (sin(angle) * axis of R_t^T R);
    orientation_sign: trace(R_t^T R) >= 0, ruling out the half-turn that also zeroes it."""
    out = {}
    if target.position is not None:
        out["position"] = dynamics.frame_position(target.frame)(q)
    if target.rotation is not None:
        E = cs.mtimes(R_target.T, dynamics.frame_rotation(target.frame)(q))
        S = 0.5 * (E - E.T)
        out["orientation"] = cs.vertcat(S[2, 1], S[0, 2], S[1, 0])
        out["orientation_sign"] = cs.trace(E)
    return out


# --------------------------------------------------------------------------- dynamics and defects


def add_dynamics(tr, points) -> None:
    """Inverse form: RNEA(q, v, a) - tau = 0 at every point (the forward form has ABA inside the defects)."""
    if tr.form != INVERSE:
        return
    z, parts = tr.point_parts("z")
    inverse = tr.dynamics.with_forces([c.frame for c in tr.contacts])[0]
    residual = sx_piece("rnea_residual", z, inverse(parts["q"], parts["v"], parts["a"],
                                                    *frame_wrenches(tr, parts)) - parts["tau"])
    for (suffix, _), at in zip(tr.method.groups, points):
        tr.add_constraint("rnea" + suffix, residual, at)


def add_defects(tr, points) -> None:
    """The method's defects of every interval, one instance per interval, h = T / N (N a constant of the
    instances, so the function, and its compiled code, is the same for every N). q is integrated as the
    floating base's Euclidean part with its rates (v for a fixed base) and its quaternion by the
    Lie-group step; with the contacts' velocity slacks gamma_c, the configuration's rate at an interior
    point is v_m + sum_c J_c(q_m)^T gamma_c (J_c the contact's Jacobian, 3 or 6 rows), in the quadrature
    of q only (DIRCON's "q_dot_c = ... + J^T gamma", Posa, Kuindersma & Tedrake, ICRA 2016; see
    pyoptc.ocp.contacts)."""
    method, L, N = tr.method, tr.layout, tr.N
    values = tr.interval_symbols(acceleration_input=True)
    q, v, a = ([parts[i] for _, parts in values] for i in range(3))
    T, intervals = cs.SX.sym("T"), cs.SX.sym("N")
    h = T / intervals
    E = L.euclidean.tolist()  # q integrated as ordinary states, with rates f (= v for a fixed base)
    slacks = [cs.SX.sym(f"gamma_{c}", tr.contacts[c].size) for c in tr.slack_contacts]
    v_rate = [v[0]] + [vj + velocity_slack(tr, qj, slacks) for qj, vj in zip(q[1:-1], v[1:-1])] + [v[-1]]
    f = [L.euclidean_rate(qj, vj) for qj, vj in zip(q, v_rate)]
    dq = method.defects([qj[E] for qj in q], f, h)
    dv = method.defects(v, a, h)
    rotation = fb.rotation_defects(method, L, q, v, h, v_rate[1] - v[1] if slacks else None) if L.rotations \
        else [None] * len(dq)
    out = cs.vertcat(*[part for dqj, dvj, rj in zip(dq, dv, rotation) for part in (L.assemble(dqj, rj), dvj)])
    defects = tr.piece(f"{method.name.replace('-', '_')}_defects", [(z, parts[2]) for z, parts in values], out,
                       (*slacks, T), c=intervals)
    x_index = tr.interval_index(points, [tr.w_index[f"slack_{c}"] for c in tr.slack_contacts] + [tr.T_column(N)])
    ends = [suffix for suffix, _ in method.interior] + [""]  # (one defect per point after the interval's first)
    names = [f"defect_{x}{suffix}" for suffix in ends for x in ("q", "v")]
    sizes = [tr.nq, tr.nv] * len(ends)
    starts = np.cumsum([0] + sizes)
    tr.add_constraint("defects", defects, x_index, constants=np.full((N, 1), float(N)),
                      row_blocks=[(name, slice(starts[i], starts[i + 1])) for i, name in enumerate(names)])


def add_path(tr, points) -> None:
    """User path constraints at every collocation point (bounds set per solve)."""
    z, (q, v, _, tau) = tr.point_symbols("z")
    for c in tr.path_constraints:
        function = sx_piece(f"path_{c.name}", z, c.function(q, v, tau))
        for (suffix, _), at in zip(tr.method.groups, points):
            tr.add_constraint(f"path_{c.name}{suffix}", function, at)


def path_bounds(tr, path_constraints, lbg, ubg) -> None:
    for c in path_constraints:
        for suffix, _ in tr.method.groups:
            lbg[tr.g_index[f"path_{c.name}{suffix}"]], ubg[tr.g_index[f"path_{c.name}{suffix}"]] = c.lower, c.upper


def add_between(tr, points) -> None:
    """Bounds between the collocation points (k = enforce_between > 0): each interval is cut at
    s_j = j / (k + 1) into k + 1 pieces; the interpolants of q, v and tau on every piece are
    polynomials (the method's degrees) whose Bernstein control points — the values at the cuts and the
    interior points from the slopes there — are bounded like the variables, so by the convex-hull
    property q, v and tau stay within their bounds everywhere (a sufficient condition, conservative by
    O(1/(k+1)^2)). Path constraints, nonlinear in (q, v, tau), are imposed at the k cuts that are no
    collocation point. Rows per interval: see between_bounds."""
    k = tr.enforce_between
    if k == 0:
        return
    values = tr.interval_symbols(acceleration_input=True)
    q, v, a, tau = ([parts[i] for _, parts in values] for i in range(4))
    T, intervals = cs.SX.sym("T"), cs.SX.sym("N")  # (N a constant: one function for every N)
    kinds = ("q", "v", "tau")
    control, cuts = tr.method.control_points(k, [q, v], [v, a], [tau], T / intervals)
    rows = [(kinds[i], x) for i, x in control]
    for _, (qs, vs), (taus,) in cuts:  # the cuts themselves
        rows += [("q", qs), ("v", vs), ("tau", taus)]
        rows += [(("path", c.name), c.function(qs, vs, taus)) for c in tr.path_constraints]
    tr.between_rows = [kind for kind, _ in rows]
    between = tr.piece("between", [(z, parts[2]) for z, parts in values], cs.vertcat(*[x for _, x in rows]), (T,),
                       c=intervals)
    tr.add_constraint("between", between, tr.interval_index(points, [tr.T_column(tr.N)]),
                      constants=np.full((tr.N, 1), float(tr.N)))


def between_bounds(tr, bounds, path_constraints) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds of one interval's "between" rows (see add_between)."""
    tau_max = np.where(bounds.tau_max > 0, bounds.tau_max, np.inf)  # tau fixed to 0 there: its rows are 0 = 0
    lower = {"q": bounds.q_min, "v": -bounds.v_max, "tau": -tau_max}
    upper = {"q": bounds.q_max, "v": bounds.v_max, "tau": tau_max}
    for c in path_constraints:
        lower["path", c.name], upper["path", c.name] = c.lower, c.upper
    return (np.concatenate([lower[kind] for kind in tr.between_rows]),
            np.concatenate([upper[kind] for kind in tr.between_rows]))


# --------------------------------------------------------------------------- goal and waypoints


def add_boundary(tr) -> None:
    """Goal (final q, v, frame target) and waypoints; the start is fixed through the bounds."""
    w, N = tr.w_index, tr.N
    if tr.goal is not None:
        x = cs.SX.sym("x", tr.nq)
        xv = cs.SX.sym("x", tr.nv)
        if tr.goal.q is not None:
            _configuration_piece(tr, "goal_q", x, x, w["q"][N][None, :])
        if tr.goal.v is not None:
            tr.add_constraint("goal_v", sx_piece("identity_v", xv, xv), w["v"][N][None, :])
        if tr.goal.target is not None:
            _target_pieces(tr, "goal", tr.goal.target, (x, x, w["q"][N][None, :], None))
    for i, wp in enumerate(tr.waypoints):
        z, q, x_index, constants = configuration = _interpolated_q(tr, wp.fraction)
        c, values = constants or (None, None)
        if wp.q is not None:
            _configuration_piece(tr, f"waypoint_{i}_q", z, q, x_index, c, values)
        if wp.target is not None:
            _target_pieces(tr, f"waypoint_{i}", wp.target, configuration)


def _configuration_piece(tr, name: str, z, q, x_index, c=None, constants=None) -> None:
    """q = a given configuration (the value in the bounds). A unit quaternion (a floating base's, a ball
    joint's), whose 4 entries hold 3 degrees of freedom (4 equalities would be dependent: no constraint
    qualification), is compared by the vector part of quat_target^-1 (x) quat (3,) = 0 instead, the
    target quaternions a parameter ``<name>_quaternion``: zero exactly for the same rotation (either sign)."""
    L = tr.layout
    if not L.rotations:
        tr.add_constraint(name, sx_piece(name, z, q, c=c), x_index, constants=constants)
        return
    tr.parameters.add(f"{name}_quaternion", 4 * len(L.rotations))
    target = cs.SX.sym("target", 4 * len(L.rotations))
    errors = []
    for b, (i, _) in enumerate(L.rotations):
        t = target[4 * b:4 * b + 4]
        errors.append(quaternion_multiply(cs.vertcat(-t[0:3], t[3]), q[i:i + 4])[0:3])
    tr.add_constraint(name, sx_piece(name, z, cs.vertcat(q[L.euclidean.tolist()], *errors), target),
                      x_index, [f"{name}_quaternion"])


def _target_pieces(tr, prefix: str, target: FrameTarget, configuration) -> None:
    """Constraint pieces of a frame target on ``configuration`` = (z symbol, q(z), x_index (1, nz),
    None or (symbol c, constants (1, nc)))."""
    z, q, x_index, constants = configuration
    c, values = constants or (None, None)
    p_names, R = (), None
    if target.rotation is not None:
        tr.parameters.add(f"{prefix}_rotation", 9)
        p_names = (f"{prefix}_rotation",)
        R = cs.SX.sym("R", 9)
    for kind, expr in frame_errors(tr.dynamics, target, q, None if R is None else cs.reshape(R, 3, 3)).items():
        rotation = kind != "position"
        tr.add_constraint(f"{prefix}_{kind}", sx_piece(f"{prefix}_{kind}", z, expr, R if rotation else None, c),
                          x_index, p_names if rotation else (), values)


def _interpolated_q(tr, fraction: float):
    """q at time fraction * T on the method's interpolation: (z symbol, q(z), x_index (1, nz), constants
    (1, 2): s and N, numbers of the instance, so the function is the same for every N); the point's own
    variable when the time falls on a collocation point (no constants)."""
    w, n, method = tr.w_index, tr.nq, tr.method
    at = method.point_at(fraction)
    if at is not None:
        z = cs.SX.sym("q", n)
        return z, z, w["q" + method.groups[at[0]][0]][at[1]][None, :], None
    if tr.layout.rotations:
        raise ValueError(f"with a floating base or ball joints a waypoint must fall on {method.point_kinds} "
                         f"(time fraction {fraction:g} does not with N = {tr.N})")
    k, s = method.locate(fraction)
    points = method.interval_points(k)
    q = [cs.SX.sym(f"q_{i}", n) for i in range(len(points))]
    v = [cs.SX.sym(f"v_{i}", n) for i in range(len(points))]
    T, where = cs.SX.sym("T"), cs.SX.sym("s_N", 2)  # (s, N)
    x_index = np.concatenate([w["q" + method.groups[j][0]][i] for j, i in points]
                             + [w["v" + method.groups[j][0]][i] for j, i in points] + [w["T"][0]])
    return (cs.vertcat(*q, *v, T), method.state_at(where[0], q, v, T / where[1]), x_index[None, :],
            (where, np.array([[s, float(tr.N)]])))


def configuration_bounds(tr, name: str, value, lbg, ubg, p) -> None:
    """Bounds (and the target quaternion) of a configuration piece (goal_q, waypoint_<i>_q)."""
    rows = tr.g_index[name]
    L = tr.layout
    if not L.rotations:
        lbg[rows] = ubg[rows] = value
        return
    lbg[rows] = ubg[rows] = np.concatenate([value[L.euclidean], np.zeros(3 * len(L.rotations))])
    p[tr.p_index[f"{name}_quaternion"][0]] = value[L.quaternion]


def boundary_bounds(tr, spec, lbg, ubg, p) -> None:
    """The goal's and the waypoints' values in the bounds and parameters of their rows."""
    g, targets, goal = tr.g_index, [], spec.goal
    if goal is not None:
        if "goal_q" in g:
            configuration_bounds(tr, "goal_q", goal.q, lbg, ubg, p)
        if "goal_v" in g:
            lbg[g["goal_v"]] = ubg[g["goal_v"]] = goal.v
        if goal.target is not None:
            targets.append(("goal", goal.target))
    for i, wp in enumerate(spec.waypoints):
        if wp.q is not None:
            configuration_bounds(tr, f"waypoint_{i}_q", wp.q, lbg, ubg, p)
        if wp.target is not None:
            targets.append((f"waypoint_{i}", wp.target))
    for prefix, target in targets:
        if target.position is not None:
            lbg[g[f"{prefix}_position"]] = ubg[g[f"{prefix}_position"]] = target.position
        if target.rotation is not None:
            lbg[g[f"{prefix}_orientation_sign"]], ubg[g[f"{prefix}_orientation_sign"]] = 0.0, np.inf
            p[tr.p_index[f"{prefix}_rotation"][0]] = target.rotation.ravel(order="F")


# --------------------------------------------------------------------------- costs


#: the parameter holding a cost term's reference (its values: Transcription.arguments)
REFERENCES = {"base_orientation": "base_reference", "state_deviation": "state_reference"}


def add_costs(tr, spec, points) -> None:
    """Cost terms (each ``weight * term``, the weight a parameter named weight_<term>): running costs by the
    method's quadrature over all points, the torque rate exactly for its input interpolant, the final time,
    custom final costs at the last knot."""
    N, n, method = tr.N, tr.nv, tr.method
    weights = dict(spec.cost_weights)
    z, (q, v, a, tau) = tr.point_symbols("z", acceleration_input=True)
    T, wt, intervals = cs.SX.sym("T"), cs.SX.sym("w"), cs.SX.sym("N")  # (N a constant: one function for every N)
    running = [(name, expr) for name, expr in (("effort", cs.dot(tau, tau)), ("acceleration", cs.dot(a, a)))
               if weights.get(name)]
    running += [(c.name, c.function(q, v, tau)) for c in spec.custom_costs if not c.final]
    parts = tr.point_parts_of(z)
    if weights.get("contact_forces"):
        running.append(("contact_forces", sum(cs.dot(parts[f"force_{c}"], parts[f"force_{c}"])
                                              for c in range(len(tr.contacts)))))
    if weights.get("centroidal_momentum"):
        running.append(("centroidal_momentum", cs.sumsqr(tr.dynamics.centroidal_momentum(q, v))))
    reference = {}
    if weights.get("base_orientation"):
        tr.parameters.add("base_reference", 9)
        R_ref = cs.SX.sym("R_ref", 9)
        R = quaternion_rotation(q[3:7])
        running.append(("base_orientation", 3.0 - cs.trace(cs.mtimes(cs.reshape(R_ref, 3, 3).T, R))))
        reference["base_orientation"] = R_ref
    if weights.get("state_deviation"):
        size = tr.nq + 2 * tr.nv
        tr.parameters.add("state_reference", size)
        ref = cs.SX.sym("state_reference", size)  # [q_ref, w_q, w_v]
        q_ref, w_q, w_v = ref[:tr.nq], ref[tr.nq:tr.nq + tr.nv], ref[tr.nq + tr.nv:]
        e = w_q * tr.layout.deviation(q, q_ref)
        running.append(("state_deviation", cs.dot(e, e) + cs.sumsqr(w_v * v)))
        reference["state_deviation"] = ref
    quadrature = np.concatenate(method.quadrature_weights())[:, None]
    constants = np.hstack([quadrature, np.full_like(quadrature, N)])  # (weight, N) per point
    everywhere = np.vstack(points)
    x_index = np.hstack([everywhere, tr.T_column(len(everywhere))])
    quad = cs.SX.sym("quadrature_weight")
    for name, expr in running:
        p, p_names = (cs.vertcat(wt, reference[name]), ["weight_" + name, REFERENCES[name]]) \
            if name in reference else (wt, ["weight_" + name])
        function = tr.piece(f"{name}_integrand", [(z, a)], wt * quad * T / intervals * expr, (T,),
                            p, cs.vertcat(quad, intervals))
        tr.add_objective(name, function, x_index, p_names, constants)
    if weights.get("torque_rate"):
        u = [cs.SX.sym(f"tau_{j}", n) for j in range(len(method.groups) + 1)]
        value = wt * method.rate_squared_integral(u, T / intervals, cs.dot)
        taus = [tr.w_index["tau"][:-1]] + [tr.w_index["tau" + suffix] for suffix, _ in method.interior] \
            + [tr.w_index["tau"][1:]]
        tr.add_objective("torque_rate", sx_piece("torque_rate", cs.vertcat(*u, T), value, wt, intervals),
                         np.hstack(taus + [tr.T_column(N)]), ["weight_torque_rate"], np.full((N, 1), float(N)))
    if weights.get("time"):
        tr.add_objective("time", sx_piece("time", T, wt * T, wt), tr.T_column(1), ["weight_time"])
    for c in spec.custom_costs:
        if c.final:
            tr.add_objective(c.name, sx_piece(c.name, z, wt * c.function(q, v, tau), wt), points[0][N][None, :],
                             ["weight_" + c.name])
