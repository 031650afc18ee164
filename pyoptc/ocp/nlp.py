"""Block-structured NLPs: every function is one small CasADi function applied to many blocks of x.

A collocation NLP is made of a few kinds of pieces — the dynamics at each collocation point,
the defects of each interval, the running cost at each point, boundary conditions — and each
kind is one function of a short slice of the decision vector, repeated over points or
intervals. :class:`BlockNLP` keeps it that way to the end: for each kind it builds the
function, its Jacobian and the Hessian of its multiplier-weighted sum ONCE, on SX, applies
them to all instances with ``casadi.Function.map``, and scatters the results into the sparse
Jacobian of the constraints and the (upper-triangular) Hessian of the Lagrangian that IPOPT
asks for, with index arrays computed once in numpy. The three functions of a kind are a
:class:`Derivatives`; :func:`piece_derivatives` builds them on SX, :mod:`pyoptc.ocp.compiled` loads
them compiled to C (the same functions, cached on disk per kind).

Compared with asking CasADi to differentiate the assembled NLP, the derivative graphs are
built for one instance instead of all of them (building takes a fraction of a second instead
of seconds) and their evaluation is one mapped call per kind; compiled to C they stay small.

Piece functions have the signature ``F(z, p_sub, c) -> out`` with z (nz,) the gathered
decision variables of one instance, p_sub (np,) a slice of the parameter vector shared by all
instances, c (nc,) numeric constants of the instance, out (m,) a column.

A piece may be a :class:`Composite`: F(z) = D(z, A(z_1), ..., A(z_n)), an outer function D of its
variables and of the outputs of one inner function A at sub-slices z_j of z (the defects of an
interval, D, of the forward dynamics at its points, A). Its derivatives can then be assembled
from those of D and of A by the chain rule (:func:`chain_rule`), so that the derivative code of A
is one block shared by the points instead of n copies inside F's (what makes the compiled
libraries small), evaluated once per distinct point (a knot is in two intervals). Composites with
the same inner function share it: one inner unit (see :meth:`BlockNLP.units`), evaluated once at the
union of their points (the defects and the bounds between the points of an interval take the
forward dynamics at the same points), its Hessian once per point with the summed multipliers of
every composite there. ``BlockNLP.functions(inline=True)`` instead differentiates each composite's
inlined function, as any piece (CasADi's AD of the whole: the oracle of the chain rule).

The constraint rows are numbered in the order the transcription asks (:meth:`BlockNLP.order_rows`:
stage by stage). This module must not import anything else of :mod:`pyoptc.ocp`: it knows pieces and
indices, no robot, problem or method.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as cs
import numpy as np


@dataclass(frozen=True)
class Composite:
    """A piece function F(z, p, c) = outer([z; y_1; ..; y_n], p, c) with y_j = inner(z[slices[j]]).

    outer: (zy (nz + n * na,), p, c) -> out (m,), a piece function of z and the y_j as inputs;
    inner: (w (nw,), (0,), (0,)) -> y (na,), the same function at every point (no p, no c);
    slices: (n, nw) int, the positions of each point's w in z."""

    outer: cs.Function
    inner: cs.Function
    slices: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "slices", np.atleast_2d(np.asarray(self.slices, dtype=np.int64)))
        n, nw = self.slices.shape
        if self.inner.n_in() != 3 or (self.inner.numel_in(0), self.inner.numel_in(1), self.inner.numel_in(2)) \
                != (nw, 0, 0):
            raise ValueError(f"composite: the inner function must map ({nw},), (0,), (0,), got {self.inner}")
        if self.nz < 0 or self.slices.min(initial=0) < 0 or self.slices.max(initial=0) >= self.nz:
            raise ValueError("composite: the slices must lie in z")

    @property
    def nz(self) -> int:
        """Size of z (the outer function's first input less the n inner outputs)."""
        return self.outer.numel_in(0) - self.slices.shape[0] * self.inner.numel_out(0)

    @property
    def unit(self) -> str:
        """The name of the inner unit (see :meth:`BlockNLP.units`): composites with the same inner share it."""
        return self.inner.name() + ":inner"

    def inlined(self, name: str) -> cs.Function:
        """F (z, p, c) -> out on SX, the inner function inlined at every point."""
        outer, inner = _sx_function(self.outer), _sx_function(self.inner)
        z, p, c = cs.SX.sym("z", self.nz), cs.SX.sym("p", outer.numel_in(1)), cs.SX.sym("c", outer.numel_in(2))
        empty = cs.SX(0, 1)
        y = [inner(z[s.tolist()], empty, empty) for s in self.slices]
        return cs.Function(name, [z, p, c], [outer(cs.vertcat(z, *y), p, c)], ["z", "p", "c"], ["out"])


