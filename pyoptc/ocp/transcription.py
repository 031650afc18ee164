"""From a ProblemSpec and a method to an NLP by direct collocation, and from its solution back to a Solution.

Decision variables are laid out stage by stage — knot k's variables, then interval k's interior points
and slacks, then knot k + 1's — and every block is found by name through :class:`IndexMap`
(``w_index["q"][k]`` are the indices of q at knot k in the decision vector), never by stride arithmetic:

per knot k = 0..N:            q, v, [a], tau, [f_c]    (names "q", "v", "a", "tau", "force_<c>")
per interior point of k < N:  q, v, [a], tau, [f_c]    (the same names with the method's suffix, "q_mid", ...)
                              then [gamma_c]           ("slack_<c>": the contacts' velocity slacks, see
                                                        pyoptc.ocp.contacts; zero outside knot-held phases)
and the final time T          ("T"; fixed through equal bounds when the horizon is fixed).

[a] only in the inverse form, where tau = RNEA(q, v, a) is a constraint at every collocation
point; in the forward form a = ABA(q, v, tau) is a function of the point's variables, which the
defects of an interval take at its points (a :class:`pyoptc.ocp.nlp.Composite`, see :meth:`piece`),
as do the bounds between the points, the contacts' accelerations and the acceleration cost. [f_c]:
the force (3,) or wrench (6,) of contact c in the world frame, at every point; outside the contact's
phases it is fixed to zero through equal bounds (IPOPT removes fixed variables from the problem:
fixed_variable_treatment = make_parameter), so it is a decision only during its phases. A floating
base integrates its orientation by a Lie-group step (:mod:`pyoptc.ocp.floating_base`).

The NLP is a :class:`pyoptc.ocp.nlp.BlockNLP`: each kind of constraint (dynamics at the points, defects
of the intervals, boundary conditions, path constraints: :mod:`pyoptc.ocp.pieces`; contacts:
:mod:`pyoptc.ocp.contacts`) and each cost term is one small SX function mapped over its instances with
``casadi.Function.map``; its derivatives are built once per kind. Its constraint rows are ordered stage
by stage too (:attr:`Transcription.stages`). Numbers that change between solves (start, goal targets,
bounds, horizon, cost weights, target rotations) enter through the bounds and the parameter vector,
so one NLP (and its compiled code) serves every spec of the same structure. Everything that depends on
the discretization is asked of the method object (:mod:`pyoptc.ocp.methods`). A solver backend
(:mod:`pyoptc.ocp.solver`) solves it; :meth:`Transcription.solve` decodes the result into a Solution.
This module must not import the problem.
"""
from __future__ import annotations

import os
import time
import warnings
from dataclasses import replace
from pathlib import Path

import casadi as cs
import numpy as np

from . import contacts, pieces
from .collision import collision_constraints
from .compiled import compiled_blocks, default_cache_dir
from .dynamics import RobotDynamics
from .floating_base import Layout
from .guess import initial_guess
from .ipopt import IpoptSolver
from .methods import CONTACT_CONSTRAINTS, Collocation, Discretization, check_form  # noqa: F401 (the option's values)
from .nlp import BlockNLP, Composite, sx_piece
from .solution import Solution, judged
from .solver import Arguments, Solver
from .spec import INVERSE, ProblemSpec
from .stages import IndexMap, Stage, StagePlaces
from .trajectory import Trajectory
from .violations import largest_violations

HESSIANS = ("exact", "gauss-newton", "limited-memory")


def as_spec(value, what: str) -> ProblemSpec:
    """A ProblemSpec; a Problem (anything with .spec()) is frozen with a DeprecationWarning."""
    if isinstance(value, ProblemSpec):
        return value
    if callable(getattr(value, "spec", None)):
        warnings.warn(f"{what} takes problem.spec() (a ProblemSpec), not the Problem", DeprecationWarning,
                      stacklevel=3)
        return value.spec()
    raise ValueError(f"{what} takes a pyoptc.ocp.ProblemSpec (problem.spec()), got {type(value).__name__}")


