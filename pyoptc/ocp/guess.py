"""The starting point of IPOPT: a first trajectory through start, waypoints and goal, or a warm start.

Without a guess, q is piecewise linear in time through the start, the waypoints and the goal
(frame targets reached by a small inverse-kinematics solve), v its slope, a = 0 and tau the C++
RNEA of that motion. With a previous :class:`~pyoptc.ocp.solution.Solution`, its collocation
interpolation is sampled on the new grid (warm start across N, method and dynamics form).
"""
from __future__ import annotations

import casadi as cs
import numpy as np

from .._core import rnea
from .dynamics import RobotDynamics
from .solution import Solution
from .spec import INVERSE, FrameTarget


def inverse_kinematics(problem, dynamics: RobotDynamics, target: FrameTarget,
                       q_seed: np.ndarray) -> np.ndarray | None:
    """A configuration within the position bounds putting ``target.frame`` at the target, close to
    q_seed (a small IPOPT problem; orientation error 3 - trace(R_t^T R), which has no spurious
    minimum at the half turn); None if it fails."""
    q = cs.SX.sym("q", problem.nq)
    error = cs.SX(0)
    if target.position is not None:
        error += cs.sumsqr(dynamics.frame_position(target.frame)(q) - cs.DM(target.position))
    if target.rotation is not None:
        error += 3.0 - cs.trace(cs.mtimes(cs.DM(target.rotation).T, dynamics.frame_rotation(target.frame)(q)))
    nlp = {"x": q, "f": 1e3 * error + 1e-3 * cs.sumsqr(q - q_seed)}
    solver = cs.nlpsol("inverse_kinematics", "ipopt", nlp, {
        "print_time": False, "error_on_fail": False, "ipopt": {"print_level": 0, "sb": "yes", "max_iter": 200}})
    b = problem.bounds
    q_opt = np.asarray(solver(x0=np.clip(q_seed, b.q_min, b.q_max), lbx=b.q_min, ubx=b.q_max)["x"]).ravel()
    return q_opt if np.all(np.isfinite(q_opt)) else None


def _guess_anchors(transcription, problem) -> list:
    """(time fraction, q) anchors of the default guess: start, waypoints, goal (IK for frame targets)."""
    anchors = [(0.0, problem.q0)]
    previous = problem.q0
    for wp in sorted(problem.waypoints, key=lambda wp: wp.fraction):
        q = wp.q if wp.q is not None else inverse_kinematics(problem, transcription.dynamics, wp.target, previous)
        if q is not None:
            anchors.append((wp.fraction, q))
            previous = q
    goal, q_end = problem.goal_spec, None
    if goal is not None:
        q_end = goal.q if goal.q is not None else \
            (inverse_kinematics(problem, transcription.dynamics, goal.target, previous) if goal.target else None)
    anchors.append((1.0, previous if q_end is None else q_end))
    return anchors


def initial_guess(transcription, problem, guess=None) -> np.ndarray:
    """Decision vector to start IPOPT from.

    None: q piecewise linear in time through start, waypoints and goal (frame targets through a
    small inverse-kinematics solve), v its slope, a = 0, tau = RNEA(q, v, 0) from the C++ core,
    T the middle of its range. A Solution: its collocation interpolation sampled on this grid
    (warm start, also across N, method and dynamics form)."""
    tr, w, N, n = transcription, transcription.w_index, transcription.N, transcription.n
    if guess is not None and not isinstance(guess, Solution):
        raise ValueError(f"guess must be None or a Solution, got {type(guess).__name__}")
    if guess is not None and guess.q.shape[1] != n:
        raise ValueError(f"guess has {guess.q.shape[1]} joints, the problem {n}")
    T = float(np.clip(guess.T if guess is not None else 0.5 * (problem.t_min + problem.t_max),
                      problem.t_min, problem.t_max))
    x0 = np.zeros(w.size)
    x0[w["T"]] = T
    anchors = _guess_anchors(tr, problem) if guess is None else None
    for suffix, s in (("", np.arange(N + 1) / N), ("_mid", (np.arange(N) + 0.5) / N)):
        if suffix and not tr.midpoints:
            continue
        if guess is not None:
            sample = guess.sample(s * guess.T)
            q, v, a, tau = sample.q, sample.v, sample.a, sample.tau
        else:
            fr = np.array([f for f, _ in anchors])
            qs = np.array([q for _, q in anchors])
            q = np.column_stack([np.interp(s, fr, qs[:, j]) for j in range(n)])
            slopes = np.diff(qs, axis=0) / np.maximum(np.diff(fr), 1e-12)[:, None] / T
            v = slopes[np.clip(np.searchsorted(fr, s, side="right") - 1, 0, len(anchors) - 2)]
            a = np.zeros_like(q)
            tau = rnea(problem.reduced_model, q, v, a)
        x0[w["q" + suffix]], x0[w["v" + suffix]], x0[w["tau" + suffix]] = q, v, tau
        if tr.form == INVERSE:
            x0[w["a" + suffix]] = a
    return x0