def sx_piece(name: str, z, out, p=None, c=None) -> cs.Function:
    """A piece function (z, p, c) -> out on SX symbols (p, c empty if not given)."""
    p = cs.SX.sym("p", 0) if p is None else p
    c = cs.SX.sym("c", 0) if c is None else c
    return cs.Function(name, [z, p, c], [cs.vec(out)], ["z", "p", "c"], ["out"])


@dataclass
class Piece:
    """One kind of constraint block or objective term, instantiated ``len(x_index)`` times.

    x_index (instances, nz) int: decision-vector entries feeding each instance (no repeats in a row);
    p_index (np,) int: parameter entries (shared); constants (instances, nc) float;
    rows (instances, m) int: constraint rows of each instance (constraints only);
    stage (instances,) int: each instance's sort key for the row order (see BlockNLP.order_rows);
    function: F on SX (a composite's inlined); composite: its Composite, if it is one."""

    name: str
    function: cs.Function
    x_index: np.ndarray
    p_index: np.ndarray
    constants: np.ndarray
    rows: np.ndarray | None = None
    composite: Composite | None = None
    stage: np.ndarray | None = None

    @property
    def instances(self) -> int:
        return self.x_index.shape[0]


def _triplet(sparsity: cs.Sparsity) -> tuple[np.ndarray, np.ndarray]:
    """(rows, columns) int arrays of a sparsity's nonzeros (empty ones too: a constraint that does
    not depend on the decision variables, e.g. the position of a frame on a joint axis)."""
    rows, cols = sparsity.get_triplet()
    return np.asarray(rows, dtype=np.int64), np.asarray(cols, dtype=np.int64)


def _sx_function(function: cs.Function) -> cs.Function:
    """The SX form of a piece function (its derivatives are taken on SX)."""
    return function if function.is_a("SXFunction") else function.expand()


@dataclass(frozen=True)
class Derivatives:
    """What the assembly maps for one kind of piece F(z, p, c) -> out (m,), z (nz,):

    function: F itself; jacobian: (z, p, c) -> the nonzeros of dF/dz (m, nz) as a column, in the
    order of ``jacobian_sparsity``; hessian: (z, p, c, lam (m,)) -> the nonzeros of the upper
    triangle of d2(lam^T F)/dz2 (nz, nz), in the order of ``hessian_sparsity`` (None: not built)."""

    function: cs.Function
    jacobian: cs.Function
    jacobian_sparsity: cs.Sparsity
    hessian: cs.Function | None = None
    hessian_sparsity: cs.Sparsity | None = None


def piece_derivatives(function: cs.Function, hessian: bool = True) -> Derivatives:
    """The :class:`Derivatives` of a piece function (z, p, c) -> out, on SX (CasADi AD of one instance)."""
    function = _sx_function(function)
    z, ps, c = function.sx_in()
    out = function(z, ps, c)
    J = cs.jacobian(out, z)
    jac = cs.Function(function.name() + "_jac", [z, ps, c], [_nonzeros(J)])
    if not hessian:
        return Derivatives(function, jac, J.sparsity())
    lam = cs.SX.sym("lam", function.numel_out(0))
    H = cs.triu(cs.hessian(cs.dot(lam, out), z)[0])
    hess = cs.Function(function.name() + "_hess", [z, ps, c, lam], [_nonzeros(H)])
    return Derivatives(function, jac, J.sparsity(), hess, H.sparsity())