class Transcription:
    """The collocation NLP of one problem structure; solve it as often as needed with :meth:`solve`.

    spec: the :class:`pyoptc.ocp.spec.ProblemSpec` (only its structure and sizes are kept; the numbers
    of every solve come from the spec given to :meth:`solve`).
    method: the discretization, a method object (:class:`pyoptc.ocp.methods.Discretization`) or a
    :class:`pyoptc.ocp.methods.Collocation` (method, N, form; validated there).
    dynamics: the CasADi functions to build on (RobotDynamics; pyoptc.symbolic's by default).
    form: "inverse" or "forward" (default: the Collocation's, else "inverse").
    hessian: "exact" (CasADi AD, per piece), "gauss-newton" (the objective's Hessian alone, the constraints'
        curvature ignored, as crocoddyl's FDDP ignores the dynamics'; exact J^T W J for the least-squares
        costs at a fixed horizon) or "limited-memory" (IPOPT's quasi-Newton L-BFGS).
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
        see pyoptc.ocp.pieces.add_between) and the path constraints at k points s = j / (k + 1) inside
        each (default 0: bounds and path constraints at the collocation points only).
    contact_constraints: "knots" or "points", how contact phases are held (the method object's, see
        pyoptc.ocp.contacts; given here it replaces the method's).

    Attributes: ``w_index`` and ``g_index`` (IndexMap of the decision vector and of the constraint
    rows), ``stages`` (see :class:`pyoptc.ocp.stages.Stage`), ``cost_names``, ``build_time`` [s] (NLP
    graphs and derivatives), ``compile_time`` [s] (generating and compiling C for the blocks the cache
    lacked; 0.0 when none), ``solver_cache`` (what solver backends build once for this NLP),
    ``avoids_collisions`` (whether it has collision rows: prob.avoid / avoid_self_collision).
    """

    def __init__(self, spec: ProblemSpec, method: Discretization | Collocation, dynamics: RobotDynamics | None = None,
                 *, form: str | None = None, hessian: str = "exact", expand: bool = False, use_map: bool = True,
                 compile: bool = False, cache_dir: str | os.PathLike | None = None,
                 map_parallelization: str = "serial", enforce_between: int = 0, contact_constraints: str | None = None):
        started = time.perf_counter()
        spec = as_spec(spec, "Transcription")
        if isinstance(method, Collocation):
            form = method.form if form is None else form
            method = method.discretization(contact_constraints or "knots")
        elif not isinstance(method, Discretization):
            raise ValueError(f"method must be a pyoptc.ocp.methods.Discretization or a Collocation, got "
                             f"{type(method).__name__}")
        elif contact_constraints is not None:
            method = replace(method, contact_constraints=contact_constraints)
        if hessian not in HESSIANS:
            raise ValueError(f"hessian must be one of {HESSIANS}, got {hessian!r}")
        dynamics = RobotDynamics.from_model(spec.reduced_model) if dynamics is None else dynamics
        if dynamics.nq != spec.nq:
            raise ValueError(f"dynamics have nq = {dynamics.nq}, the problem has {spec.nq} joints")
        self.method, self.form, self.N, self.dynamics = method, check_form(form or INVERSE), method.N, dynamics
        self.hessian, self.expand, self.use_map, self.compile = hessian, bool(expand), bool(use_map), bool(compile)
        self.cache_dir = Path(cache_dir) if cache_dir else default_cache_dir()
        self.map_parallelization = map_parallelization
        if isinstance(enforce_between, bool) or not isinstance(enforce_between, (int, np.integer)) \
                or enforce_between < 0:
            raise ValueError(f"enforce_between must be an integer >= 0 (points per interval), got {enforce_between!r}")
        self.enforce_between = int(enforce_between)
        self.nq, self.nv = spec.nq, spec.nv
        self.layout = Layout(self.nq, self.nv, spec.floating_base, spec.ball_quaternions)
        self.contacts = list(spec.contacts)
        if self.contacts and spec.free_time:
            raise ValueError("contacts need a fixed horizon T (their phases are given in seconds)")
        if self.layout.rotations and self.enforce_between:
            raise ValueError("enforce_between is not available with a floating base or ball joints (their "
                             "interpolation is on SO(3))")
        self.sizes = {"q": self.nq, "v": self.nv, "a": self.nv, "tau": self.nv,
                      **{f"force_{c}": contact.size for c, contact in enumerate(self.contacts)}}
        self.slack_contacts = method.slack_contacts(len(self.contacts))
        self.structure = spec.structure
        self.goal, self.waypoints, self.path_constraints = spec.goal, list(spec.waypoints), list(spec.path_constraints)
        self.avoids_collisions = bool(collision_constraints(self.path_constraints))
        self.solver_cache: dict = {}
        self._layout()
        self._build(spec)
        self.build_time = time.perf_counter() - started
        self.compile_time = 0.0
        self._unreported_build = self.build_time  # goes into the next Solution's build_time

    @property
    def collocation(self) -> Collocation:
        """(method name, N, form) of this NLP."""
        return Collocation(self.method.name, self.N, self.form)

    @property
    def contact_constraints(self) -> str:
        """How the method holds contacts ("knots" or "points")."""
        return self.method.contact_constraints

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
            if k < self.N:
                for suffix, _ in self.method.interior:
                    for name in self.point_names:
                        w.add(name + suffix, self.sizes[name])
                for c in self.slack_contacts:
                    w.add(f"slack_{c}", self.contacts[c].size)
        w.add("T", 1)
        self.w_index = w

    def point(self, k: int, group: int = 0) -> np.ndarray:
        """Decision-vector positions of the variables of point (group, k), point_names order."""
        suffix = self.method.groups[group][0]
        return np.concatenate([self.w_index[name + suffix][k] for name in self.point_names])

    def points(self, group: int) -> np.ndarray:
        """(points, point size) positions of all points of a group (0: the knots)."""
        return np.array([self.point(k, group) for k in range(self.method.count(group))])

    # ================================================================ the builder API of pyoptc.ocp.pieces / contacts

    def point_parts_of(self, z) -> dict:
        """{variable name: its part of z} of one point's symbol z."""
        offsets = np.cumsum([0] + [self.sizes[n] for n in self.point_names]).tolist()
        return dict(zip(self.point_names, cs.vertsplit(z, offsets)))

    def point_parts(self, name: str):
        """SX symbol z of one point's variables and {variable name: its part of z}."""
        z = cs.SX.sym(name, sum(self.sizes[n] for n in self.point_names))
        return z, self.point_parts_of(z)

    def point_symbols(self, name: str, acceleration_input: bool = False):
        """SX symbol z of one point's variables and its (q, v, a, tau); forward form: a = ABA(q, v, tau, fext),
        or with ``acceleration_input`` a symbol a (nv,) standing for it (see :meth:`piece`)."""
        z, parts = self.point_parts(name)
        if self.form == INVERSE:
            a = parts["a"]
        elif acceleration_input:
            a = cs.SX.sym("a_" + name, self.nv)
        else:
            forward = self.dynamics.with_forces([c.frame for c in self.contacts])[1]
            a = forward(parts["q"], parts["v"], parts["tau"], *contacts.frame_wrenches(self, parts))
        return z, (parts["q"], parts["v"], a, parts["tau"])

    def interval_symbols(self, acceleration_input: bool = False) -> list:
        """[(z, (q, v, a, tau))] of the points of one interval in time order (see :meth:`point_symbols`)."""
        names = ["z_k"] + [f"z{suffix}" for suffix, _ in self.method.interior] + ["z_k1"]
        return [self.point_symbols(name, acceleration_input) for name in names]

    def interval_index(self, points: list, tail=()) -> np.ndarray:
        """(N, .) x_index of the intervals' points in time order (knot k, its interior points, knot k + 1),
        then the columns ``tail``; points: per group, the (count, size) positions of its points."""
        return np.hstack([points[0][:-1], *points[1:], points[0][1:], *tail])

    def T_column(self, rows: int) -> np.ndarray:
        """(rows, 1) positions of T, to append to per-instance x_index arrays."""
        return np.full((rows, 1), self.w_index["T"][0, 0])

    def _forward_dynamics(self) -> cs.Function:
        """Forward form: the piece function z (point,) -> a = ABA(q, v, tau, fext) (nv,) of one point (built once)."""
        if not hasattr(self, "_forward_function"):
            z, (_, _, a, _) = self.point_symbols("z")
            self._forward_function = sx_piece("forward_dynamics", z, a)
        return self._forward_function

    def piece(self, name: str, points, out, tail=(), p=None, c=None):
        """The piece function (z = [z_1; ..; z_n; tail], p, c) -> out of the accelerations at some points
        (an interval's, or one), from the points' (z_j, a_j) of point_symbols(..., acceleration_input=True).
        Inverse form, or out free of the a_j: plain SX (a is in z). Forward form: a Composite
        out(z, a_1, .., a_n) of a_j = ABA(z_j) (pyoptc.ocp.nlp), whose derivatives are those of out and of
        ABA at one point, the unit every such piece shares (evaluated once per collocation point)."""
        z, accelerations = cs.vertcat(*[zj for zj, _ in points], *tail), [a for _, a in points]
        if self.form == INVERSE or not cs.depends_on(out, cs.vertcat(*accelerations)):
            return sx_piece(name, z, out, p, c)
        outer = sx_piece(name, cs.vertcat(z, *accelerations), out, p, c)
        size = points[0][0].numel()
        return Composite(outer, self._forward_dynamics(), np.arange(len(points) * size).reshape(len(points), size))

    def add_constraint(self, name, function, x_index, p_names=(), constants=None, row_blocks=None) -> None:
        """Record a constraint piece `name`: `function` of the decision variables at `x_index`, the
        parameters `p_names` and `constants`; row_blocks: its rows' stages (for banded solvers)."""
        self._pieces.append(("constraint", name, function, x_index, list(p_names), constants, row_blocks))

    def add_objective(self, name, function, x_index, p_names=(), constants=None) -> None:
        """Record a cost term `name`, as add_constraint's pieces (its value is summed into the cost)."""
        self._pieces.append(("objective", name, function, x_index, list(p_names), constants, None))
        self.cost_names.append(name)

    # ================================================================ NLP

    def _build(self, spec: ProblemSpec) -> None:
        """Collect the pieces (constraints and cost terms), then assemble the BlockNLP, its rows stage by stage."""
        self._pieces: list[tuple] = []  # (kind, name, function, x_index, parameter names, constants, row blocks)
        self.parameters = IndexMap()
        self.cost_names: list[str] = []
        points = [self.points(j) for j in range(len(self.method.groups))]
        pieces.add_dynamics(self, points)
        pieces.add_defects(self, points)
        pieces.add_path(self, points)
        pieces.add_between(self, points)
        contacts.add_contact_pieces(self, points, spec.t_max)
        pieces.add_boundary(self)
        pieces.add_costs(self, spec, points)

        for name in self.cost_names:  # weights are parameters, so changing them needs no rebuild
            self.parameters.add("weight_" + name, 1)
        block = BlockNLP(self.w_index.size, self.parameters.size)
        places = StagePlaces(self.w_index, self.method)
        declared = []
        for kind, name, function, x_index, p_names, constants, row_blocks in self._pieces:
            p_index = np.concatenate([self.parameters[nm][0] for nm in p_names]) if p_names else None
            if kind == "objective":
                block.add_objective(name, function, x_index, p_index, constants)
                continue
            block.add_constraint(name, function, x_index, p_index, constants, stage=places.keys(x_index))
            declared.append((block.constraints[-1], name, row_blocks))
        block.order_rows()
        g = IndexMap()
        for piece, name, row_blocks in declared:
            for block_name, part in row_blocks or [(name, slice(None))]:
                g.assign(block_name, piece.rows[:, part])
        self.block, self.g_index, self.p_index, self.places = block, g, self.parameters, places
        self.stages: list[Stage] = places.stages(self.w_index, g, block.row_keys)
        self.nlp = block.functions(self.use_map, self.map_parallelization, derivatives=False)["nlp"]
        self._derivatives: dict | None = None  # built on first need (not at all for a cached compiled NLP)

    def functions(self) -> dict[str, cs.Function]:
        """The derivative functions a solver backend needs: nlp_grad_f, nlp_jac_g and, with an exact or
        Gauss-Newton Hessian, nlp_hess_l, as CasADi Functions of mapped pieces — compiled blocks
        (pyoptc.ocp.compiled) when ``compile``, each kind of piece compiled once per robot and kind, whatever
        N, T, start, goal or weights (a cache hit neither differentiates nor compiles); else SX, expanded if
        ``expand``. Built once."""
        if self._derivatives is None:
            blocks, hessian = None, self.hessian != "limited-memory"
            if self.compile:
                blocks, seconds = compiled_blocks(self.block.units(), self.cache_dir, hessian=hessian)
                self.compile_time += seconds
            fn = self.block.functions(self.use_map, self.map_parallelization, hessian=hessian, blocks=blocks,
                                      constraint_curvature=self.hessian == "exact")
            out = {"nlp_grad_f": fn["grad_f"], "nlp_jac_g": fn["jac_g"]}
            if hessian:
                out["nlp_hess_l"] = fn["hess_lag"]
            if self.expand and not self.compile:
                out = {name: f.expand() for name, f in out.items()}
            self._derivatives = out
        return self._derivatives

    def add_build_time(self, seconds: float) -> None:
        """Count seconds a backend spent building for this NLP (they go into the next Solution's build_time)."""
        self._unreported_build += seconds

    # ================================================================ numbers of one solve

    def arguments(self, spec: ProblemSpec, guess=None) -> Arguments:
        """x0 (from ``guess``: None or a Solution, see pyoptc.ocp.guess), the bounds and the parameters of a
        solve of ``spec`` (a ProblemSpec of this NLP's structure)."""
        spec = as_spec(spec, "Transcription.arguments")
        if spec.structure != self.structure:
            raise ValueError("the problem's structure changed since this NLP was built; use problem.solve()")
        w, g, b = self.w_index, self.g_index, spec.bounds
        lbx, ubx = np.full(w.size, -np.inf), np.full(w.size, np.inf)
        for suffix, _ in self.method.groups:
            lbx[w["q" + suffix]], ubx[w["q" + suffix]] = b.q_min, b.q_max
            lbx[w["v" + suffix]], ubx[w["v" + suffix]] = -b.v_max, b.v_max
            lbx[w["tau" + suffix]], ubx[w["tau" + suffix]] = -b.tau_max, b.tau_max
        lbx[w["q"][0]] = ubx[w["q"][0]] = spec.q0
        lbx[w["v"][0]] = ubx[w["v"][0]] = spec.v0
        lbx[w["T"]], ubx[w["T"]] = spec.t_min, spec.t_max

        lbg, ubg = np.zeros(self.block.n_g), np.zeros(self.block.n_g)
        pieces.path_bounds(self, spec.path_constraints, lbg, ubg)
        if self.enforce_between:
            lbg[g["between"]], ubg[g["between"]] = pieces.between_bounds(self, b, spec.path_constraints)
        contacts.contact_bounds(self, spec.t_max, lbx, ubx, lbg, ubg)
        p = np.zeros(self.p_index.size)
        pieces.boundary_bounds(self, spec, lbg, ubg, p)
        weights = self.cost_weights(spec)
        for name in self.cost_names:
            p[self.p_index["weight_" + name][0]] = weights[name]
        if "base_reference" in self.p_index:
            p[self.p_index["base_reference"][0]] = spec.base_reference.ravel(order="F")
        if "state_reference" in self.p_index:
            r = spec.state_reference
            p[self.p_index["state_reference"][0]] = np.concatenate([r.q, r.configuration_weights, r.velocity_weights])
        x0 = initial_guess(self, spec, guess)
        return Arguments(np.clip(x0, lbx, ubx), lbx, ubx, lbg, ubg, p, warm_start=self.is_warm_start(guess))

    def cost_weights(self, spec: ProblemSpec) -> dict[str, float]:
        """{cost term: weight} of the spec, for this NLP's terms."""
        weights = spec.weights
        return {name: weights[name] for name in self.cost_names}

    def is_warm_start(self, guess) -> bool:
        """Whether ``guess`` is a converged Solution on this grid (same method and N; either form): its
        decision vector is then (near) a KKT point of this NLP too, and a backend may start from it without
        pushing it back into the interior (IPOPT's cold-start barrier, mu_init = 0.1, bound_push = 1e-2,
        can end in another local optimum)."""
        return (isinstance(guess, Solution) and guess.success
                and guess.collocation.method == self.method.name and guess.collocation.N == self.N)

    # ================================================================ solving

    def solve(self, spec: ProblemSpec, guess=None, *, solver: Solver | None = None, verbose: bool = False,
              ipopt_options: dict | None = None) -> Solution:
        """Solve for ``spec`` (a ProblemSpec of this structure) from ``guess`` (None: interpolation; a
        Solution: warm start) with ``solver`` (default IpoptSolver(ipopt_options, verbose)) and decode the
        result into a :class:`Solution` (plain data). Never raises on solver failure: the Solution carries
        success, status and a readable message (with the largest violations and the spec's hints)."""
        spec = as_spec(spec, "Transcription.solve")
        if solver is None:
            solver = IpoptSolver(ipopt_options, verbose=verbose)
        elif ipopt_options:
            raise ValueError("give the IPOPT options to the solver (IpoptSolver(options)), not as ipopt_options=")
        args = self.arguments(spec, guess)
        x, run = solver.solve(self, args)
        finite = bool(np.all(np.isfinite(x)))
        message = run.message
        if not run.success:
            worst = largest_violations(self, spec, x, args) if finite else []
            if worst:
                message += ". Largest violations at the solver's last iterate: " + "; ".join(worst)
            if spec.hints or spec.notes:
                message += ". Hints: " + "; ".join(spec.hints + spec.notes)
        weights = self.cost_weights(spec)
        terms = self.cost_terms(x, args["p"]) if finite else {name: float("nan") for name in self.cost_names}
        build_time, self._unreported_build = self._unreported_build, 0.0
        stats = replace(run, message=message, build_time=build_time, cost=sum(weights[k] * v for k, v in terms.items()),
                        cost_terms=terms, cost_weights=weights)
        solution = Solution(spec, self.trajectory(x), stats)
        if solution.success:
            return judged(solution)
        return solution

    def solver(self, verbose: bool = False, ipopt_options: dict | None = None) -> cs.Function:
        """Deprecated: IPOPT's nlpsol of this NLP is ``IpoptSolver(ipopt_options, verbose).nlpsol(transcription)``."""
        warnings.warn("Transcription.solver() is deprecated: use pyoptc.ocp.IpoptSolver(options).nlpsol(transcription)",
                      DeprecationWarning, stacklevel=2)
        return IpoptSolver(ipopt_options, verbose).nlpsol(self)

    # ================================================================ values from a decision vector

    def trajectory(self, x: np.ndarray) -> Trajectory:
        """The :class:`pyoptc.ocp.trajectory.Trajectory` of decision vector x: T, the values at every point
        (a in the forward form ABA(q, v, tau, fext) evaluated with the NLP's own dynamics function), the
        contact forces, and the contacts' velocity slacks in the quadrature of q (see pyoptc.ocp.contacts)."""
        w, method = self.w_index, self.method
        T = float(x[w["T"]][0, 0])
        out = {"T": T, "t": np.linspace(0.0, T, self.N + 1)}
        for j, (suffix, s) in enumerate(method.groups):
            if j:
                out["t" + suffix] = (np.arange(self.N) + s) * T / self.N
            for name in ("q", "v", "tau"):
                out[name + suffix] = x[w[name + suffix]]
            out["contact_forces" + suffix] = {contact.frame: x[w[f"force_{c}{suffix}"]]
                                              for c, contact in enumerate(self.contacts)}
            if self.form == INVERSE:
                out["a" + suffix] = x[w["a" + suffix]]
            else:
                point = self.points(j)
                z, (_, _, a, _) = self.point_symbols("z")
                forward = cs.Function("a", [z], [a]).map(len(point))
                out["a" + suffix] = np.asarray(forward(x[point].T)).T if np.all(np.isfinite(x)) \
                    else np.full_like(out["v" + suffix], np.nan)
            if j and self.slack_contacts:  # the interior points' velocity slack in the quadrature of q
                q = cs.SX.sym("q", self.nq)
                slacks = [cs.SX.sym(f"gamma_{c}", self.contacts[c].size) for c in self.slack_contacts]
                slack = cs.Function("slack", [q, *slacks], [contacts.velocity_slack(self, q, slacks)]).map(self.N)
                out["velocity_slack" + suffix] = np.asarray(
                    slack(out["q" + suffix].T, *[x[w[f"slack_{c}"]].T for c in self.slack_contacts])).T
        return Trajectory(method=method, form=self.form, **out)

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
