"""The starting point of a solve: a first trajectory through start, waypoints and goal, or a warm start.

Without a guess, q is piecewise linear in time through the start, the waypoints and the goal
(frame targets reached by a small inverse-kinematics solve), v its slope, a = 0 and tau the C++
RNEA of that motion. With a previous :class:`~pyoptc.ocp.solution.Solution`, its interpolation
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


def check_guess(guess, nq: int, nv: int) -> None:
    """ValueError unless ``guess`` is None or a Solution of a robot with nq configuration and nv velocity entries
    (a warm start's, for any method)."""
    if guess is None:
        return
    if not isinstance(guess, Solution):
        raise ValueError(f"guess must be None or a Solution, got {type(guess).__name__}")
    shape = (np.shape(guess.q)[1], np.shape(guess.v)[1])
    if shape != (nq, nv):
        raise ValueError(f"guess has {shape[0]} configuration and {shape[1]} velocity entries, the problem {nq} and "
                         f"{nv}: warm start from a Solution of the same robot")


def initial_guess(transcription, spec, guess=None) -> np.ndarray:
    """Decision vector to start from.

    None: q piecewise linear in time through start, waypoints and goal (frame targets through a
    small inverse-kinematics solve; a floating base's orientation by slerp), v its slope, a = 0,
    contact forces m g / (number of contacts active at that time) along each one's normal (m the
    robot's mass), tau = RNEA(q, v, 0, fext) from the C++ core, T the middle of its range. A
    Solution: its interpolation sampled at this grid's points (warm start, also across N, method
    and dynamics form)."""
    tr, w, n = transcription, transcription.w_index, transcription.nq
    check_guess(guess, n, tr.nv)
    T = float(np.clip(guess.T if guess is not None else 0.5 * (spec.t_min + spec.t_max), spec.t_min, spec.t_max))
    x0 = np.zeros(w.size)
    x0[w["T"]] = T
    anchors = _guess_anchors(tr, spec) if guess is None else None
    model = spec.reduced_model
    for j, (suffix, _) in enumerate(tr.method.groups):
        s = tr.method.group_fractions(j)
        if guess is not None:
            sample = guess.sample(s * guess.T)
            q, v, a, tau = sample.q, sample.v, sample.a, sample.tau
            forces = sample.contact_forces
        else:
            q, v = interpolate_configurations(tr.layout, [f for f, _ in anchors], [q for _, q in anchors], s, T)
            a = np.zeros_like(v)
            forces = force_guess(tr.contacts, model, s * T, spec.t_max)
            tau = rnea(model, q, v, a, fext=contact_fext(model, q, forces) if forces else None)
        x0[w["q" + suffix]], x0[w["v" + suffix]], x0[w["tau" + suffix]] = q, v, tau
        for c, contact in enumerate(tr.contacts):
            if contact.frame in forces:
                x0[w[f"force_{c}" + suffix]] = forces[contact.frame]
        if tr.form == INVERSE:
            x0[w["a" + suffix]] = a
    return x0
