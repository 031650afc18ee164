"""Why a problem may be infeasible, found on its data before any solve (a few C++ calls).

:func:`hints` reads a :class:`pyoptc.ocp.spec.ProblemSpec` and returns sentences; Problem.spec() stores
them, Problem.solve warns them, a failed Solution repeats them. It must not import the problem, the
transcription or the solution.
"""
from __future__ import annotations

import numpy as np

from .._core import Model, rnea
from .contacts import contact_hints
from .floating_base import Layout
from .spec import Bounds


def hints(spec) -> list[str]:
    """Readable reasons why the problem ``spec`` (a ProblemSpec, complete or not) may be infeasible, found
    on the data without solving (cheap: a few C++ RNEA and kinematics calls). Problem.spec() keeps them
    (spec.hints), Problem.solve reports them as a UserWarning before IPOPT starts, and a failed
    Solution's message repeats them:

    - the goal or a waypoint configuration outside the position bounds;
    - a final velocity above the velocity bounds;
    - a joint's travel from the start to the goal longer than v_max * T (T's upper bound);
    - a frame target farther from the chain's first joint than the chain reaches (the sum of
      the distances between the joint origins from the kinematic tree, plus prismatic travel);
    - the start or the goal outside a path constraint that does not depend on tau (nor, at a
      goal with a free final velocity, on v).

    A start or goal at rest that the torque limits cannot hold is not among them (the acceleration there
    is free: a plan can pass through it, as a thrown ball through its apex): see :func:`notes`."""
    hints, b, model = [], spec.bounds, spec.reduced_model
    q_names, names = spec.q_names, spec.v_names  # (q's entries; v's and tau's)
    zero = np.zeros(spec.nv)

    def outside(q, what):
        bad = np.flatnonzero((q < b.q_min) | (q > b.q_max))
        hints.extend(f"{what} {q_names[i]} = {q[i]:.6g} is outside its position bounds "
                     f"[{b.q_min[i]:.6g}, {b.q_max[i]:.6g}]" for i in bad)

    def path_outside(q, v, what):
        for c in spec.path_constraints:
            f = c.function
            if f.sparsity_jac(2, 0).nnz() or (v is None and f.sparsity_jac(1, 0).nnz()):
                continue  # depends on tau (or on a free v): the optimizer may still satisfy it
            value = np.asarray(f(q, zero if v is None else v, zero), dtype=float).ravel()
            miss = np.maximum(c.lower - value, value - c.upper)
            if np.any(miss > 1e-9 * np.maximum(1.0, np.abs(value))):
                r = int(np.argmax(miss))
                hints.append(f"path constraint {c.name} is violated by {miss[r]:.6g} at {what} "
                             f"({c.lower[r]:.6g} <= {value[r]:.6g} <= {c.upper[r]:.6g} does not hold)")

    goal = spec.goal
    if spec.floating_base:  # the base is held by its contacts, not by torques: only contact checks here
        return contact_hints(spec)
    if spec.q0 is not None:
        path_outside(spec.q0, spec.v0, "t = 0 (the start)")
    if goal is not None and goal.q is not None:
        outside(goal.q, "goal")
        path_outside(goal.q, goal.v, "t = T (the goal)")
        if spec.q0 is not None:  # (the 1-dof joints: a ball joint's quaternion is no distance)
            L = Layout(spec.nq, spec.nv, False, spec.ball_quaternions)
            travel, v_max = np.abs(goal.q - spec.q0)[L.euclidean], b.v_max[L.euclidean_v]
            bad = np.flatnonzero(travel > v_max * spec.t_max * (1 + 1e-12))
            hints.extend(f"{names[L.euclidean_v[i]]} must travel {travel[i]:.6g} but |v| <= {v_max[i]:.6g} allows "
                         f"at most {v_max[i] * spec.t_max:.6g} in T = {spec.t_max:g} s" for i in bad)
    if goal is not None and goal.v is not None:
        bad = np.flatnonzero(np.abs(goal.v) > b.v_max)
        hints.extend(f"final velocity of {names[i]} |{goal.v[i]:.6g}| exceeds {b.v_max[i]:.6g}" for i in bad)
    targets = [("goal", goal.target)] if goal is not None and goal.target is not None else []
    for wp in spec.waypoints:
        if wp.q is not None:
            outside(wp.q, f"waypoint at {wp.fraction:g}:")
        if wp.target is not None:
            targets.append((f"waypoint at {wp.fraction:g}", wp.target))
    for what, target in targets:
        if target.position is not None:
            hint = beyond_reach(model, target.frame, target.position, b)
            if hint:
                hints.append(f"{what}: {hint}")
    return hints


