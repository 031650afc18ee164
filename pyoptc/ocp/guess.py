"""The starting point of a solve: a first trajectory through start, waypoints and goal, or a warm start.

Without a guess, q is piecewise linear in time through the start, the waypoints and the goal
(frame targets reached by a small inverse-kinematics solve), v its slope, a = 0 and tau the C++
RNEA of that motion; with contacts, the joints of every point in a phase are then solved so that the
contact frames stay where the phase holds them (:func:`hold_contacts`), the base keeping its path. With a previous :class:`~pyoptc.ocp.solution.Solution`, its interpolation
is sampled at the new grid's points (warm start across N, method and dynamics form). It reads a
ProblemSpec and the transcription's layout (its method's point groups); it must not import the
problem or the transcription.
"""
from __future__ import annotations

import casadi as cs
import numpy as np

from .._core import rnea
from .contacts import contact_fext, force_guess
from .dynamics import RobotDynamics
from .floating_base import interpolate_configurations
from .ipopt import NO_OPTION_FILE
from .solution import Solution
from .spec import INVERSE, FrameTarget


def inverse_kinematics(spec, dynamics: RobotDynamics, target: FrameTarget,
                       q_seed: np.ndarray) -> np.ndarray | None:
    """A configuration within the position bounds putting ``target.frame`` at the target, close to
    q_seed (a small IPOPT problem; orientation error 3 - trace(R_t^T R), which has no spurious
    minimum at the half turn); None if it fails."""
    q = cs.SX.sym("q", spec.nq)
    error = cs.SX(0)
    if target.position is not None:
        error += cs.sumsqr(dynamics.frame_position(target.frame)(q) - cs.DM(target.position))
    if target.rotation is not None:
        error += 3.0 - cs.trace(cs.mtimes(cs.DM(target.rotation).T, dynamics.frame_rotation(target.frame)(q)))
    nlp = {"x": q, "f": 1e3 * error + 1e-3 * cs.sumsqr(q - q_seed)}
    solver = cs.nlpsol("inverse_kinematics", "ipopt", nlp, {
        "print_time": False, "error_on_fail": False,
        "ipopt": {"print_level": 0, "sb": "yes", "max_iter": 200, **NO_OPTION_FILE}})
    b = spec.bounds
    q_opt = np.asarray(solver(x0=np.clip(q_seed, b.q_min, b.q_max), lbx=b.q_min, ubx=b.q_max)["x"]).ravel()
    if not np.all(np.isfinite(q_opt)):
        return None
    for i in ([3] if spec.floating_base else []) + spec.ball_quaternions:  # (the kinematics normalize the
        norm = np.linalg.norm(q_opt[i:i + 4])                              # quaternions; q must be unit)
        if norm < 1e-9:
            return None
        q_opt[i:i + 4] /= norm
    return q_opt


def _guess_anchors(transcription, spec) -> list:
    """(time fraction, q) anchors of the default guess: start, waypoints, goal (IK for frame targets)."""
    anchors = [(0.0, spec.q0)]
    previous = spec.q0
    for wp in sorted(spec.waypoints, key=lambda wp: wp.fraction):
        q = wp.q if wp.q is not None else inverse_kinematics(spec, transcription.dynamics, wp.target, previous)
        if q is not None:
            anchors.append((wp.fraction, q))
            previous = q
    goal, q_end = spec.goal, None
    if goal is not None:
        q_end = goal.q if goal.q is not None else \
            (inverse_kinematics(spec, transcription.dynamics, goal.target, previous) if goal.target else None)
    anchors.append((1.0, previous if q_end is None else q_end))
    return anchors


