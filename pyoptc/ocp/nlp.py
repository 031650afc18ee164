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
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as cs
import numpy as np


@dataclass
class Piece:
    """One kind of constraint block or objective term, instantiated ``len(x_index)`` times.

    x_index (instances, nz) int: decision-vector entries feeding each instance (no repeats in a row);
    p_index (np,) int: parameter entries (shared); constants (instances, nc) float;
    rows (instances, m) int: constraint rows of each instance (constraints only)."""

    name: str
    function: cs.Function
    x_index: np.ndarray
    p_index: np.ndarray
    constants: np.ndarray
    rows: np.ndarray | None = None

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


def _nonzeros(matrix: cs.SX) -> cs.SX:
    """The structural nonzeros of an SX matrix as a column (column-major, like its sparsity)."""
    return cs.vertcat(*matrix.nonzeros()) if matrix.nnz() else cs.SX(0, 1)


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
        sizes = (function.numel_in(0), function.numel_in(1), function.numel_in(2))
        if function.n_in() != 3 or sizes != (x_index.shape[1], p_index.size, constants.shape[1]):
            raise ValueError(f"piece {name}: function inputs {sizes} do not match (z, p, c) sizes "
                             f"({x_index.shape[1]}, {p_index.size}, {constants.shape[1]})")
        if x_index.shape[1] > 1 and np.any(np.diff(np.sort(x_index, axis=1), axis=1) == 0):
            raise ValueError(f"piece {name}: an instance uses a decision variable twice")
        return Piece(name, _sx_function(function), x_index, p_index, constants)

    def add_constraint(self, name: str, function: cs.Function, x_index, p_index=None, constants=None) -> np.ndarray:
        """Add constraint rows function(z_k, p, c_k) for every instance k; returns their rows (instances, m)."""
        piece = self._piece(name, function, x_index, p_index, constants)
        m = piece.function.numel_out(0)
        piece.rows = self.n_g + np.arange(piece.instances * m).reshape(piece.instances, m)
        self.n_g += piece.instances * m
        self.constraints.append(piece)
        return piece.rows

    def add_objective(self, name: str, function: cs.Function, x_index, p_index=None, constants=None) -> None:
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

    def functions(self, use_map: bool = True, parallelization: str = "serial", derivatives: bool = True,
                  hessian: bool = True, blocks: dict[str, Derivatives] | None = None) -> dict:
        """CasADi functions for nlpsol: {"nlp": {x, p, f, g}} and, with ``derivatives``, "grad_f",
        "jac_g" and (with ``hessian``) "hess_lag": MX graphs of mapped pieces.

        blocks: {piece name: Derivatives} to map in the derivative functions instead of the SX ones
        built here (compiled code from :mod:`pyoptc.ocp.compiled`); missing names get
        :func:`piece_derivatives`. "nlp" always maps the SX pieces (nlpsol differentiates it itself).
        use_map=False calls each instance separately (to measure what Function.map buys)."""
        x, p = cs.MX.sym("x", self.n_x), cs.MX.sym("p", self.n_p)
        lam_f, lam_g = cs.MX.sym("lam_f"), cs.MX.sym("lam_g", self.n_g)

        def apply(function, piece: Piece, *extra):
            """function on all instances: (outputs, instances) MX (one mapped call)."""
            nz, n = piece.x_index.shape[1], piece.instances
            Z = cs.reshape(x[piece.x_index.ravel().tolist()], nz, n)
            P = p[piece.p_index.tolist()] if piece.p_index.size else cs.MX(0, 1)
            C = cs.DM(piece.constants.T) if piece.constants.shape[1] else cs.DM(0, n)
            args = [Z, P, C, *extra]
            if n == 1:
                return function(*args)
            if use_map:
                return function.map(n, parallelization)(*args)
            return cs.horzcat(*[function(*[a[:, k] if a.shape[1] == n else a for a in args]) for k in range(n)])

        def objective_and_constraints(function_of):
            g = cs.vertcat(*[cs.vec(apply(function_of(c), c)) for c in self.constraints]) \
                if self.constraints else cs.MX(0, 1)
            g = cs.densify(g)  # (a row may be structurally zero, e.g. a frame on a joint axis; IPOPT wants g dense)
            return sum((cs.sum2(apply(function_of(o), o)) for o in self.objectives), cs.MX(0)), g

        f, g = objective_and_constraints(lambda piece: piece.function)
        out = {"nlp": {"x": x, "p": p, "f": f, "g": g}}
        if not derivatives:
            return out
        given, built = blocks or {}, {}  # (built once per function, e.g. the dynamics at knots and midpoints)
        for piece in self.pieces:
            if piece.name not in given and id(piece.function) not in built:
                built[id(piece.function)] = piece_derivatives(piece.function, hessian)
        blocks = {piece.name: given.get(piece.name) or built[id(piece.function)] for piece in self.pieces}
        if given:  # the values of f and g that come with grad_f and jac_g, from the given functions too
            f, g = objective_and_constraints(lambda piece: blocks[piece.name].function)

        # constraint Jacobian: no two pieces write the same (row, column)
        rows, cols, values = [], [], []
        for c in self.constraints:
            block = blocks[c.name]
            J = apply(block.jacobian, c)  # (nnz, instances)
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
            G = apply(block.jacobian, o)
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
        for piece, weight in [(c, None) for c in self.constraints] + [(o, lam_f) for o in self.objectives]:
            block = blocks[piece.name]
            if block.hessian is None:
                raise ValueError(f"piece {piece.name}: its Derivatives have no Hessian (built with hessian=False)")
            if block.hessian_sparsity.nnz() == 0:
                continue
            lam = cs.reshape(lam_g[piece.rows.ravel().tolist()], piece.rows.shape[1], piece.instances) \
                if weight is None else weight
            H = apply(block.hessian, piece, lam)
            r, k = _triplet(block.hessian_sparsity)
            gr, gc = piece.x_index[:, r].ravel(), piece.x_index[:, k].ravel()
            rows.append(np.minimum(gr, gc))
            cols.append(np.maximum(gr, gc))
            values.append(cs.vec(H))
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
