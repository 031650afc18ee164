"""A Problem in words: :func:`describe` (the text of Problem.describe()), :func:`short` (its repr) and
:func:`html` (Jupyter's view). It reads the Problem's attributes and formats them; it must not check,
change or solve anything.
"""
from __future__ import annotations

import html as _html

import numpy as np

from .contacts import rotation_angle


def _values(x, names=None, digits: int = 4) -> str:
    """A vector as text: [1.2, 0.5] (with names: shoulder=1.2, elbow=0.5 when short)."""
    x = np.round(np.asarray(x, dtype=float), digits) + 0.0  # (+ 0.0: no -0)
    if names is not None and len(x) <= 8:
        return ", ".join(f"{n}={v:g}" for n, v in zip(names, x))
    return "[" + ", ".join(f"{v:g}" for v in x) + "]"


def _target(target) -> str:
    parts = [f"frame {target.frame}"]
    if target.position is not None:
        parts.append(f"at {_values(target.position)} m")
    if target.rotation is not None:
        angle = rotation_angle(target.rotation)
        parts.append("upright (identity rotation)" if angle < 1e-12 else
                     f"rotated {angle:.4g} rad from the world axes")
    return " ".join(parts)


def _goal(prob) -> str:
    g = prob.goal_spec
    parts = []
    if g.q is not None:
        parts.append(f"q = {_values(g.q, prob.q_names)}")
    if g.target is not None:
        parts.append(_target(g.target))
    if g.v is None:
        parts.append("final velocity free")
    elif not np.any(g.v):
        parts.append("at rest")
    else:
        parts.append(f"v = {_values(g.v, prob.v_names)}")
    return "; ".join(parts)


def describe(prob) -> str:
    """The problem in a few lines: sizes, horizon, start, goal, waypoints, costs, path constraints, contacts
    (and how they are held), solver options."""
    horizon = f"T in [{prob.t_min:g}, {prob.t_max:g}] s (free)" if prob.free_time else f"T = {prob.t_max:g} s"
    base = "floating base + " if prob.floating_base else ""
    c = prob.collocation
    lines = [f"Problem: {base}{len(prob.joint_names)} joints ({', '.join(prob.joint_names)}), N = {c.N}, "
             f"{horizon}, {c.method}, {c.form} form"]
    if prob.locked_joints:
        lines.append(f"  locked: {prob.locked_joints}")
    if prob.q0 is not None:
        rest = "at rest" if not np.any(prob.v0) else f"v = {_values(prob.v0, prob.v_names)}"
        lines.append(f"  start: q = {_values(prob.q0, prob.q_names)}; {rest}")
    lines.append(f"  goal: {_goal(prob) if prob.goal_spec is not None else '(none)'}")
    for wp in prob.waypoints:
        what = [f"q = {_values(wp.q, prob.q_names)}"] if wp.q is not None else []
        what += [_target(wp.target)] if wp.target is not None else []
        lines.append(f"  waypoint at {wp.fraction:g} T: {'; '.join(what)}")
    costs = [f"{w:g} * {t}" for t, w in prob.cost_weights.items() if w] + \
            [f"{cc.weight:g} * {cc.name}" for cc in prob.custom_costs]
    lines.append(f"  cost: {' + '.join(costs) or '(none)'}")
    if prob.path_constraints:
        lines.append(f"  path constraints: {[pc.name for pc in prob.path_constraints]}")
    for ct in prob.contacts:
        phases = ", ".join(f"[{t0:g}, {t1:g}]" for t0, t1 in ct.phases)
        lines.append(f"  contact {ct.frame} ({ct.kind}, mu = {ct.friction:g}, normal {_values(ct.normal, digits=6)}, "
                     f"height {ct.height:g} m): phases {phases} s")
    if prob.contacts:  # (the default of solve(); a contact_constraints= given to solve() overrides it)
        scheme = prob.solver_options.get("contact_constraints", "knots")
        lines.append(f"  {c.discretization(scheme).contact_scheme()} (contact_constraints={scheme!r})")
    if prob.solver_options:
        lines.append(f"  solver options: {prob.solver_options}")
    return "\n".join(lines)


def short(prob) -> str:
    """One line: Problem(sizes, N, T, method, goal)."""
    horizon = f"T=({prob.t_min:g}, {prob.t_max:g})" if prob.free_time else f"T={prob.t_max:g}"
    goal = _goal(prob) if prob.goal_spec is not None else "no goal"
    return (f"Problem({prob.reduced_model.nv} dof{' (floating base)' if prob.floating_base else ''}, "
            f"N={prob.collocation.N}, {horizon}, {prob.collocation.method!r}, goal: {goal}"
            + (f", {len(prob.contacts)} contacts" if prob.contacts else "") + ")")


def html(prob) -> str:
    """Jupyter's view: the description as preformatted text."""
    return f"<pre>{_html.escape(describe(prob))}</pre>"