@dataclass(frozen=True)
class Chain:
    """The derivatives of a :class:`Composite` F(z) = D(z, y_1, .., y_n), y_j = A(w_j), w_j = P_j z, from
    D's and A's (outer, inner: their Derivatives) by the chain rule, SX functions of the nonzeros
    (one instance; the sparsity patterns are all they hold, no robot):

    jacobian: (jd, ja_1, .., ja_n) -> the nonzeros of F' = D' K (m, nz), K = d(z, y)/dz = [I; A'_1 P_1; ..];
    multipliers: (jd, lam (m,)) -> [mu_1; ..; mu_n] (n * na,), mu_j = D_{y_j}^T lam;
    hessian: (hd, ja_1, .., ja_n) -> the upper-triangle nonzeros of K^T H_D K (nz, nz), H_D = d2(lam^T D)/d(z, y)2
        with its D_zz, D_zy and D_yy blocks, whatever is structurally there (None: not built);
    with jd, hd the nonzeros of D's Derivatives at (z, y) and ja_j those of A's at w_j. The Hessian of
    lam^T F is K^T H_D K + sum_j P_j^T Hess(mu_j^T A)(w_j) P_j: the inner Hessians are added point by
    point, each once with the sum of its mu_j (it is linear in mu), see :meth:`BlockNLP.functions`."""

    outer: Derivatives
    inner: Derivatives
    jacobian: cs.Function
    jacobian_sparsity: cs.Sparsity
    multipliers: cs.Function | None = None
    hessian: cs.Function | None = None
    hessian_sparsity: cs.Sparsity | None = None


def chain_rule(composite: Composite, outer: Derivatives, inner: Derivatives) -> Chain:
    """The :class:`Chain` of a composite from the sparsity patterns of its outer and inner Derivatives
    (with a Hessian when both have one)."""
    (n, nw), nz, m = composite.slices.shape, composite.nz, outer.function.numel_out(0)
    name = composite.outer.name()
    jd, JD = _matrix("jd", outer.jacobian_sparsity)  # D' (m, nz + n na)
    ja, JA = zip(*[_matrix(f"ja_{j}", inner.jacobian_sparsity) for j in range(n)])  # A'(w_j) (na, nw)
    P = [cs.DM(cs.Sparsity.triplet(nw, nz, list(range(nw)), s.tolist()), 1.0) for s in composite.slices]
    K = cs.vertcat(cs.SX.eye(nz), *[cs.mtimes(A, Pj) for A, Pj in zip(JA, P)])  # d(z, y)/dz
    J = cs.mtimes(JD, K)
    jacobian = cs.Function(name + "_chain_jac", [jd, *ja], [_nonzeros(J)])
    if outer.hessian is None or inner.hessian is None:
        return Chain(outer, inner, jacobian, J.sparsity())
    lam = cs.SX.sym("lam", m)
    multipliers = cs.Function(name + "_chain_mu", [jd, lam], [cs.densify(cs.mtimes(JD[:, nz:].T, lam))])
    hd, HD = _matrix("hd", outer.hessian_sparsity)  # (its upper triangle)
    H = cs.triu(cs.mtimes([K.T, HD + cs.triu(HD, False).T, K]))
    hessian = cs.Function(name + "_chain_hess", [hd, *ja], [_nonzeros(H)])
    return Chain(outer, inner, jacobian, J.sparsity(), multipliers, hessian, H.sparsity())


def _matrix(name: str, sparsity: cs.Sparsity) -> tuple[cs.SX, cs.SX]:
    """A symbol (nnz,) and the SX matrix of ``sparsity`` holding it as its nonzeros."""
    nonzeros = cs.SX.sym(name, sparsity.nnz())
    return nonzeros, cs.SX(sparsity, nonzeros)


def _nonzeros(matrix: cs.SX) -> cs.SX:
    """The structural nonzeros of an SX matrix as a column (column-major, like its sparsity)."""
    return cs.vertcat(*matrix.nonzeros()) if matrix.nnz() else cs.SX(0, 1)


class _Points:
    """The distinct points of the instances of the composite pieces that share an inner unit (a knot is in
    two intervals, and in the defects and the bounds between the points): index (points, nw) their x
    positions; which {piece name: (instances, n)} the point that is each instance's j-th."""

    def __init__(self, pieces: list[Piece]):
        indices = [piece.x_index[:, piece.composite.slices] for piece in pieces]  # each (instances, n, nw)
        stacked = np.concatenate([index.reshape(-1, index.shape[2]) for index in indices])
        self.index, which = np.unique(stacked, axis=0, return_inverse=True)
        ends = np.cumsum([0] + [index.shape[0] * index.shape[1] for index in indices])
        self.which = {piece.name: which.ravel()[a:b].reshape(index.shape[:2])
                      for piece, index, a, b in zip(pieces, indices, ends[:-1], ends[1:])}

    def __len__(self) -> int:
        return len(self.index)

    def per_instance(self, piece: Piece, values) -> list:
        """Values at the points (rows, points) MX -> for each j, those at every instance's j-th (rows, instances)."""
        return [values[:, column.tolist()] for column in self.which[piece.name].T]

    def summed(self, piece: Piece, stacked):
        """[V_1; ..; V_n] (n * rows, instances) MX, V_j of every instance's j-th point -> their sums at the
        points (rows, points): sum_j V_j S_j, S_j (instances, points) = 1 at (i, which[i, j])."""
        which = self.which[piece.name]
        instances, n = which.shape
        rows = stacked.shape[0] // n
        return sum(cs.mtimes(stacked[j * rows:(j + 1) * rows, :],
                             cs.DM(cs.Sparsity.triplet(instances, len(self), list(range(instances)), column.tolist()),
                                   1.0)) for j, column in enumerate(which.T))


