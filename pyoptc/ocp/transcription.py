"""From a Problem to an NLP by direct collocation, solved with IPOPT through CasADi.

Decision variables are laid out knot by knot and midpoint by midpoint in time order, and
every block is found by name through :class:`IndexMap` (``w_index["q"][k]`` are the indices of
q at knot k in the decision vector), never by stride arithmetic:

per knot k = 0..N:         q, v, [a], tau, [f_c]    (names "q", "v", "a", "tau", "force_<c>")
per midpoint k = 0..N-1:   q, v, [a], tau, [f_c]    ("q_mid", ..., Hermite-Simpson only)
                           then [gamma_c]           ("slack_<c>": the contacts' velocity slacks, see
                                                     _contact_pieces; zero outside knot-held phases)
and the final time T       ("T"; fixed through equal bounds when the horizon is fixed).

[a] only in the inverse form, where tau = RNEA(q, v, a) is a constraint at every collocation
point; in the forward form a = ABA(q, v, tau) is a function of the point's variables, which the
defects of an interval take at its points (a :class:`pyoptc.ocp.nlp.Composite`, see
_dynamics_function), as do the bounds between the points, the contacts' accelerations and the
acceleration cost. [f_c]: the force (3,) or wrench (6,) of contact c in the world frame, at every
point; outside the contact's phases it is fixed to zero through equal bounds (IPOPT removes fixed
variables from the problem: fixed_variable_treatment = make_parameter), so it is a decision only
during its phases. A floating base integrates its orientation by a Lie-group step
(:mod:`pyoptc.ocp.base`).

The NLP is a :class:`pyoptc.ocp.nlp.BlockNLP`: each kind of constraint (dynamics at the
points, defects of the intervals, boundary conditions, path constraints) and each cost term is
one small SX function mapped over its instances with ``casadi.Function.map``; its derivatives
are built once per kind. Numbers that change between solves (start, goal targets, bounds,
horizon, cost weights, target rotations) enter through the bounds and the parameter vector,
so one NLP (and its compiled code) serves them all.
"""
from __future__ import annotations

import os
import time
import warnings
from pathlib import Path

import casadi as cs
import numpy as np

from . import base as fb
from . import collocation as col
from .compiled import compiled_blocks, default_cache_dir
from .dynamics import RobotDynamics
from .guess import initial_guess
from .ipopt import check_options, create_solver, normalized
from .nlp import BlockNLP, Composite
from .solution import STATUS_MESSAGES, Solution
from .spec import CONTACT_CONSTRAINTS  # noqa: F401  (the option's values, defined with the value types)
from .spec import FRICTION_PYRAMID_SIDES, INVERSE, Collocation, FrameTarget, check_contact_constraints

# IPOPT from a converged solution of the same grid: start the barrier small and leave the point
# (and the slacks) where they are, rather than pushing them 1e-2 into the interior (the initialization
# of Waechter & Biegler 2006, the IPOPT paper, is for a cold start).
WARM_START_OPTIONS = {"mu_init": 1e-7, "bound_push": 1e-10, "bound_frac": 1e-10,
                      "slack_bound_push": 1e-10, "slack_bound_frac": 1e-10}

#: IPOPT options used unless overridden by ``ipopt_options``.
DEFAULT_IPOPT_OPTIONS = {
    "tol": 1e-8,
    "constr_viol_tol": 1e-8,  # dynamics, defects and boundary conditions hold to this (unscaled)
    "acceptable_constr_viol_tol": 1e-6,  # IPOPT's default 1e-2 would accept visibly infeasible motions
    "max_iter": 1000,
}

HESSIANS = ("exact", "limited-memory")

#: With hessian="limited-memory": IPOPT's L-BFGS approximation converges slowly to tight tolerances
#: (its iterates approach the optimum linearly), so the optimality tolerance is the one a
#: quasi-Newton method reaches in a few hundred iterations; feasibility stays as tight as with the
#: exact Hessian (constr_viol_tol), so the motion is as dynamically consistent.
LIMITED_MEMORY_OPTIONS = {"hessian_approximation": "limited-memory", "tol": 1e-6, "acceptable_tol": 1e-4,
                          "acceptable_iter": 10, "limited_memory_max_history": 20}


class IndexMap:
    """Positions of named blocks in a vector laid out block by block.

    ``self[name]`` is an int array (number of blocks named ``name``, block size): row j holds
    the positions of the j-th such block (knot j, midpoint j, interval j, ...)."""

    def __init__(self):
        self.size = 0
        self._index: dict[str, list[np.ndarray]] = {}

    def add(self, name: str, size: int) -> np.ndarray:
        """Reserve the next ``size`` entries as a block named ``name``; returns their positions."""
        index = np.arange(self.size, self.size + size)
        self._index.setdefault(name, []).append(index)
        self.size += size
        return index

    def assign(self, name: str, positions: np.ndarray) -> None:
        """Name blocks that were placed elsewhere (positions: (blocks, size))."""
        self._index[name] = list(np.atleast_2d(positions))

    def __getitem__(self, name: str) -> np.ndarray:
        return np.array(self._index[name])

    def __contains__(self, name: str) -> bool:
        return name in self._index

    def names(self) -> list[str]:
        return list(self._index)


def _function(name: str, z, out, p=None, c=None) -> cs.Function:
    """Piece function (z, p, c) -> out on SX symbols (p, c empty if not given)."""
    p = cs.SX.sym("p", 0) if p is None else p
    c = cs.SX.sym("c", 0) if c is None else c
    return cs.Function(name, [z, p, c], [cs.vec(out)], ["z", "p", "c"], ["out"])


def frame_errors(dynamics: RobotDynamics, target: FrameTarget, q, R_target):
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


def friction_pyramid(normal, mu: float, sides: int = FRICTION_PYRAMID_SIDES) -> np.ndarray:
    """(sides, 3) P with P f >= 0 the pyramid inscribed in the cone |f_t| <= mu n . f: row k is
    mu cos(pi / sides) n - d_k, d_k = cos(2 pi k / sides) t_1 + sin(2 pi k / sides) t_2 for an orthonormal
    tangent pair (t_1, t_2) of the unit normal n (see pyoptc.ocp.spec.FRICTION_PYRAMID_SIDES)."""
    n = np.asarray(normal, dtype=float)
    e = np.eye(3)[int(np.argmin(np.abs(n)))]  # the axis least aligned with n
    t1 = np.cross(n, e)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(n, t1)
    angles = 2 * np.pi * np.arange(sides) / sides
    d = np.cos(angles)[:, None] * t1 + np.sin(angles)[:, None] * t2
    return mu * np.cos(np.pi / sides) * n[None, :] - d


