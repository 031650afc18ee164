"""Named blocks of a vector, and the stage structure of a transcribed NLP.

:class:`IndexMap` names the blocks of the decision vector and of the constraint rows. A *stage* k is
what a banded (Riccati-like) solver such as FATROP treats as one step: knot k's variables, then the
variables of interval k (its interior collocation points and the contacts' slacks), and the
constraint rows that involve only them — or, for the rows that tie interval k to knot k + 1 (the
defects, the bounds between the points, a waypoint inside the interval, a hold between consecutive
knots), stage k as well, after its point rows. :meth:`StagePlaces.keys` gives every constraint instance
its place in that order and :meth:`StagePlaces.stages` lists each stage's states, controls, rows and
dynamics rows (:class:`Stage`). The final time T belongs to no stage. This module must not import
anything else of :mod:`pyoptc.ocp`: it knows no problem, no robot and no particular method (it asks the
method object for its point groups).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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


@dataclass(frozen=True)
class Stage:
    """Stage k of a transcription: states (q_k, v_k) and controls (knot k's other variables, then interval
    k's interior points and slacks) as decision-vector positions, constraints its rows of g in order,
    dynamics those of them that are interval k's defects (taking knot k + 1's states too; none at k = N)."""

    k: int
    states: np.ndarray
    controls: np.ndarray
    constraints: np.ndarray
    dynamics: np.ndarray


class StagePlaces:
    """Where every decision variable of a transcription is in the stage order: ``stage`` (n_x,) — knot k's
    variables and interval k's stage k, T -1 — and ``slot`` (n_x,) — 0 for the knot's, j for interval k's
    j-th interior point's, G (the number of point groups) for its slacks; ``width`` = G + 1 slots per stage."""

    def __init__(self, w: IndexMap, method):
        groups = len(method.groups)
        self.N, self.width = method.N, groups + 1
        self.stage, self.slot = np.full(w.size, -1), np.zeros(w.size, dtype=np.int64)
        for name in w.names():
            if name == "T":
                continue
            blocks = w[name]
            group = groups if name.startswith("slack_") else next(
                (j for j, (suffix, _) in enumerate(method.groups) if j and name.endswith(suffix)), 0)
            self.stage[blocks] = np.arange(len(blocks))[:, None]
            self.slot[blocks] = group

    def keys(self, x_index) -> np.ndarray:
        """Sort keys (instances,) of constraint instances x_index (instances, nz): k width + slot for an
        instance within stage k (slot: the latest point group it involves), k width + G for one that ties
        stage k to k + 1 (after the stage's points), (N + 1) width for one of T alone."""
        x_index = np.atleast_2d(np.asarray(x_index, dtype=np.int64))
        s = self.stage[x_index]
        high = s.max(axis=1)
        low = np.where(s >= 0, s, np.iinfo(np.int64).max).min(axis=1)
        within = np.where(s == high[:, None], self.slot[x_index], -1).max(axis=1)
        out = np.where(high == low, high * self.width + within, low * self.width + self.width - 1)
        return np.where(high < 0, (self.N + 1) * self.width, out)

    def stages(self, w: IndexMap, g: IndexMap, row_keys: np.ndarray) -> list[Stage]:
        """The N + 1 stages, the rows ``g`` numbered by BlockNLP.order_rows with :meth:`keys` (row_keys)."""
        count = self.N + 1
        by_stage = np.argsort(self.stage, kind="stable")  # (T first: stage -1)
        variables = np.split(by_stage, np.cumsum(np.bincount(self.stage + 1, minlength=count + 1)))[1:count + 1]
        per_stage = np.bincount(row_keys // self.width, minlength=count)
        rows = np.split(np.arange(len(row_keys)), np.cumsum(per_stage))[:count]
        states = np.hstack([w["q"], w["v"]])
        defects = [name for name in g.names() if name.startswith("defect_")]
        dynamics = np.sort(np.hstack([g[name] for name in defects]), axis=1) if defects else np.zeros((self.N, 0), int)
        is_state = np.zeros(len(self.stage), dtype=bool)
        is_state[states.ravel()] = True
        return [Stage(k, states[k], variables[k][~is_state[variables[k]]], rows[k],
                      dynamics[k] if k < self.N else np.zeros(0, dtype=np.int64)) for k in range(count)]