def hold_contacts(transcription, spec, t: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The configurations q (P, nq) of the points at times t (P,) in time order, with the joints (the 1-dof
    entries, not a floating base's nor a ball joint's quaternion) of every point inside a contact phase
    solved, by a small IPOPT problem per point seeded at the point before, so that each frame whose phase
    holds that point is where the phase holds it: its position at the phase's first point brought onto the
    contact plane (and a surface's orientation at that point). The base keeps the interpolated path, so the
    feet stop sliding with it (the interpolation moves them with the base); the start (data) is kept as is.
    Measured (Hermite-Simpson, IPOPT, against the interpolation alone): the Solo12 jump N = 59 43 iterations
    instead of 76 (the same optimum), but the Talos squat N = 40 30 instead of 28, the Solo12 trot N = 56 28
    instead of 27, the example jump (1 s) N = 20 96 instead of 57 (another optimum, cost 11.54 vs 12.62) and
    N = 50 101 instead of 88."""
    tr, L = transcription, transcription.layout
    joints = L.euclidean[3:] if L.floating else L.euclidean
    if not tr.contacts or not len(joints):
        return q
    tol = 1e-9 * spec.t_max
    x, fixed = cs.SX.sym("joints", len(joints)), cs.SX.sym("fixed", tr.nq)
    full = cs.SX(fixed)
    for i, k in enumerate(joints):
        full[int(k)] = x[i]
    error, targets, parameters = cs.SX(0), [], [fixed]
    for c in tr.contacts:  # (p_target, R_target, weight: 1 when the point is held, else 0)
        p_t, R_t, on = cs.SX.sym("p", 3), cs.SX.sym("R", 3, 3), cs.SX.sym("on")
        error += on * cs.sumsqr(tr.dynamics.frame_position(c.frame)(full) - p_t)
        if c.kind == "surface":
            error += on * (3.0 - cs.trace(cs.mtimes(R_t.T, tr.dynamics.frame_rotation(c.frame)(full))))
        parameters += [p_t, cs.reshape(R_t, 9, 1), on]
    seed = cs.SX.sym("seed", len(joints))
    solver = cs.nlpsol("hold_contacts", "ipopt", {"x": x, "p": cs.vertcat(*parameters, seed),
                                                  "f": 1e3 * error + 1e-4 * cs.sumsqr(x - seed)}, {
        "print_time": False, "error_on_fail": False,
        "ipopt": {"print_level": 0, "sb": "yes", "max_iter": 100, **NO_OPTION_FILE}})
    pose = {c.frame: cs.Function("pose", [x, fixed], [tr.dynamics.frame_position(c.frame)(full),
                                                      tr.dynamics.frame_rotation(c.frame)(full)]) for c in tr.contacts}
    out, anchors = np.array(q, dtype=float), {}
    lower, upper = spec.bounds.q_min[joints], spec.bounds.q_max[joints]
    for i in range(len(t)):
        held = [next((phase for phase in c.phases if phase[0] - tol <= t[i] <= phase[1] + tol), None)
                for c in tr.contacts]
        values = [out[i]]
        for c, phase in zip(tr.contacts, held):
            if phase is not None and (c.frame, phase) not in anchors:  # the phase's first point: where it holds
                p, R = (np.asarray(m) for m in pose[c.frame](out[i, joints], out[i]))
                n = np.asarray(c.normal)
                anchors[c.frame, phase] = (p.ravel() - (n @ p.ravel() - c.height) * n, R)
            p, R = anchors.get((c.frame, phase), (np.zeros(3), np.eye(3)))
            values += [p, R.ravel(order="F"), [1.0 if phase is not None else 0.0]]
        if i == 0 or not any(held):  # (the start is data)
            continue
        solved = solver(x0=out[i - 1, joints], p=np.concatenate([*map(np.ravel, values), q[i, joints]]),
                        lbx=lower, ubx=upper)
        if solver.stats()["success"]:
            out[i, joints] = np.asarray(solved["x"]).ravel()
    return out


def _held_paths(tr, spec, anchors, T: float) -> list:
    """Per point group, (q, v) of the interpolation with the contacts held (:func:`hold_contacts`), the joint
    velocities the slope of the joints' path through all the points."""
    groups = range(len(tr.method.groups))
    paths = [interpolate_configurations(tr.layout, [f for f, _ in anchors], [q for _, q in anchors],
                                        tr.method.group_fractions(j), T) for j in groups]
    times = tr.method.point_times(T)  # (t, group, k) in time order
    t = np.array([ti for ti, _, _ in times])
    q = hold_contacts(tr, spec, t, np.array([paths[j][0][k] for _, j, k in times]))
    L = tr.layout
    joints, rates = (L.euclidean[3:], L.euclidean_v[3:]) if L.floating else (L.euclidean, L.euclidean_v)
    slope = np.gradient(q[:, joints], t, axis=0)
    out = [(np.array(q_j, dtype=float), np.array(v_j, dtype=float)) for q_j, v_j in paths]
    for i, (_, j, k) in enumerate(times):
        out[j][0][k] = q[i]
        out[j][1][k, rates] = slope[i]
    return out


def initial_guess(transcription, spec, guess=None) -> np.ndarray:
    """Decision vector to start from.

    None: q piecewise linear in time through start, waypoints and goal (frame targets through a
    small inverse-kinematics solve; a floating base's orientation by slerp), v its slope, a = 0,
    contact forces m g / (number of contacts active at that time) along each one's normal (m the
    robot's mass), tau = RNEA(q, v, 0, fext) from the C++ core, T the middle of its range. A
    Solution: its interpolation sampled at this grid's points (warm start, also across N, method
    and dynamics form)."""
    tr, w, n = transcription, transcription.w_index, transcription.nq
    if guess is not None and not isinstance(guess, Solution):
        raise ValueError(f"guess must be None or a Solution, got {type(guess).__name__}")
    if guess is not None and (guess.q.shape[1] != n or guess.v.shape[1] != tr.nv):
        raise ValueError(f"guess has {guess.q.shape[1]} configuration entries, the problem {n}")
    T = float(np.clip(guess.T if guess is not None else 0.5 * (spec.t_min + spec.t_max), spec.t_min, spec.t_max))
    x0 = np.zeros(w.size)
    x0[w["T"]] = T
    anchors = _guess_anchors(tr, spec) if guess is None else None
    model = spec.reduced_model
    held = _held_paths(tr, spec, anchors, T) if guess is None and tr.contacts else None
    for j, (suffix, _) in enumerate(tr.method.groups):
        s = tr.method.group_fractions(j)
        if guess is not None:
            sample = guess.sample(s * guess.T)
            q, v, a, tau = sample.q, sample.v, sample.a, sample.tau
            forces = sample.contact_forces
        else:
            q, v = interpolate_configurations(tr.layout, [f for f, _ in anchors], [q for _, q in anchors], s, T)
            if held is not None:
                q, v = held[j]
            a = np.zeros_like(v)
            forces = force_guess(tr.contacts, model, s * T, spec.t_max)
            tau = rnea(model, q, v, a) if not forces else np.array(
                [rnea(model, q[i], v[i], a[i], fext=contact_fext(model, q[i], {k: f[i] for k, f in forces.items()}))
                 for i in range(len(s))])
        x0[w["q" + suffix]], x0[w["v" + suffix]], x0[w["tau" + suffix]] = q, v, tau
        for c, contact in enumerate(tr.contacts):
            if contact.frame in forces:
                x0[w[f"force_{c}" + suffix]] = forces[contact.frame]
        if tr.form == INVERSE:
            x0[w["a" + suffix]] = a
    return x0