class Transcription:
    """The collocation NLP of one problem structure; solve it as often as needed with :meth:`solve`.

    problem: the :class:`pyoptc.ocp.Problem` (read, never kept: only its structure and sizes are
    used here; its numbers are read again by every :meth:`solve`).
    collocation: a :class:`pyoptc.ocp.spec.Collocation` (method, N, form; validated there).
    dynamics: the CasADi functions to build on (RobotDynamics; pyoptc.symbolic's by default).
    hessian: "exact" (CasADi AD, per piece) or "limited-memory" (IPOPT's quasi-Newton L-BFGS).
    expand: expand the assembled NLP functions into SX (inlines the mapped calls).
    use_map: one Function.map call per piece kind (True) or one call per instance (False).
    compile: map compiled C code in the derivative functions: each kind of piece (the dynamics at a
        point, one interval's defects, a cost term, a frame target, ...) with its Jacobian and
        Hessian is generated by CasADi and compiled with the system compiler ($CC, cc or gcc; -O1)
        once, cached on disk in ``cache_dir`` (default $PYOPTC_CACHE or ~/.cache/pyoptc/ocp) under a
        hash of the piece function (see pyoptc.ocp.compiled), so later runs and later problems on
        the same robot — any N, horizon, start, goal or weights — load it without differentiating
        or compiling. In the forward form the defects (and the "between" rows) of an interval are
        compiled without the forward dynamics they take at the interval's points, and ABA at one
        point is a block of its own, evaluated once per collocation point for both, the derivatives
        combined by the chain rule; uncompiled the same, with the blocks' SX derivatives.
        ``expand`` does not apply (the blocks are compiled SX code already).
    map_parallelization: "serial" (default), "thread" or "openmp" for the mapped calls.
    enforce_between: k >= 0 — also bound the method's interpolation (the polynomials
        :meth:`Solution.sample` evaluates) between the collocation points: the q, v and tau bounds hold
        everywhere on every interval (bounded Bernstein control points of k + 1 pieces per interval,
        see _between_pieces) and the path constraints at k points s = j / (k + 1) inside each
        (default 0: bounds and path constraints at the collocation points only).
    contact_constraints: "knots" (default) — with Hermite-Simpson a contact phase from a knot to a
        later knot is held at its knots (position, velocity, acceleration) with a velocity slack per
        interval (DIRCON), or "points" — held by its position at every collocation point and its
        acceleration at its first (what trapezoidal and phases that begin or end at a midpoint always
        use); see _contact_pieces for why.

    Attributes: ``w_index`` and ``g_index`` (IndexMap of the decision vector and of the
    constraint rows), ``cost_names``, ``build_time`` [s] (NLP graphs and derivatives),
    ``compile_time`` [s] (generating and compiling C for the blocks the cache lacked; 0.0 when none).
    """

    def __init__(self, problem, collocation: Collocation, dynamics: RobotDynamics, *,
                 hessian: str = "exact", expand: bool = False, use_map: bool = True, compile: bool = False,
                 cache_dir: str | os.PathLike | None = None, map_parallelization: str = "serial",
                 enforce_between: int = 0, contact_constraints: str = "knots"):
        started = time.perf_counter()
        if hessian not in HESSIANS:
            raise ValueError(f"hessian must be one of {HESSIANS}, got {hessian!r}")
        if dynamics.nq != problem.nq:
            raise ValueError(f"dynamics have nq = {dynamics.nq}, the problem has {problem.nq} joints")
        self.collocation, self.dynamics = collocation, dynamics
        self.method, self.form, self.N = collocation.method, collocation.form, collocation.N
        self.midpoints = collocation.midpoints
        self.hessian, self.expand, self.use_map, self.compile = hessian, bool(expand), bool(use_map), bool(compile)
        self.cache_dir = Path(cache_dir) if cache_dir else default_cache_dir()
        self.map_parallelization = map_parallelization
        if isinstance(enforce_between, bool) or not isinstance(enforce_between, (int, np.integer)) \
                or enforce_between < 0:
            raise ValueError(f"enforce_between must be an integer >= 0 (points per interval), got {enforce_between!r}")
        self.enforce_between = int(enforce_between)
        self.contact_constraints = check_contact_constraints(contact_constraints)
        self.nq, self.nv = problem.nq, problem.nv
        self.layout = fb.Layout(self.nq, self.nv, problem.floating_base)
        self.contacts = list(problem.contacts)
        if self.contacts and problem.free_time:
            raise ValueError("contacts need a fixed horizon T (their phases are given in seconds)")
        if self.layout.floating and self.enforce_between:
            raise ValueError("enforce_between is not available with a floating base (its interpolation is on SO(3))")
        self.sizes = {"q": self.nq, "v": self.nv, "a": self.nv, "tau": self.nv,
                      **{f"force_{c}": contact.size for c, contact in enumerate(self.contacts)}}
        self.structure = problem.structure()
        self.goal = problem.goal_spec
        self.waypoints = list(problem.waypoints)
        self.path_constraints = list(problem.path_constraints)
        self._solvers: dict = {}
        self._layout()
        self._build(problem)
        self.build_time = time.perf_counter() - started
        self.compile_time = 0.0
        self._unreported_build = self.build_time  # goes into the next Solution's build_time

    # ================================================================ decision variables

    @property
    def point_names(self) -> tuple[str, ...]:
        """Variables of one collocation point, in order: q, v, [a], tau, force_0, .., force_<c-1>."""
        forces = tuple(f"force_{c}" for c in range(len(self.contacts)))
        return (("q", "v", "a", "tau") if self.form == INVERSE else ("q", "v", "tau")) + forces

    def _layout(self) -> None:
        w = IndexMap()
        for k in range(self.N + 1):
            for name in self.point_names:
                w.add(name, self.sizes[name])
            if self.midpoints and k < self.N:
                for name in self.point_names:
                    w.add(name + "_mid", self.sizes[name])
                for c in self.slack_contacts:
                    w.add(f"slack_{c}", self.contacts[c].size)
        w.add("T", 1)
        self.w_index = w

    def knot_held(self, phase_points) -> bool:
        """Whether a contact phase (its collocation points, see :meth:`contact_points`) is held at the knots
        with a velocity slack per interval (contact_constraints="knots", Hermite-Simpson, the phase from a
        knot to a later knot) rather than at every point (see _contact_pieces)."""
        return (self.midpoints and self.contact_constraints == "knots" and len(phase_points) >= 3
                and not phase_points[0][0] and not phase_points[-1][0])

    def held_intervals(self, phase_points) -> list[int]:
        """The intervals k (knots k and k + 1 both in it) of a knot-held phase; [] for another phase."""
        if not self.knot_held(phase_points):
            return []
        return list(range(phase_points[0][1], phase_points[-1][1]))

    @property
    def slack_contacts(self) -> list[int]:
        """The contacts with a velocity slack "slack_<c>" (size 3 or 6) per interval: all of them with
        Hermite-Simpson and contact_constraints="knots" (none otherwise), so that the defects are the same
        function for every N and T; fixed to zero outside the intervals of knot-held phases."""
        return list(range(len(self.contacts))) if self.midpoints and self.contact_constraints == "knots" else []

    def point(self, k: int, mid: bool = False) -> np.ndarray:
        """Decision-vector positions of the variables of knot k (or midpoint k), point_names order."""
        suffix = "_mid" if mid else ""
        return np.concatenate([self.w_index[name + suffix][k] for name in self.point_names])

    def _points(self, mid: bool) -> np.ndarray:
        """(points, point size) positions of all knots (or all midpoints)."""
        return np.array([self.point(k, mid) for k in range(self.N if mid else self.N + 1)])

    def _point_parts(self, name: str):
        """SX symbol z of one point's variables and {variable name: its part of z}."""
        offsets = np.cumsum([0] + [self.sizes[n] for n in self.point_names]).tolist()
        z = cs.SX.sym(name, offsets[-1])
        return z, dict(zip(self.point_names, cs.vertsplit(z, offsets)))

    def _point_symbols(self, name: str, acceleration_input: bool = False):
        """SX symbol z of one point's variables and its (q, v, a, tau); forward form: a = ABA(q, v, tau, fext),
        or with ``acceleration_input`` a symbol a (nv,) standing for it (see _dynamics_function)."""
        z, parts = self._point_parts(name)
        if self.form == INVERSE:
            a = parts["a"]
        elif acceleration_input:
            a = cs.SX.sym("a_" + name, self.nv)
        else:
            forward = self.dynamics.with_forces([c.frame for c in self.contacts])[1]
            a = forward(parts["q"], parts["v"], parts["tau"], *self._frame_wrenches(parts))
        return z, (parts["q"], parts["v"], a, parts["tau"])

    def _forward_dynamics(self) -> cs.Function:
        """Forward form: the piece function z (point,) -> a = ABA(q, v, tau, fext) (nv,) of one point (built once)."""
        if not hasattr(self, "_forward_function"):
            z, (_, _, a, _) = self._point_symbols("z")
            self._forward_function = _function("forward_dynamics", z, a)
        return self._forward_function

    def _dynamics_function(self, name: str, points, out, tail=(), p=None, c=None):
        """The piece function (z = [z_1; ..; z_n; tail], p, c) -> out of the accelerations at some points
        (an interval's, or one), from the points' (z_j, a_j) of _point_symbols(..., acceleration_input=True).
        Inverse form, or out free of the a_j: plain SX (a is in z). Forward form: a Composite
        out(z, a_1, .., a_n) of a_j = ABA(z_j) (pyoptc.ocp.nlp), whose derivatives are those of out and of
        ABA at one point, the unit every such piece shares (evaluated once per collocation point)."""
        z, accelerations = cs.vertcat(*[zj for zj, _ in points], *tail), [a for _, a in points]
        if self.form == INVERSE or not cs.depends_on(out, cs.vertcat(*accelerations)):
            return _function(name, z, out, p, c)
        outer = _function(name, cs.vertcat(z, *accelerations), out, p, c)
        size = points[0][0].numel()
        return Composite(outer, self._forward_dynamics(), np.arange(len(points) * size).reshape(len(points), size))

    def _frame_wrenches(self, parts) -> list:
        """Each contact's wrench in its frame's axes (6,) from its world force: [R^T f; R^T torque]."""
        out = []
        for c, contact in enumerate(self.contacts):
            f = parts[f"force_{c}"]
            Rt = self.dynamics.frame_rotation(contact.frame)(parts["q"]).T
            torque = f[3:6] if contact.size == 6 else cs.SX.zeros(3)
            out.append(cs.vertcat(cs.mtimes(Rt, f[0:3]), cs.mtimes(Rt, torque)))
        return out

    # ================================================================ NLP

    def _build(self, problem) -> None:
        """Collect the pieces (constraints and cost terms), then assemble the BlockNLP."""
        self._pieces: list[tuple] = []  # (kind, name, function, x_index, parameter names, constants, row blocks)
        self._parameters = IndexMap()
        self.cost_names: list[str] = []
        knots = self._points(mid=False)
        mids = self._points(mid=True) if self.midpoints else None
        self._dynamics_pieces(knots, mids)
        self._defect_pieces(knots, mids)
        self._path_pieces(knots, mids)
        self._between_pieces(knots, mids)
        self._contact_pieces(problem, knots, mids)
        self._boundary_pieces()
        self._cost_pieces(problem, knots, mids)

        for name in self.cost_names:  # weights are parameters, so changing them needs no rebuild
            self._parameters.add("weight_" + name, 1)
        block, g = BlockNLP(self.w_index.size, self._parameters.size), IndexMap()
        for kind, name, function, x_index, p_names, constants, row_blocks in self._pieces:
            p_index = np.concatenate([self._parameters[nm][0] for nm in p_names]) if p_names else None
            if kind == "objective":
                block.add_objective(name, function, x_index, p_index, constants)
                continue
            rows = block.add_constraint(name, function, x_index, p_index, constants)
            for block_name, part in row_blocks or [(name, slice(None))]:
                g.assign(block_name, rows[:, part])
        self.block, self.g_index, self.p_index = block, g, self._parameters
        self.nlp = block.functions(self.use_map, self.map_parallelization, derivatives=False)["nlp"]
        self._derivatives: dict | None = None  # built on first need (not at all for a cached compiled NLP)

    def _constraint(self, name, function, x_index, p_names=(), constants=None, row_blocks=None) -> None:
        self._pieces.append(("constraint", name, function, x_index, list(p_names), constants, row_blocks))

    def _objective(self, name, function, x_index, p_names=(), constants=None) -> None:
        self._pieces.append(("objective", name, function, x_index, list(p_names), constants, None))
        self.cost_names.append(name)

    def _T_column(self, rows: int) -> np.ndarray:
        """(rows, 1) positions of T, to append to per-instance x_index arrays."""
        return np.full((rows, 1), self.w_index["T"][0, 0])

    def _dynamics_pieces(self, knots, mids) -> None:
        """Inverse form: RNEA(q, v, a) - tau = 0 at every point (the forward form has ABA inside the defects)."""
        if self.form != INVERSE:
            return
        z, parts = self._point_parts("z")
        inverse = self.dynamics.with_forces([c.frame for c in self.contacts])[0]
        residual = _function("rnea_residual", z, inverse(parts["q"], parts["v"], parts["a"],
                                                         *self._frame_wrenches(parts)) - parts["tau"])
        self._constraint("rnea", residual, knots)
        if self.midpoints:
            self._constraint("rnea_mid", residual, mids)

    def _defect_pieces(self, knots, mids) -> None:
        """Collocation defects, one instance per interval, h = T / N (N a constant of the instances, so
        the function, and its compiled code, is the same for every N)."""
        N, nq, nv, L = self.N, self.nq, self.nv, self.layout
        zk, (qk, vk, ak, _) = self._point_symbols("z_k", acceleration_input=True)
        zk1, (qk1, vk1, ak1, _) = self._point_symbols("z_k1", acceleration_input=True)
        T, intervals = cs.SX.sym("T"), cs.SX.sym("N")
        h = T / intervals
        E = L.euclidean.tolist()  # q integrated as ordinary states, with rates f (= v for a fixed base)
        fk, fk1 = L.euclidean_rate(qk, vk), L.euclidean_rate(qk1, vk1)
        if self.midpoints:
            zm, (qm, vm, am, _) = self._point_symbols("z_m", acceleration_input=True)
            # the configuration's rate at the midpoint, with the knot-held contacts' velocity slacks: v_m + sum_c
            # J_c(q_m)^T gamma_c (J_c the contact's Jacobian, 3 or 6 rows), in the Simpson quadrature of q only
            # (DIRCON's "q_dot_c = ... + J^T gamma", Posa, Kuindersma & Tedrake, ICRA 2016; see _contact_pieces)
            slacks = [cs.SX.sym(f"gamma_{c}", self.contacts[c].size) for c in self.slack_contacts]
            vm_rate = vm + self._velocity_slack(qm, slacks)
            fm = L.euclidean_rate(qm, vm_rate)
            rot_mid, rot = fb.rotation_defects(L, self.method, qk, vk, ak, qm, vm, qk1, vk1, ak1, h,
                                               vm_rate - vm if slacks else None) if L.floating else (None, None)
            out = cs.vertcat(L.assemble(col.hermite_midpoint_defect(qk[E], fk, qm[E], qk1[E], fk1, h), rot_mid),
                             col.hermite_midpoint_defect(vk, ak, vm, vk1, ak1, h),
                             L.assemble(col.simpson_defect(qk[E], fk, fm, qk1[E], fk1, h), rot),
                             col.simpson_defect(vk, ak, am, vk1, ak1, h))
            defects = self._dynamics_function("hermite_simpson_defects", [(zk, ak), (zm, am), (zk1, ak1)], out,
                                              (*slacks, T), c=intervals)
            x_index = np.hstack([knots[:-1], mids, knots[1:]] + [self.w_index[f"slack_{c}"] for c in self.slack_contacts]
                                + [self._T_column(N)])
            names = ["defect_q_mid", "defect_v_mid", "defect_q", "defect_v"]
            sizes = [nq, nv, nq, nv]
        else:
            rot = fb.rotation_defects(L, self.method, qk, vk, ak, None, None, qk1, vk1, ak1, h)[1] \
                if L.floating else None
            out = cs.vertcat(L.assemble(col.trapezoidal_defect(qk[E], fk, qk1[E], fk1, h), rot),
                             col.trapezoidal_defect(vk, ak, vk1, ak1, h))
            defects = self._dynamics_function("trapezoidal_defects", [(zk, ak), (zk1, ak1)], out, (T,), c=intervals)
            x_index = np.hstack([knots[:-1], knots[1:], self._T_column(N)])
            names, sizes = ["defect_q", "defect_v"], [nq, nv]
        starts = np.cumsum([0] + sizes)
        self._constraint("defects", defects, x_index, constants=np.full((N, 1), float(N)),
                         row_blocks=[(name, slice(starts[i], starts[i + 1])) for i, name in enumerate(names)])

    def _velocity_slack(self, q, slacks):
        """sum_c J_c(q)^T gamma_c (nv,) over the contacts with slacks (:attr:`slack_contacts`), J_c the contact
        frame's Jacobian rows of the contact (3 or 6, world axes), gamma_c its slack (3 or 6,)."""
        out = cs.SX.zeros(self.nv)
        for c, gamma in zip(self.slack_contacts, slacks):
            J = self.dynamics.frame_jacobian(self.contacts[c].frame)(q)[0:self.contacts[c].size, :]
            out = out + cs.mtimes(J.T, gamma)
        return out

    def _path_pieces(self, knots, mids) -> None:
        """User path constraints at every collocation point (bounds set per solve)."""
        z, (q, v, _, tau) = self._point_symbols("z")
        for c in self.path_constraints:
            function = _function(f"path_{c.name}", z, c.function(q, v, tau))
            self._constraint(f"path_{c.name}", function, knots)
            if self.midpoints:
                self._constraint(f"path_{c.name}_mid", function, mids)

    def point_times(self, T: float) -> list[tuple[float, bool, int]]:
        """All collocation points in time order: (t [s], is a midpoint, index among knots or midpoints)."""
        h = T / self.N
        out = [(k * h, False, k) for k in range(self.N + 1)]
        if self.midpoints:
            out += [((k + 0.5) * h, True, k) for k in range(self.N)]
        return sorted(out)

    def contact_points(self, T: float) -> list[list[list[tuple[bool, int]]]]:
        """For each contact, its phases, each the list of its collocation points (is a midpoint, index)
        in time order (the phase's ends included, within 1e-9 T)."""
        out = []
        for contact in self.contacts:
            phases = []
            for t0, t1 in contact.phases:
                tol = 1e-9 * T
                points = [(mid, k) for t, mid, k in self.point_times(T) if t0 - tol <= t <= t1 + tol]
                if not points:
                    raise ValueError(f"contact {contact.frame}: phase ({t0:g}, {t1:g}) s holds no collocation point "
                                     f"with N = {self.N} (points every {T / self.N / (2 if self.midpoints else 1):g} s): "
                                     "lengthen it or raise N")
                phases.append(points)
            out.append(phases)
        return out

    def _contact_pieces(self, problem, knots, mids) -> None:
        """Contacts (bounds set per solve in ``arguments``), for contact c with normal n and height d and
        p, J the frame's position and Jacobian (linear rows; and angular ones for a surface contact).

        A phase is held in one of two ways. With Hermite-Simpson and contact_constraints="knots" (the
        default), a phase from a knot to a later knot is held at its KNOTS (:meth:`knot_held`), as DIRCON
        does (Posa, Kuindersma & Tedrake, "Optimization and stabilization of trajectories for constrained
        dynamical systems", ICRA 2016): position, velocity and acceleration at every knot, the midpoint
        force free, and a velocity slack gamma_c per interval (3 or 6,) in the Simpson quadrature of q,
        whose rate at the midpoint is v_m + J(q_m)^T gamma_c (see _defect_pieces; gamma -> 0 as N grows).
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
            last knot whose position the goal's rows already give: :meth:`_position_held`);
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
        if not self.contacts:
            return
        T = problem.t_max
        z, (q, v, a, _) = self._point_symbols("z", acceleration_input=True)
        z0, (q0, _, _, _) = self._point_symbols("z0")
        parts = dict(zip(self.point_names, cs.vertsplit(z, np.cumsum([0] + [self.sizes[nm] for nm in
                                                                           self.point_names]).tolist())))
        points = {False: knots, True: mids}
        at = lambda pts: np.array([points[mid][k] for mid, k in pts])  # noqa: E731
        q_rate = self.layout.configuration_rate(q, v)
        for c, (contact, phases) in enumerate(zip(self.contacts, self.contact_points(T))):
            n = cs.DM(list(contact.normal))
            f = parts[f"force_{c}"][0:3]
            cone = cs.mtimes(cs.DM(friction_pyramid(contact.normal, contact.friction)), f)
            active = [pt for phase in phases for pt in phase]
            self._constraint(f"cone_{c}", _function(f"cone_{c}", z, cone), at(active))
            J = self.dynamics.frame_jacobian(contact.frame)(q)[0:contact.size, :]
            velocity = cs.mtimes(J, v)
            acceleration = cs.mtimes(J, a) + cs.mtimes(cs.jacobian(velocity, q), q_rate)  # J a + dJ/dt v
            position = self.dynamics.frame_position(contact.frame)
            # the points a phase holds: its knots (knot-held phases) or all its points
            chains = [[pt for pt in phase if not pt[0]] if self.knot_held(phase) else phase for phase in phases]
            accelerated = [pt for phase, chain in zip(phases, chains) for pt in (chain if self.knot_held(phase)
                                                                                  else chain[:1])]
            self._constraint(f"contact_{c}", self._dynamics_function(f"contact_{c}", [(z, a)], acceleration),
                             at(accelerated))
            # (not at the last knot when the goal gives v there: J v_N = 0 would repeat it, a dependent row)
            fixed_end = self.goal is not None and self.goal.v is not None
            resting = [pt for phase, chain in zip(phases, chains) if self.knot_held(phase) for pt in chain[1:]
                       if not (fixed_end and pt == (False, self.N))]
            if resting:
                self._constraint(f"rest_{c}", _function(f"rest_{c}", z, velocity), at(resting))
            firsts = [phase[0] for phase in phases if phase[0] != (False, 0)]
            if firsts:
                touchdown = cs.vertcat(cs.dot(n, position(q)), velocity)
                self._constraint(f"touchdown_{c}", _function(f"touchdown_{c}", z, touchdown), at(firsts))
            hold = [position(q) - position(q0)]
            if contact.kind == "surface":
                rotation = self.dynamics.frame_rotation(contact.frame)
                E = cs.mtimes(rotation(q0).T, rotation(q))
                hold.append(0.5 * cs.vertcat(E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]))
            # (each point against the one before it: the same equalities as against the first point, with
            # a banded KKT matrix instead of every point coupled to the first)
            held = [self._position_held(phase, chain) for phase, chain in zip(phases, chains)]
            pairs = [np.concatenate([points[mid][k], points[before[0]][before[1]]])
                     for chain in held for (mid, k), before in zip(chain[1:], chain[:-1])]
            if pairs:
                self._constraint(f"hold_{c}", _function(f"hold_{c}", cs.vertcat(z, z0), cs.vertcat(*hold)),
                                 np.array(pairs))
            inside = set(active)
            outside = [(mid, k) for _, mid, k in self.point_times(T) if (mid, k) not in inside]
            if outside:
                self._constraint(f"clearance_{c}", _function(f"clearance_{c}", z, cs.dot(n, position(q))), at(outside))

    def _position_held(self, phase, chain) -> list:
        """The points of a phase whose position the hold rows tie to the point before: its chain (knots of a
        knot-held phase, all points of another), less the last ones whose position the goal's boundary rows
        already determine through the others, which would make dependent rows (IPOPT then regularizes).

        For a phase that ends at the last knot N, each goal quantity at N the phase's rows imply is one
        condition per contact direction too many:
        - a goal configuration q_N, when the phase begins at t = 0: the start fixes the frame's position
          there, the hold rows carry it to N, and the goal gives it again;
        - a goal velocity v_N, when the phase is held at every point (trapezoidal, "points") and begins
          at a knot: the hold rows of an interval and the q defects carry the frame's velocity from knot to
          knot (trapezoidal J v_k+1 = -J v_k, Hermite-Simpson p(0) = p(1/2) = p(1) gives p'(1) = p'(0)), so J
          v_N is the first point's, 0 (the touchdown or the start), and the goal gives it again. (A knot-held
          phase has its rest row at N dropped instead, see _contact_pieces.)
        Each drops the position row of the chain's last point still held (at least the first point stays):
        the frame there is held by the other rows to the integration error, as a DIRCON midpoint. (The
        start is data in the bounds, so no contact row at t = 0 repeats it: touchdown and rest rows begin
        after it.)"""
        if self.goal is None or len(chain) < 2 or chain[-1] != (False, self.N):
            return chain
        implied = int(self.goal.q is not None and phase[0] == (False, 0))
        implied += int(self.goal.v is not None and not self.knot_held(phase) and not phase[0][0])
        return chain[:max(1, len(chain) - implied)]

    def contact_bounds(self, problem, lbx, ubx, lbg, ubg) -> None:
        """Fix the forces to zero outside the contacts' phases; bound the contact rows (see _contact_pieces)."""
        w, g = self.w_index, self.g_index
        for c, (contact, phases) in enumerate(zip(self.contacts, self.contact_points(problem.t_max))):
            active = {pt for phase in phases for pt in phase}
            for suffix, mid, count in (("", False, self.N + 1), ("_mid", True, self.N if self.midpoints else 0)):
                for k in range(count):
                    if (mid, k) not in active:
                        lbx[w[f"force_{c}{suffix}"][k]] = ubx[w[f"force_{c}{suffix}"][k]] = 0.0
            if c in self.slack_contacts:  # the velocity slacks: free in the intervals of knot-held phases only
                held = {k for phase in phases for k in self.held_intervals(phase)}
                for k in range(self.N):
                    if k not in held:
                        lbx[w[f"slack_{c}"][k]] = ubx[w[f"slack_{c}"][k]] = 0.0
            lbg[g[f"cone_{c}"]], ubg[g[f"cone_{c}"]] = 0.0, np.inf
            if f"touchdown_{c}" in g:
                rows = g[f"touchdown_{c}"]
                lbg[rows[:, 0]] = ubg[rows[:, 0]] = contact.height
            if f"clearance_{c}" in g:
                lbg[g[f"clearance_{c}"]], ubg[g[f"clearance_{c}"]] = contact.height, np.inf

    def _between_pieces(self, knots, mids) -> None:
        """Bounds between the collocation points (k = enforce_between > 0): each interval is cut at
        s_j = j / (k + 1) into k + 1 pieces; the interpolants of q, v and tau on every piece are
        polynomials (degree 2, 2, 1 trapezoidal; 3, 3, 2 Hermite-Simpson) whose Bernstein control
        points — the values at the cuts and the interior points from the slopes there — are bounded
        like the variables, so by the convex-hull property q, v and tau stay within their bounds
        everywhere (a sufficient condition, conservative by O(1/(k+1)^2)). Path constraints, nonlinear
        in (q, v, tau), are imposed at the k cuts. Rows per interval: see between_bounds."""
        k = self.enforce_between
        if k == 0:
            return
        zk, (qk, vk, ak, tk) = self._point_symbols("z_k", acceleration_input=True)
        zk1, (qk1, vk1, ak1, tk1) = self._point_symbols("z_k1", acceleration_input=True)
        T, intervals = cs.SX.sym("T"), cs.SX.sym("N")  # (N a constant: one function for every N)
        h, m = T / intervals, self.method
        if self.midpoints:
            zm, (_, vm, am, tm) = self._point_symbols("z_m", acceleration_input=True)
            points, x_index = [(zk, ak), (zm, am), (zk1, ak1)], np.hstack([knots[:-1], mids, knots[1:],
                                                                          self._T_column(self.N)])
        else:
            vm = am = tm = None
            points, x_index = [(zk, ak), (zk1, ak1)], np.hstack([knots[:-1], knots[1:], self._T_column(self.N)])
        d_state, d_input = col.degree(m)

        def at(s):  # (q, dq/ds, v, dv/ds, tau, dtau/ds) of the interpolation at s
            return (col.state_at(m, s, qk, vk, vm, qk1, vk1, h), h * col.state_rate_at(m, s, qk, vk, vm, qk1, vk1, h),
                    col.state_at(m, s, vk, ak, am, vk1, ak1, h), h * col.state_rate_at(m, s, vk, ak, am, vk1, ak1, h),
                    col.input_at(m, s, tk, tm, tk1), col.input_rate_at(m, s, tk, tm, tk1))

        cuts = [j / (k + 1) for j in range(k + 2)]
        ends = [at(s) for s in cuts]
        rows = []
        for j in range(k + 1):  # interior control points of piece j
            (qa, dqa, va, dva, ta, dta), (qb, dqb, vb, dvb, tb, dtb) = ends[j], ends[j + 1]
            ds = cuts[j + 1] - cuts[j]
            rows += [("q", x) for x in col.bernstein_interior(d_state, qa, dqa, qb, dqb, ds)]
            rows += [("v", x) for x in col.bernstein_interior(d_state, va, dva, vb, dvb, ds)]
            rows += [("tau", x) for x in col.bernstein_interior(d_input, ta, dta, tb, dtb, ds)]
        for s, (q, _, v, _, tau, _) in zip(cuts[1:-1], ends[1:-1]):  # the cuts themselves
            if self.midpoints and s == 0.5:  # the midpoint: its variables are bounded already
                continue
            rows += [("q", q), ("v", v), ("tau", tau)]
            rows += [(("path", c.name), c.function(q, v, tau)) for c in self.path_constraints]
        self._between_rows = [kind for kind, _ in rows]
        between = self._dynamics_function("between", points, cs.vertcat(*[x for _, x in rows]), (T,), c=intervals)
        self._constraint("between", between, x_index, constants=np.full((self.N, 1), float(self.N)))

    def between_bounds(self, problem) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper bounds of one interval's "between" rows (see _between_pieces)."""
        b = problem.bounds
        tau_max = np.where(b.tau_max > 0, b.tau_max, np.inf)  # tau fixed to 0 there: its rows are 0 = 0
        lower = {"q": b.q_min, "v": -b.v_max, "tau": -tau_max}
        upper = {"q": b.q_max, "v": b.v_max, "tau": tau_max}
        for c in self.path_constraints:
            lower["path", c.name], upper["path", c.name] = c.lower, c.upper
        return (np.concatenate([lower[kind] for kind in self._between_rows]),
                np.concatenate([upper[kind] for kind in self._between_rows]))

    def _boundary_pieces(self) -> None:
        """Goal (final q, v, frame target) and waypoints; the start is fixed through the bounds."""
        w, N = self.w_index, self.N
        if self.goal is not None:
            x = cs.SX.sym("x", self.nq)
            xv = cs.SX.sym("x", self.nv)
            if self.goal.q is not None:
                self._configuration_piece("goal_q", x, x, w["q"][N][None, :])
            if self.goal.v is not None:
                self._constraint("goal_v", _function("identity_v", xv, xv), w["v"][N][None, :])
            if self.goal.target is not None:
                self._target_pieces("goal", self.goal.target, (x, x, w["q"][N][None, :], None))
        for i, wp in enumerate(self.waypoints):
            z, q, x_index, constants = configuration = self._interpolated_q(wp.fraction)
            c, values = constants or (None, None)
            if wp.q is not None:
                self._configuration_piece(f"waypoint_{i}_q", z, q, x_index, c, values)
            if wp.target is not None:
                self._target_pieces(f"waypoint_{i}", wp.target, configuration)

    def _configuration_piece(self, name: str, z, q, x_index, c=None, constants=None) -> None:
        """q = a given configuration (the value in the bounds). With a floating base the quaternion, whose
        4 entries hold 3 degrees of freedom (4 equalities would be dependent: no constraint
        qualification), is compared by the vector part of quat_target^-1 (x) quat (3,) = 0 instead, the
        target quaternion a parameter ``<name>_quaternion``: zero exactly for the same rotation (either sign)."""
        if not self.layout.floating:
            self._constraint(name, _function(name, z, q, c=c), x_index, constants=constants)
            return
        self._parameters.add(f"{name}_quaternion", 4)
        target = cs.SX.sym("target", 4)
        conjugate = cs.vertcat(-target[0:3], target[3])
        error = fb.quaternion_multiply(conjugate, q[3:7])[0:3]
        self._constraint(name, _function(name, z, cs.vertcat(q[self.layout.euclidean.tolist()], error), target),
                         x_index, [f"{name}_quaternion"])

    def _configuration_bounds(self, name: str, value, lbg, ubg, p) -> None:
        """Bounds (and the target quaternion) of a _configuration_piece."""
        rows = self.g_index[name]
        if not self.layout.floating:
            lbg[rows] = ubg[rows] = value
            return
        lbg[rows] = ubg[rows] = np.concatenate([value[self.layout.euclidean], np.zeros(3)])
        p[self.p_index[f"{name}_quaternion"][0]] = value[3:7]

    def _cost_pieces(self, problem, knots, mids) -> None:
        """Cost terms (each ``weight * term``, the weight a parameter named weight_<term>)."""
        N, n, hs, w = self.N, self.nv, self.midpoints, self.w_index
        weights = problem.cost_weights
        z, (q, v, a, tau) = self._point_symbols("z", acceleration_input=True)
        T, wt, intervals = cs.SX.sym("T"), cs.SX.sym("w"), cs.SX.sym("N")  # (N a constant: one function for every N)
        # running costs: the method's quadrature over all points, one piece per term
        running = [(name, expr) for name, expr in (("effort", cs.dot(tau, tau)), ("acceleration", cs.dot(a, a)))
                   if weights.get(name)]
        running += [(c.name, c.function(q, v, tau)) for c in problem.custom_costs if not c.final]
        parts = dict(zip(self.point_names, cs.vertsplit(z, np.cumsum([0] + [self.sizes[nm] for nm in
                                                                           self.point_names]).tolist())))
        if weights.get("contact_forces"):
            running.append(("contact_forces", sum(cs.dot(parts[f"force_{c}"], parts[f"force_{c}"])
                                                  for c in range(len(self.contacts)))))
        reference = {}
        if weights.get("base_orientation"):
            self._parameters.add("base_reference", 9)
            R_ref = cs.SX.sym("R_ref", 9)
            R = fb.quaternion_rotation(q[3:7])
            running.append(("base_orientation", 3.0 - cs.trace(cs.mtimes(cs.reshape(R_ref, 3, 3).T, R))))
            reference["base_orientation"] = R_ref
        knot_w, mid_w = col.quadrature_weights(self.method, N)
        points = np.vstack([knots, mids]) if hs else knots
        quadrature = (np.concatenate([knot_w, mid_w]) if hs else knot_w)[:, None]
        constants = np.hstack([quadrature, np.full_like(quadrature, N)])  # (weight, N) per point
        x_index = np.hstack([points, self._T_column(len(points))])
        quad = cs.SX.sym("quadrature_weight")
        for name, expr in running:
            p, p_names = (cs.vertcat(wt, reference[name]), ["weight_" + name, "base_reference"]) \
                if name in reference else (wt, ["weight_" + name])
            function = self._dynamics_function(f"{name}_integrand", [(z, a)], wt * quad * T / intervals * expr, (T,),
                                               p, cs.vertcat(quad, intervals))
            self._objective(name, function, x_index, p_names, constants)
        if weights.get("torque_rate"):
            u_k, u_m, u_k1 = cs.SX.sym("tau_k", n), cs.SX.sym("tau_m", n) if hs else None, cs.SX.sym("tau_k1", n)
            value = wt * col.rate_squared_integral(self.method, u_k, u_m, u_k1, T / intervals, cs.dot)
            z_rate = cs.vertcat(u_k, u_m, u_k1, T) if hs else cs.vertcat(u_k, u_k1, T)
            taus = [w["tau"][:-1], w["tau_mid"], w["tau"][1:]] if hs else [w["tau"][:-1], w["tau"][1:]]
            self._objective("torque_rate", _function("torque_rate", z_rate, value, wt, intervals),
                            np.hstack(taus + [self._T_column(N)]), ["weight_torque_rate"], np.full((N, 1), float(N)))
        if weights.get("time"):
            self._objective("time", _function("time", T, wt * T, wt), self._T_column(1), ["weight_time"])
        for c in problem.custom_costs:
            if c.final:
                self._objective(c.name, _function(c.name, z, wt * c.function(q, v, tau), wt), knots[N][None, :],
                                ["weight_" + c.name])

    def _target_pieces(self, prefix: str, target: FrameTarget, configuration) -> None:
        """Constraint pieces of a frame target on ``configuration`` = (z symbol, q(z), x_index (1, nz),
        None or (symbol c, constants (1, nc)))."""
        z, q, x_index, constants = configuration
        c, values = constants or (None, None)
        p_names, R = (), None
        if target.rotation is not None:
            self._parameters.add(f"{prefix}_rotation", 9)
            p_names = (f"{prefix}_rotation",)
            R = cs.SX.sym("R", 9)
        for kind, expr in frame_errors(self.dynamics, target, q, None if R is None else cs.reshape(R, 3, 3)).items():
            rotation = kind != "position"
            self._constraint(f"{prefix}_{kind}", _function(f"{prefix}_{kind}", z, expr, R if rotation else None, c),
                             x_index, p_names if rotation else (), values)

    def _interpolated_q(self, fraction: float):
        """q at time fraction * T on the collocation polynomial: (z symbol, q(z), x_index (1, nz),
        constants (1, 2): s and N, numbers of the instance, so the function is the same for every N).

        A knot (or Hermite-Simpson midpoint) variable when the time falls on one (no constants)."""
        w, n = self.w_index, self.nq
        k, s = self.locate(fraction, self.N)
        node = w["q"][k] if abs(s) < 1e-12 else w["q"][k + 1] if abs(s - 1) < 1e-12 else \
            w["q_mid"][k] if self.midpoints and abs(s - 0.5) < 1e-12 else None
        if node is not None:
            z = cs.SX.sym("q", n)
            return z, z, node[None, :], None
        if self.layout.floating:
            where = "a knot or a midpoint" if self.midpoints else "a knot"
            raise ValueError(f"with a floating base a waypoint must fall on {where} "
                             f"(time fraction {fraction:g} does not with N = {self.N})")
        q0, v0, q1, v1, T = (cs.SX.sym(name, size) for name, size in
                             (("q_k", n), ("v_k", n), ("q_k1", n), ("v_k1", n), ("T", 1)))
        where = cs.SX.sym("s_N", 2)  # (s, N)
        q = col.state_at(self.method, where[0], q0, v0, None, q1, v1, T / where[1])  # (f_m: unused by both methods)
        x_index = np.concatenate([w["q"][k], w["v"][k], w["q"][k + 1], w["v"][k + 1], w["T"][0]])
        return cs.vertcat(q0, v0, q1, v1, T), q, x_index[None, :], (where, np.array([[s, float(self.N)]]))

    @staticmethod
    def locate(fraction: float, N: int) -> tuple[int, float]:
        """(interval k, normalized time s in [0, 1]) of time fraction ``fraction`` on N uniform intervals."""
        x = fraction * N
        k = min(int(np.floor(x)), N - 1)
        return k, x - k

    # ================================================================ numbers of one solve

    def arguments(self, problem, guess=None) -> dict:
        """x0, lbx, ubx, lbg, ubg, p for the solver from the problem's current data."""
        if problem.structure() != self.structure:
            raise ValueError("the problem's structure changed since this NLP was built; use problem.solve()")
        w, g, b = self.w_index, self.g_index, problem.bounds
        lbx, ubx = np.full(w.size, -np.inf), np.full(w.size, np.inf)
        for suffix in ("", "_mid") if self.midpoints else ("",):
            lbx[w["q" + suffix]], ubx[w["q" + suffix]] = b.q_min, b.q_max
            lbx[w["v" + suffix]], ubx[w["v" + suffix]] = -b.v_max, b.v_max
            lbx[w["tau" + suffix]], ubx[w["tau" + suffix]] = -b.tau_max, b.tau_max
        lbx[w["q"][0]] = ubx[w["q"][0]] = problem.q0
        lbx[w["v"][0]] = ubx[w["v"][0]] = problem.v0
        lbx[w["T"]], ubx[w["T"]] = problem.t_min, problem.t_max

        lbg, ubg = np.zeros(self.block.n_g), np.zeros(self.block.n_g)
        for c in self.path_constraints:
            for suffix in ("", "_mid") if self.midpoints else ("",):
                lbg[g[f"path_{c.name}{suffix}"]], ubg[g[f"path_{c.name}{suffix}"]] = c.lower, c.upper
        if self.enforce_between:
            lbg[g["between"]], ubg[g["between"]] = self.between_bounds(problem)
        self.contact_bounds(problem, lbx, ubx, lbg, ubg)
        p = np.zeros(self.p_index.size)
        targets = []
        goal = problem.goal_spec
        if goal is not None:
            if "goal_q" in g:
                self._configuration_bounds("goal_q", goal.q, lbg, ubg, p)
            if "goal_v" in g:
                lbg[g["goal_v"]] = ubg[g["goal_v"]] = goal.v
            if goal.target is not None:
                targets.append(("goal", goal.target))
        for i, wp in enumerate(problem.waypoints):
            if wp.q is not None:
                self._configuration_bounds(f"waypoint_{i}_q", wp.q, lbg, ubg, p)
            if wp.target is not None:
                targets.append((f"waypoint_{i}", wp.target))
        for prefix, target in targets:
            if target.position is not None:
                lbg[g[f"{prefix}_position"]] = ubg[g[f"{prefix}_position"]] = target.position
            if target.rotation is not None:
                lbg[g[f"{prefix}_orientation_sign"]], ubg[g[f"{prefix}_orientation_sign"]] = 0.0, np.inf
                p[self.p_index[f"{prefix}_rotation"][0]] = target.rotation.ravel(order="F")
        weights = self.cost_weights(problem)
        for name in self.cost_names:
            p[self.p_index["weight_" + name][0]] = weights[name]
        if "base_reference" in self.p_index:
            p[self.p_index["base_reference"][0]] = problem.base_reference.ravel(order="F")
        x0 = initial_guess(self, problem, guess)
        return {"x0": np.clip(x0, lbx, ubx), "lbx": lbx, "ubx": ubx, "lbg": lbg, "ubg": ubg, "p": p}

    def cost_weights(self, problem) -> dict[str, float]:
        """{cost term: weight} of the problem's current data, for this NLP's terms."""
        weights = dict(problem.cost_weights)
        weights.update((c.name, c.weight) for c in problem.custom_costs)
        return {name: weights[name] for name in self.cost_names}

    # ================================================================ solver

    def _ipopt_options(self, verbose: bool, ipopt_options: dict | None) -> dict:
        options = dict(DEFAULT_IPOPT_OPTIONS)
        options.update({"print_level": 5 if verbose else 0, "sb": "yes"})
        if self.hessian == "limited-memory":
            options.update(LIMITED_MEMORY_OPTIONS)
        if ipopt_options:
            check_options(ipopt_options)  # ValueError naming an unknown or ill-typed option
            options.update(normalized(ipopt_options))
        return options

    def solver(self, verbose: bool = False, ipopt_options: dict | None = None) -> cs.Function:
        """The IPOPT nlpsol for these options (created once per option set)."""
        ipopt = self._ipopt_options(verbose, ipopt_options)
        key = repr(sorted(ipopt.items()))
        if key not in self._solvers:
            started = time.perf_counter()
            functions = self._compiled_functions() if self.compile else self._nlp_functions()
            nlp = self.nlp  # f and g stay CasADi graphs: CasADi differentiates them for the multipliers
            options = {"ipopt": ipopt, "print_time": bool(verbose), "error_on_fail": False,
                       "grad_f": functions["nlp_grad_f"], "jac_g": functions["nlp_jac_g"]}
            if self.hessian == "exact":
                options["hess_lag"] = functions["nlp_hess_l"]
            solver = create_solver("pyoptc_ocp", nlp, options)
            self._solvers[key] = (solver, time.perf_counter() - started)
            self._unreported_build += self._solvers[key][1]
        return self._solvers[key][0]

    def solver_build_time(self, verbose: bool = False, ipopt_options: dict | None = None) -> float:
        """Seconds spent creating the solver for these options (including compilation if any)."""
        self.solver(verbose, ipopt_options)
        return self._solvers[repr(sorted(self._ipopt_options(verbose, ipopt_options).items()))][1]

    def _nlp_functions(self) -> dict[str, cs.Function]:
        """nlp_grad_f, nlp_jac_g, [nlp_hess_l] as CasADi Functions of mapped SX pieces (expanded to SX if asked)."""
        if self._derivatives is None:
            self._derivatives = self._derivative_functions()
            if self.expand:
                self._derivatives = {name: f.expand() for name, f in self._derivatives.items()}
        return self._derivatives

    def _derivative_functions(self, blocks: dict | None = None) -> dict[str, cs.Function]:
        fn = self.block.functions(self.use_map, self.map_parallelization, hessian=self.hessian == "exact",
                                  blocks=blocks)
        out = {"nlp_grad_f": fn["grad_f"], "nlp_jac_g": fn["jac_g"]}
        if self.hessian == "exact":
            out["nlp_hess_l"] = fn["hess_lag"]
        return out

    def _compiled_functions(self) -> dict[str, cs.Function]:
        """nlp_grad_f, nlp_jac_g, [nlp_hess_l] mapping compiled blocks (pyoptc.ocp.compiled): each kind
        of piece compiled once per robot and kind, whatever N, T, start, goal or weights; a cache hit
        neither differentiates nor compiles. f and g for nlpsol stay CasADi graphs."""
        if self._derivatives is None:
            blocks, seconds = compiled_blocks(self.block.units(), self.cache_dir, hessian=self.hessian == "exact")
            self.compile_time += seconds
            self._derivatives = self._derivative_functions(blocks)
        return self._derivatives

    def is_warm_start(self, guess) -> bool:
        """Whether ``guess`` is a converged Solution on this grid (same method and N; either form): its
        decision vector is then (near) a KKT point of this NLP too, and IPOPT starts with
        WARM_START_OPTIONS instead of its cold-start barrier, which would push the point back into the
        interior (mu_init = 0.1, bound_push = 1e-2) and can end in another local optimum."""
        return (isinstance(guess, Solution) and guess.success
                and guess.collocation.method == self.method and guess.collocation.N == self.N)

    def solve(self, problem, guess=None, verbose: bool = False, ipopt_options: dict | None = None) -> Solution:
        """Solve with IPOPT from ``guess`` (None: interpolation; a Solution: warm start) and decode the
        result into a :class:`Solution` (plain data). Never raises on solver failure: the Solution
        carries success, status and a readable message (with the problem's hints on failure).

        A converged Solution on the same grid (:meth:`is_warm_start`) starts IPOPT with
        WARM_START_OPTIONS (a small barrier parameter, the point kept where it is); ``ipopt_options``
        override them."""
        problem.check_complete()
        args = self.arguments(problem, guess)
        if self.is_warm_start(guess):
            ipopt_options = {**WARM_START_OPTIONS, **(ipopt_options or {})}
        solver = self.solver(verbose, ipopt_options)
        started = time.perf_counter()
        error = None
        try:
            out = solver(**args)
            x = np.asarray(out["x"]).ravel()
        except RuntimeError as exc:  # an evaluation error inside CasADi: a failed result, not a crash
            error, x = str(exc), np.full(self.w_index.size, np.nan)
        solve_time = time.perf_counter() - started
        build_time, self._unreported_build = self._unreported_build, 0.0
        stats = dict(solver.stats())
        status = "CasADi_Error" if error else str(stats.get("return_status", "unknown"))
        success = error is None and bool(stats.get("success", False))
        message = f"CasADi raised: {error}" if error else STATUS_MESSAGES.get(status, status.replace("_", " "))
        if not success:
            worst = self.violations(x, args, problem) if np.all(np.isfinite(x)) else []
            if worst:
                message += ". Largest violations at IPOPT's last iterate: " + "; ".join(worst)
            hints = problem.diagnose()
            if hints:
                message += ". Hints: " + "; ".join(hints)
        weights = self.cost_weights(problem)
        finite = np.all(np.isfinite(x))
        terms = self.cost_terms(x, args["p"]) if finite else {name: float("nan") for name in self.cost_names}
        solution = Solution(
            collocation=self.collocation, **self.trajectory(x), success=success, status=status, message=message,
            # (after a CasADi error the statistics may hold an uninitialized iteration count)
            iterations=0 if error else int(stats.get("iter_count", 0)), solve_time=solve_time,
            build_time=build_time, cost=sum(weights[k] * v for k, v in terms.items()), cost_terms=terms,
            cost_weights=weights, joint_names=problem.joint_names, stats=stats, model=problem.reduced_model,
            passive_joints=problem.passive_joints,
            full_model=problem.model, locked_joints=problem.locked_joints, bounds=problem.bounds,
            start=(problem.q0.copy(), problem.v0.copy()), goal=problem.goal_spec, waypoints=problem.waypoints,
            path_constraints=problem.path_constraints, contacts=self.contacts, floating_base=self.layout.floating,
            contact_constraints=self.contact_constraints if self.contacts else None)
        if solution.success:
            solution.warnings = solution.quality_warnings()
            for text in solution.warnings:
                warnings.warn(text, UserWarning, stacklevel=3)
        return solution

    def violations(self, x: np.ndarray, args: dict, problem, limit: int = 3, tol: float = 1e-6) -> list[str]:
        """The largest constraint violations of decision vector x (IPOPT's last iterate, restoration
        phase included), grouped by kind (dynamics, defects, each boundary condition, each path
        constraint, bounds) and located in time, in words; at most ``limit`` kinds, those above ``tol``."""
        if not hasattr(self, "_g_function"):
            self._g_function = cs.Function("g", [self.nlp["x"], self.nlp["p"]], [self.nlp["g"]])
        g = np.asarray(self._g_function(x, args["p"]), dtype=float).ravel()
        excess = np.maximum(np.maximum(args["lbg"] - g, g - args["ubg"]), 0.0)
        T, names = float(x[self.w_index["T"]][0, 0]), problem.v_names
        h = T / self.N
        found = []  # (amount, text)

        def when(t):
            return "t = 0 (the start)" if t == 0 else "t = T" if abs(t - T) < 1e-12 * max(T, 1) else f"t = {t:.4g} s"

        for block in self.g_index.names():
            rows = self.g_index[block]
            amounts = excess[rows]
            if amounts.max(initial=0.0) <= tol:
                continue
            i, j = np.unravel_index(np.argmax(amounts), amounts.shape)
            amount = float(amounts[i, j])
            base = block.removesuffix("_mid")
            t = (i + 0.5) * h if block.endswith("_mid") else i * h
            if base == "rnea":
                text = f"the dynamics tau = RNEA(q, v, a) by {amount:.3g} at {names[j]}, {when(t)}"
            elif base.startswith("defect_"):
                coordinates = problem.q_names if base == "defect_q" else names
                text = (f"the collocation defect of {base[len('defect_'):]} at {coordinates[j % len(coordinates)]} by "
                        f"{amount:.3g} in interval {i} (t = {i * h:.4g} to {(i + 1) * h:.4g} s)")
            elif base.split("_")[0] in ("cone", "contact", "touchdown", "hold", "rest", "clearance"):
                kind, c = base.split("_")
                text = f"the {kind} constraint of contact {self.contacts[int(c)].frame} by {amount:.3g}"
            elif base.startswith("path_"):
                text = f"path constraint {base[len('path_'):]} violated by {amount:.3g} at {when(t)}"
            elif block == "between":
                text = f"a bound between the collocation points by {amount:.3g} in interval {i}"
            else:  # goal_* / waypoint_<k>_*
                fraction = 1.0 if block.startswith("goal") else self.waypoints[int(block.split("_")[1])].fraction
                kind = block.rsplit("_", 1)[1] if not block.endswith("orientation_sign") else "orientation"
                what = block.split("_")[0] if block.startswith("goal") else "_".join(block.split("_")[:2])
                spec = self.goal if block.startswith("goal") else self.waypoints[int(block.split("_")[1])]
                if kind == "position":
                    miss = float(np.linalg.norm(g[rows[i]] - args["lbg"][rows[i]]))
                    text = f"{what} position of {spec.target.frame} missed by {miss:.3g} m at {when(fraction * T)}"
                    amount = max(amount, miss)
                elif kind == "orientation":
                    text = f"{what} orientation of {spec.target.frame} missed (residual {amount:.3g}) at {when(fraction * T)}"
                else:
                    text = f"{what} {'velocity' if kind == 'v' else 'configuration'} missed by {amount:.3g} at " \
                           f"{(names if kind == 'v' else problem.q_names)[j]}, {when(fraction * T)}"
            found.append((amount, text))
        lbx, ubx = args["lbx"], args["ubx"]
        out_of_bounds = np.maximum(np.maximum(lbx - x, x - ubx), 0.0)
        if out_of_bounds.max(initial=0.0) > tol:
            found.append((float(out_of_bounds.max()), f"a variable bound by {out_of_bounds.max():.3g}"))
        found.sort(key=lambda item: -item[0])
        return [text for _, text in found[:limit]]

    # ================================================================ values from a decision vector

    def trajectory(self, x: np.ndarray) -> dict:
        """Knot (and midpoint) values of a decision vector: T [s], t (N+1,), q (N+1, nq), v, a, tau (N+1, nv),
        contact_forces {frame: (N+1, 3 | 6)}, and for Hermite-Simpson t_mid (N,), q_mid, v_mid, a_mid,
        tau_mid, contact_forces_mid at the midpoints (and velocity_slack_mid (N, nv) with knot-held contacts:
        see Solution). In the forward form a is ABA(q, v, tau, fext)
        evaluated with the NLP's own dynamics function."""
        w = self.w_index
        T = float(x[w["T"]][0, 0])
        out = {"T": T, "t": np.linspace(0.0, T, self.N + 1)}
        for suffix in ("", "_mid") if self.midpoints else ("",):
            for name in ("q", "v", "tau"):
                out[name + suffix] = x[w[name + suffix]]
            forces = {contact.frame: x[w[f"force_{c}{suffix}"]] for c, contact in enumerate(self.contacts)}
            out["contact_forces" + suffix] = forces
            if self.form == INVERSE:
                out["a" + suffix] = x[w["a" + suffix]]
            else:
                point = np.array([self.point(k, bool(suffix)) for k in range(len(out["q" + suffix]))])
                z, (_, _, a, _) = self._point_symbols("z")
                forward = cs.Function("a", [z], [a]).map(len(point))
                out["a" + suffix] = np.asarray(forward(x[point].T)).T if np.all(np.isfinite(x)) \
                    else np.full_like(out["v" + suffix], np.nan)
        if self.midpoints:
            out["t_mid"] = (np.arange(self.N) + 0.5) * T / self.N
            if self.slack_contacts:  # the midpoint velocity slack of the q quadrature (see _defect_pieces)
                q = cs.SX.sym("q", self.nq)
                slacks = [cs.SX.sym(f"gamma_{c}", self.contacts[c].size) for c in self.slack_contacts]
                slack = cs.Function("slack", [q, *slacks], [self._velocity_slack(q, slacks)]).map(self.N)
                out["velocity_slack_mid"] = np.asarray(slack(out["q_mid"].T, *[x[w[f"slack_{c}"]].T for c in
                                                                               self.slack_contacts])).T
        return out

    def cost_terms(self, x: np.ndarray, p: np.ndarray) -> dict[str, float]:
        """Unweighted value of each cost term at decision vector x (objective with one weight 1, others 0)."""
        if not hasattr(self, "_objective_function"):
            self._objective_function = cs.Function("objective", [self.nlp["x"], self.nlp["p"]], [self.nlp["f"]])
        out = {}
        for name in self.cost_names:
            p_term = np.array(p, dtype=float)
            for other in self.cost_names:
                p_term[self.p_index["weight_" + other][0]] = 1.0 if other == name else 0.0
            out[name] = float(self._objective_function(x, p_term))
        return out