def notes(spec) -> list[str]:
    """Facts about the ends that do not make ``spec`` infeasible but may explain a failed solve (a failed
    Solution's message adds them after the hints; no warning before the solve): a start or goal at rest
    where gravity needs more torque than a bound allows, g_i(q) > tau_max_i (RNEA at v = a = 0, with a
    tolerance scaled to the gravity torques: an equilibrium is no note). At such a state the acceleration
    M^-1 (tau - g) cannot be zero, so the plan passes through it for an instant and the robot does not stay."""
    if spec.floating_base:  # (the base is held by its contacts: contact_hints)
        return []
    out, b, model, names = [], spec.bounds, spec.reduced_model, spec.v_names
    zero = np.zeros(spec.nv)
    ends = [(spec.q0, spec.v0, "start")]
    if spec.goal is not None:
        ends.append((spec.goal.q, spec.goal.v, "goal"))
    for q, v, what in ends:
        if q is None or v is None or np.any(v):
            continue
        g = rnea(model, q, zero, zero)
        tol = 1e-9 * max(1.0, float(np.max(np.abs(g))))  # round-off of an equilibrium is not a torque
        out.extend(f"the passive joint {names[i]} cannot hold the {what} at rest (gravity needs |tau| = "
                   f"{abs(g[i]):.6g} there)" if not spec.actuated[i] else
                   f"holding the {what} at rest needs |tau| = {abs(g[i]):.6g} > {b.tau_max[i]:.6g} at {names[i]} "
                   f"(the plan can be at rest there only for an instant)"
                   for i in np.flatnonzero(np.abs(g) > b.tau_max + tol))
    return out


def before_solve(spec) -> list[str]:
    """The warnings a solve of ``spec`` gives before IPOPT starts (Problem.solve and a study's worker issue
    them as UserWarnings): the hints (spec.hints: probably infeasible), and a floating base without contacts
    under gravity (nothing holds it: it can only fall)."""
    out = ["this problem is probably infeasible: " + "; ".join(spec.hints)] if spec.hints else []
    if spec.floating_base and not spec.contacts and np.any(spec.reduced_model.gravity):
        out.append("the floating base has no contacts: nothing but its own joints acts on it, so under gravity it "
                   "can only fall (define where it touches the ground with prob.contact(frame, phases))")
    return out


def beyond_reach(model: Model, frame: str, position: np.ndarray, bounds: Bounds) -> str | None:
    """Why ``frame`` cannot reach ``position`` [m] (world), or None: the chain above the frame moves
    it at most R = sum of the distances between consecutive joint origins (the kinematic tree's
    offsets), the frame's offset and the prismatic joints' travel, around the origin of the chain's
    first joint, which does not move."""
    body = model.frame_body(frame)
    if body < 0:
        return None
    parents, transforms = model.body_parents, model.body_tree_transforms
    types, idx_v = model.body_joint_types, model.body_idx_v
    reach = float(np.linalg.norm(model.frame_transform(frame)[1]))
    chain = []
    while body >= 0:
        chain.append(body)
        body = parents[body]
    first = chain[-1]
    for b in chain:
        if b != first:
            reach += float(np.linalg.norm(transforms[b][1]))
        if types[b] == "prismatic":  # (a mimic joint travels multiplier x its joint's travel + offset)
            c, k = model.coordinate_map, idx_v[b]
            scale, offset = (1.0, 0.0) if c is None else (c["multiplier_v"][k], c["offset_q"][model.body_idx_q[b]])
            k = k if c is None else c["source_v"][k]
            reach += abs(scale) * float(max(abs(bounds.q_min[k]), abs(bounds.q_max[k]))) + abs(offset)
    if not np.isfinite(reach):
        return None
    # the first joint's origin in the world: its parent is fixed (the root), so at any q it is where
    # the tree places it (parent frame = world for the root's children)
    E, r = transforms[first]
    origin = np.asarray(r, dtype=float)
    distance = float(np.linalg.norm(np.asarray(position) - origin))
    if distance <= reach * (1 + 1e-9) + 1e-12:
        return None
    return (f"the target {np.round(position, 4).tolist()} m is {distance:.4g} m from the first joint "
            f"({model.body_joint_names[first]}) but {frame} reaches at most {reach:.4g} m from it "
            f"(missed by at least {distance - reach:.3g} m)")
