"""A transcribed NLP in the form a Riccati (optimal-control) solver takes: x_{k+1} = F(x_k, u_k) stage by stage.

FATROP (and any solver of the same family: a Riccati recursion over the stages instead of a sparse LDL of the
whole KKT system) wants the decision vector as [x_0, u_0, x_1, u_1, .., x_N, u_N], every constraint row a
function of one stage's (x_k, u_k) — except the gap-closing rows x_{k+1} - F(x_k, u_k) = 0, the only rows
that reach into the next stage, through x_{k+1} and with an identity there — and the Hessian of the
Lagrangian block-diagonal by stage. A collocation NLP is banded but not of that form: a defect ties knot
k + 1's q, v and a implicitly, a hold row ties two knots' configurations, the torque-rate cost two knots'
torques, and the horizon T enters every interval.

:func:`stagewise` rewrites it without touching a piece function: the variables of knot k + 1 that some row
or cost of stage k depends on (found from each piece's Jacobian sparsity) are the *states* x_{k+1} (the
same kinds of variables at every stage, so x has one meaning: q, v, a of the inverse form's defects), stage
k gets a copy of them as controls (u_k = its own other variables, then the copy), its rows and costs read
the copy instead of knot k + 1, and the gap-closing rows are x_{k+1} - copy_k = 0. T becomes a state of
every stage, T_{k+1} - T_k = 0, the rows of interval k reading T_k. The result is the same NLP with more
variables and rows (its solution, decoded by :meth:`StageNLP.decode`, is the original's) and the same piece
functions mapped over remapped indices (:class:`pyoptc.ocp.nlp.BlockNLP`, the same SX pieces as the IPOPT
form's). Rows of a stage keep their order: the stage's gap-closing rows first (FATROP's x_{k+1} - F(x_k, u_k)
with the identity on x_{k+1}), then its own.

Why copies rather than writing each method's step explicitly (q_{k+1} = q_k + h/6 (...)): every piece
of every method (defects, holds, bounds between the points, waypoints inside an interval, the torque-rate
cost) works unchanged, and a method whose defects are already explicit (multiple shooting) costs the
same nx. The price is nu larger by nx per stage.

This module must not import the problem, the transcription or the solution: it reads a BlockNLP, the
variables' names (an IndexMap) and their stages (:class:`pyoptc.ocp.stages.StagePlaces`).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as cs
import numpy as np

from .nlp import BlockNLP, sx_piece
from .solver import Arguments


@dataclass
class StageNLP:
    """The stage form of an NLP (see the module docstring).

    block: the BlockNLP in y (n_y,) with rows h (n_h,); N, nx, nu, ng: FATROP's structure (nx, nu, ng of
    length N + 1: the stage's states, controls, and rows other than the gap-closing ones);
    source (n_y,): the original variable each y entry stands for (its copy's, for a copy; T for every T_k);
    bounded (n_y,): whether y carries its source's bounds (an original variable's own entry, and T_0);
    position (n_x,): the y entry of each original variable (T: T_0); row (n_g,): the h row of each original
    row; gap (n_h,) bool: the gap-closing rows."""

    block: BlockNLP
    N: int
    nx: list
    nu: list
    ng: list
    source: np.ndarray
    bounded: np.ndarray
    position: np.ndarray
    row: np.ndarray
    gap: np.ndarray

    def arguments(self, arguments: Arguments) -> Arguments:
        """The original NLP's numbers in y and h: x0 and bounds taken from each entry's source (a copy and
        T_k for k > 0 unbounded: the gap rows hold them), the original rows' bounds at their new rows, the
        gap rows = 0."""
        x0 = np.asarray(arguments.x0, dtype=float)[self.source]
        lby = np.where(self.bounded, arguments.lbx[self.source], -np.inf)
        uby = np.where(self.bounded, arguments.ubx[self.source], np.inf)
        lbh, ubh = np.zeros(self.block.n_g), np.zeros(self.block.n_g)
        lbh[self.row], ubh[self.row] = arguments.lbg, arguments.ubg
        return Arguments(x0, lby, uby, lbh, ubh, np.asarray(arguments.p, dtype=float), arguments.warm_start)

    def decode(self, y: np.ndarray) -> np.ndarray:
        """The original decision vector (n_x,) of y (n_y,)."""
        return np.asarray(y, dtype=float).ravel()[self.position]


def _dependent_columns(function: cs.Function) -> np.ndarray:
    """The entries of z (a piece's first input) its output depends on, structurally."""
    return np.unique(np.asarray(function.sparsity_jac(0, 0).get_col(), dtype=np.int64))


def _kinds(w_index, n_x: int) -> np.ndarray:
    """(n_x,) an id per variable of what it is — the same id for q[3] at every knot —, -1 for T."""
    kind, names = np.full(n_x, -1), {}
    for name in w_index.names():
        blocks = w_index[name]
        for offset in range(blocks.shape[1]):
            kind[blocks[:, offset]] = names.setdefault((name, offset), len(names))
    return kind


def stagewise(block: BlockNLP, w_index, places) -> StageNLP:
    """The stage form (:class:`StageNLP`) of ``block``, an NLP in x laid out by ``w_index`` (an IndexMap with a
    "T" block) whose variables are at the stages ``places.stage`` (n_x,) (T: -1; places: a StagePlaces).
    ValueError if a row or a cost depends on variables of stages that are not consecutive."""
    N, stage, n_x = places.N, np.asarray(places.stage), block.n_x
    T = int(w_index["T"][0, 0])
    kind = _kinds(w_index, n_x)
    pieces = [(piece, _dependent_columns(piece.function)) for piece in block.pieces]

    # each instance's home stage: the earliest stage it depends on (a row of T alone: the last)
    homes = []
    for piece, columns in pieces:
        s = stage[piece.x_index[:, columns]] if columns.size else np.full((piece.instances, 1), -1)
        low = np.where(s >= 0, s, N + 1).min(axis=1)
        high = s.max(axis=1)
        bad = np.flatnonzero((high >= 0) & (high > low + 1))
        if bad.size:
            raise ValueError(f"the piece {piece.name!r} ties stages {low[bad[0]]} to {high[bad[0]]}: a stage-wise "
                             "solver needs every row and cost within one stage or two consecutive ones")
        homes.append(np.where(high < 0, N, low))

    # the states: the kinds of variables that a row or cost of the stage before depends on, and T
    crossing = set()
    for (piece, columns), home in zip(pieces, homes):
        if columns.size:
            referenced = piece.x_index[:, columns]
            ahead = stage[referenced] == home[:, None] + 1
            crossing.update(kind[referenced[ahead]].tolist())
    variables = [np.flatnonzero(stage == k) for k in range(N + 1)]
    states = [v[np.isin(kind[v], list(crossing))] for v in variables]
    states = [s[np.argsort(kind[s], kind="stable")] for s in states]  # (the kinds' order at every stage)

    # y, stage by stage: [x_k = (states, T_k), u_k = (own other variables, copy of x_{k+1}'s states)]
    source, bounded, position = [], [], np.full(n_x, -1)
    t_entry, copy = [], np.full(n_x, -1)  # y of T_k; y of the copy (in stage k) of a state of stage k + 1
    nx, nu = [], []
    for k in range(N + 1):
        own = variables[k][~np.isin(variables[k], states[k])]
        start = len(source)
        for v in states[k]:
            position[v] = len(source)
            source.append(v), bounded.append(True)
        t_entry.append(len(source))
        source.append(T), bounded.append(k == 0)
        for v in own:
            position[v] = len(source)
            source.append(v), bounded.append(True)
        if k < N:
            for v in states[k + 1]:
                copy[v] = len(source)
                source.append(v), bounded.append(False)
        nx.append(len(states[k]) + 1)
        nu.append(len(source) - start - nx[-1])
    position[T] = t_entry[0]
    source, bounded, t_entry = np.array(source, dtype=np.int64), np.array(bounded, dtype=bool), np.array(t_entry)

    def remapped(piece, columns, home) -> np.ndarray:
        """The piece's x_index in y: a dependent entry of stage home + 1 read from home's copy, T from T_home
        (the other entries, which no derivative reaches, left at their own places)."""
        y = position[piece.x_index]
        x = piece.x_index[:, columns]
        ahead = stage[x] == home[:, None] + 1
        y[:, columns] = np.where(x == T, t_entry[home][:, None], np.where(ahead, copy[x], y[:, columns]))
        return y

    out = BlockNLP(len(source), block.n_p)
    new_rows = []
    for (piece, columns), home in zip(pieces, homes):
        function = piece.composite if piece.composite is not None else piece.function
        index = remapped(piece, columns, home)
        if piece.rows is None:
            out.add_objective(piece.name, function, index, piece.p_index, piece.constants)
        else:
            out.add_constraint(piece.name, function, index, piece.p_index, piece.constants, stage=2 * home + 1)
            new_rows.append(piece)
    # gap-closing rows x_{k+1} - (copy_k, T_k), one piece per size of x
    links = {}
    for k in range(N):
        nexts = np.r_[position[states[k + 1]], t_entry[k + 1]]
        sources = np.r_[copy[states[k + 1]], t_entry[k]]
        links.setdefault(len(nexts), []).append((k, np.r_[nexts, sources]))
    gap_pieces = []
    for size, instances in links.items():
        z = cs.SX.sym("z", 2 * size)
        function = sx_piece(f"stage_link_{size}", z, z[:size] - z[size:])
        out.add_constraint(f"stage_link_{size}", function, np.array([x for _, x in instances]),
                           stage=np.array([2 * k for k, _ in instances]))
        gap_pieces.append(out.constraints[-1])
    out.order_rows()
    row = np.empty(block.n_g, dtype=np.int64)
    for old, new in zip(new_rows, out.constraints):
        row[old.rows.ravel()] = new.rows.ravel()
    gap = np.zeros(out.n_g, dtype=bool)
    for piece in gap_pieces:
        gap[piece.rows.ravel()] = True
    keys = out.row_keys
    ng = [int(np.sum((keys == 2 * k + 1))) for k in range(N + 1)]
    return StageNLP(out, N, nx, nu, ng, source, bounded, position, row, gap)