class BlockNLP:
    """An NLP in x (n_x,) and p (n_p,) assembled from mapped pieces; see the module docstring."""

    def __init__(self, n_x: int, n_p: int):
        self.n_x, self.n_p = int(n_x), int(n_p)
        self.constraints: list[Piece] = []
        self.objectives: list[Piece] = []
        self.n_g = 0

    # ---------------------------------------------------------------- declaring pieces

    def _piece(self, name, function, x_index, p_index, constants) -> Piece:
        x_index = np.atleast_2d(np.asarray(x_index, dtype=np.int64))
        p_index = np.asarray(p_index if p_index is not None else [], dtype=np.int64).ravel()
        n = x_index.shape[0]
        constants = np.zeros((n, 0)) if constants is None else np.asarray(constants, dtype=float).reshape(n, -1)
        composite = function if isinstance(function, Composite) else None
        if composite is not None:
            function = composite.inlined(composite.outer.name())
        sizes = (function.numel_in(0), function.numel_in(1), function.numel_in(2))
        if function.n_in() != 3 or sizes != (x_index.shape[1], p_index.size, constants.shape[1]):
            raise ValueError(f"piece {name}: function inputs {sizes} do not match (z, p, c) sizes "
                             f"({x_index.shape[1]}, {p_index.size}, {constants.shape[1]})")
        if x_index.shape[1] > 1 and np.any(np.diff(np.sort(x_index, axis=1), axis=1) == 0):
            raise ValueError(f"piece {name}: an instance uses a decision variable twice")
        return Piece(name, _sx_function(function), x_index, p_index, constants, composite=composite)

    def add_constraint(self, name: str, function: cs.Function | Composite, x_index, p_index=None,
                       constants=None, stage=None) -> np.ndarray:
        """Add constraint rows function(z_k, p, c_k) for every instance k; returns their rows (instances, m),
        the next ones, until :meth:`order_rows` orders the rows by ``stage`` (instances,) (default 0)."""
        piece = self._piece(name, function, x_index, p_index, constants)
        m = piece.function.numel_out(0)
        piece.rows = self.n_g + np.arange(piece.instances * m).reshape(piece.instances, m)
        piece.stage = np.zeros(piece.instances, dtype=np.int64) if stage is None else \
            np.asarray(stage, dtype=np.int64).reshape(piece.instances)
        self.n_g += piece.instances * m
        self.constraints.append(piece)
        return piece.rows

    def order_rows(self) -> None:
        """Number the constraint rows by the instances' stage keys: every instance's rows together, the
        instances in increasing key, ties in the order the pieces were added and, within a piece, of
        the instances (stable). The rows of every piece are updated (``piece.rows``, ``row_keys``)."""
        if not self.constraints:
            self.row_keys = np.zeros(0, dtype=np.int64)
            return
        keys = np.concatenate([c.stage for c in self.constraints])
        piece = np.concatenate([np.full(c.instances, i) for i, c in enumerate(self.constraints)])
        instance = np.concatenate([np.arange(c.instances) for c in self.constraints])
        size = np.concatenate([np.full(c.instances, c.rows.shape[1]) for c in self.constraints])
        order = np.lexsort((instance, piece, keys))
        start = np.empty(len(order), dtype=np.int64)
        start[order] = np.concatenate([[0], np.cumsum(size[order])[:-1]])
        first = np.cumsum([0] + [c.instances for c in self.constraints])
        for i, c in enumerate(self.constraints):
            c.rows = start[first[i]:first[i + 1], None] + np.arange(c.rows.shape[1])[None, :]
        self.row_keys = np.repeat(keys[order], size[order])

    def _stacked_order(self):
        """The row of each entry of the constraints stacked piece by piece (None when that is the identity)."""
        stacked = np.concatenate([c.rows.ravel() for c in self.constraints]) if self.constraints else np.zeros(0)
        return None if np.array_equal(stacked, np.arange(len(stacked))) else np.argsort(stacked)

    def add_objective(self, name: str, function: cs.Function | Composite, x_index, p_index=None,
                      constants=None) -> None:
        """Add the sum over instances of the scalar function(z_k, p, c_k) to the objective."""
        piece = self._piece(name, function, x_index, p_index, constants)
        if piece.function.numel_out(0) != 1:
            raise ValueError(f"objective piece {name} must be scalar")
        self.objectives.append(piece)

    # ---------------------------------------------------------------- assembly

    @property
    def pieces(self) -> list[Piece]:
        """All pieces: constraints, then objective terms."""
        return self.constraints + self.objectives

    def units(self) -> dict[str, cs.Function]:
        """The functions whose Derivatives make the NLP's: {name: function}, a piece's own under its name,
        a composite's outer under "<name>:outer" and its inner under "<inner's name>:inner", one for every
        composite with that inner function (the keys of ``blocks``; two different inner functions may not
        share a name)."""
        out = {}
        for piece in self.pieces:
            if piece.composite is None:
                out[piece.name] = piece.function
                continue
            inner, unit = piece.composite.inner, piece.composite.unit
            if out.get(unit, inner) is not inner:
                raise ValueError(f"piece {piece.name}: another composite's inner function is also named "
                                 f"{inner.name()!r}")
            out[piece.name + ":outer"], out[unit] = piece.composite.outer, inner
        return out

    def functions(self, use_map: bool = True, parallelization: str = "serial", derivatives: bool = True,
                  hessian: bool = True, blocks: dict[str, Derivatives] | None = None, inline: bool = False,
                  constraint_curvature: bool = True) -> dict:
        """CasADi functions for nlpsol: {"nlp": {x, p, f, g}} and, with ``derivatives``, "grad_f",
        "jac_g" and (with ``hessian``) "hess_lag": MX graphs of mapped pieces. constraint_curvature=False:
        "hess_lag" is lam_f times the objective's Hessian alone, the rows' curvature (lam_g) left out (a
        Gauss-Newton Hessian: for a least-squares objective sum |r_i|^2 w_i with r linear in x, as the
        effort, force and acceleration integrals at a fixed T, it is J^T W J exactly; positive semi-definite).

        blocks: {unit name (see :meth:`units`): Derivatives} to map in the derivative functions instead
        of the SX ones built here (compiled code from :mod:`pyoptc.ocp.compiled`); missing names get
        :func:`piece_derivatives`. A composite is assembled by the chain rule (:func:`chain_rule`) from
        the Derivatives of its outer and inner units, each inner unit evaluated once at the distinct
        points of all the composites that share it; inline=True differentiates each composite's inlined
        function instead (its Derivatives under the piece's name, or built). "nlp" always maps the SX
        pieces, inlined (nlpsol differentiates it itself).
        use_map=False calls each instance separately (to measure what Function.map buys)."""
        x, p = cs.MX.sym("x", self.n_x), cs.MX.sym("p", self.n_p)
        lam_f, lam_g = cs.MX.sym("lam_f"), cs.MX.sym("lam_g", self.n_g)
        empty = cs.MX(0, 1)

        def mapped(function, n: int, *args):
            """function on n instances: (outputs, n) MX (one mapped call); args (size, n) or shared (size, 1)."""
            if n == 1:
                return function(*args)
            if use_map:
                return function.map(n, parallelization)(*args)
            return cs.horzcat(*[function(*[a[:, k] if a.shape[1] == n else a for a in args]) for k in range(n)])

        def gathered(index: np.ndarray):
            """x at index (instances, k): (k, instances) MX."""
            return cs.reshape(x[index.ravel().tolist()], index.shape[1], index.shape[0])

        def inputs(piece: Piece) -> list:
            """(Z (nz, instances), P (np, 1), C (nc, instances)) of a piece."""
            P = p[piece.p_index.tolist()] if piece.p_index.size else empty
            C = cs.DM(piece.constants.T) if piece.constants.shape[1] else cs.DM(0, piece.instances)
            return [gathered(piece.x_index), P, C]

        def composite(block: Chain, piece: Piece, derivatives: bool = True):
            """A composite's arguments [(z, y), p, c] per instance and (with ``derivatives``) the nonzeros of
            A' at each instance's points [(nnz, instances)], from the inner unit's values at its points."""
            unit, args = piece.composite.unit, inputs(piece)
            args[0] = cs.vertcat(args[0], *points[unit].per_instance(piece, at_points(unit, block.inner.function)))
            return args, points[unit].per_instance(piece, at_points(unit, block.inner.jacobian)) if derivatives else None

        def at_points(unit: str, function: cs.Function, *args):
            """One of an inner unit's functions at all its points, (outputs, points) MX: one mapped call, the
            same node for every composite that shares the unit (the Hessian's multipliers: args)."""
            key = (unit, id(function))
            if key not in evaluated:
                evaluated[key] = mapped(function, len(points[unit]), gathered(points[unit].index), empty, empty, *args)
            return evaluated[key]

        def apply(what: str, block: Derivatives | Chain, piece: Piece):
            """block's function or jacobian (what) on all instances: (outputs, instances) MX."""
            n = piece.instances
            if not isinstance(block, Chain):
                return mapped(getattr(block, what), n, *inputs(piece))
            if what == "function":
                return mapped(block.outer.function, n, *composite(block, piece, derivatives=False)[0])
            args, ja = composite(block, piece)
            return mapped(block.jacobian, n, mapped(block.outer.jacobian, n, *args), *ja)

        def hessian_term(block: Derivatives | Chain, piece: Piece, lam, multipliers: dict):
            """(nonzeros (nnz, instances) MX, their upper-triangle sparsity) of d2(lam^T F)/dz2 on all instances;
            for a composite its chain part, its inner multipliers summed at the points into ``multipliers``
            {unit: (na, points) MX} (the inner Hessians are added per distinct point: linear in mu)."""
            n = piece.instances
            if not isinstance(block, Chain):
                return mapped(block.hessian, n, *inputs(piece), lam), block.hessian_sparsity
            unit = piece.composite.unit
            args, ja = composite(block, piece)
            mu = mapped(block.multipliers, n, mapped(block.outer.jacobian, n, *args), lam)  # [mu_1; ..] (n na, n)
            multipliers[unit] = multipliers.get(unit, 0) + points[unit].summed(piece, mu)
            return mapped(block.hessian, n, mapped(block.outer.hessian, n, *args, lam), *ja), block.hessian_sparsity

        order = self._stacked_order()

        def objective_and_constraints(value):
            g = cs.vertcat(*[cs.vec(value(c)) for c in self.constraints]) if self.constraints else cs.MX(0, 1)
            g = cs.densify(g)  # (a row may be structurally zero, e.g. a frame on a joint axis; IPOPT wants g dense)
            if order is not None:  # (the rows in their order, see order_rows)
                g = g[order.tolist()]
            return sum((cs.sum2(value(o)) for o in self.objectives), cs.MX(0)), g

        f, g = objective_and_constraints(lambda piece: mapped(piece.function, piece.instances, *inputs(piece)))
        out = {"nlp": {"x": x, "p": p, "f": f, "g": g}}
        if not derivatives:
            return out
        given, built = blocks or {}, {}  # (built once per function, e.g. the dynamics at knots and midpoints)

        def derivatives_of(name: str, function: cs.Function, curved: bool) -> Derivatives:
            key = (id(function), curved)
            if name not in given and key not in built:
                built[key] = piece_derivatives(function, curved)
            return given[name] if name in given else built[key]

        blocks, inner, chained = {}, {}, {}  # {piece: its block}, {inner unit: Derivatives}, {inner unit: [pieces]}
        for piece in self.pieces:
            c, curved = piece.composite, hessian and (constraint_curvature or piece.rows is None)
            if c is None or inline:
                blocks[piece.name] = derivatives_of(piece.name, piece.function, curved)
                continue
            inner[c.unit] = derivatives_of(c.unit, c.inner, curved)
            blocks[piece.name] = chain_rule(c, derivatives_of(piece.name + ":outer", c.outer, curved), inner[c.unit])
            chained.setdefault(c.unit, []).append(piece)
        points = {unit: _Points(pieces) for unit, pieces in chained.items()}
        evaluated = {}  # {(inner unit, id(function)): MX at its points}, see at_points
        # the values of f and g that come with grad_f and jac_g, from the same functions (and inner values)
        f, g = objective_and_constraints(lambda piece: apply("function", blocks[piece.name], piece))

        # constraint Jacobian: no two pieces write the same (row, column)
        rows, cols, values = [], [], []
        for c in self.constraints:
            block = blocks[c.name]
            J = apply("jacobian", block, c)  # (nnz, instances)
            r, k = _triplet(block.jacobian_sparsity)
            rows.append(c.rows[:, r].ravel())  # instance-major, like vec(J)
            cols.append(c.x_index[:, k].ravel())
            values.append(cs.vec(J))
        jac_g = self._scatter(rows, cols, values, self.n_g, self.n_x, sum_duplicates=False)

        # objective gradient
        rows, values = [], []
        for o in self.objectives:
            block = blocks[o.name]
            if block.jacobian_sparsity.nnz() == 0:
                continue
            G = apply("jacobian", block, o)
            _, k = _triplet(block.jacobian_sparsity)
            rows.append(o.x_index[:, k].ravel())
            values.append(cs.vec(G))
        grad_f = cs.densify(self._scatter(rows, [np.zeros_like(r) for r in rows], values, self.n_x, 1,
                                          sum_duplicates=True))
        out["grad_f"] = cs.Function("nlp_grad_f", [x, p], [f, grad_f], ["x", "p"], ["f", "grad_f_x"])
        out["jac_g"] = cs.Function("nlp_jac_g", [x, p], [g, jac_g], ["x", "p"], ["g", "jac_g_x"])
        if not hessian:
            return out

        # Hessian of the Lagrangian, upper triangle; duplicates summed
        rows, cols, values = [], [], []

        def add(H, sparsity: cs.Sparsity, index: np.ndarray) -> None:
            """H (nnz, k) nonzeros of upper triangles at the x positions index (k, nz)."""
            if sparsity.nnz() == 0:
                return
            r, k = _triplet(sparsity)
            gr, gc = index[:, r].ravel(), index[:, k].ravel()
            rows.append(np.minimum(gr, gc))
            cols.append(np.maximum(gr, gc))
            values.append(cs.vec(H))

        multipliers = {}  # {inner unit: the summed mu at its points}
        curved = self.constraints if constraint_curvature else []
        for piece, weight in [(c, None) for c in curved] + [(o, lam_f) for o in self.objectives]:
            block = blocks[piece.name]
            if block.hessian is None:
                raise ValueError(f"piece {piece.name}: its Derivatives have no Hessian (built with hessian=False)")
            lam = cs.reshape(lam_g[piece.rows.ravel().tolist()], piece.rows.shape[1], piece.instances) \
                if weight is None else weight
            add(*hessian_term(block, piece, lam, multipliers), piece.x_index)
        for unit, mu in multipliers.items():  # each inner Hessian once per distinct point
            add(at_points(unit, inner[unit].hessian, mu), inner[unit].hessian_sparsity, points[unit].index)
        hess_lag = self._scatter(rows, cols, values, self.n_x, self.n_x, sum_duplicates=True)
        out["hess_lag"] = cs.Function("nlp_hess_l", [x, p, lam_f, lam_g], [hess_lag],
                                      ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])
        return out

    @staticmethod
    def _scatter(rows, cols, values, n_rows, n_cols, sum_duplicates: bool):
        """Sparse MX (n_rows, n_cols) with entries ``values`` at (rows, cols); entries at the same
        position are summed when ``sum_duplicates`` (Hessian, gradient), an error otherwise (Jacobian)."""
        if not rows:
            return cs.MX(n_rows, n_cols)
        r, c = np.concatenate(rows), np.concatenate(cols)
        v = cs.vertcat(*values)
        key = c * n_rows + r  # column-major order, as CasADi stores nonzeros
        unique, position = np.unique(key, return_inverse=True)
        if not sum_duplicates and len(unique) != len(key):
            raise ValueError("two constraint pieces write the same Jacobian entry")
        ur, uc = unique % n_rows, unique // n_rows
        colind = np.concatenate([[0], np.cumsum(np.bincount(uc, minlength=n_cols))])
        sp = cs.Sparsity(n_rows, n_cols, colind.tolist(), ur.tolist())
        if len(unique) == len(key):
            order = np.argsort(position)
            return cs.MX(sp, v[order.tolist()])
        sum_matrix = cs.DM(cs.Sparsity.triplet(len(unique), len(key), position.tolist(), list(range(len(key)))),
                           np.ones(len(key)))
        return cs.MX(sp, cs.mtimes(sum_matrix, v))
