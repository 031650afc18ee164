"""Named blocks of a vector, and the stage structure of a transcribed NLP.

:class:`IndexMap` names the blocks of the decision vector and of the constraint rows. A *stage* k is
what a banded (Riccati-like) solver such as FATROP treats as one step: knot k's variables, then the
variables of interval k (its interior collocation points and the contacts' slacks), and the
constraint rows that involve only them — or, for the rows that tie interval k to knot k + 1 (the
defects, the bounds between the points, a waypoint inside the interval, a hold between consecutive
knots), stage k as well, after its point rows. :func:`stage_keys` gives every constraint instance
its place in that order and :func:`stages_of` lists each stage's states, controls, rows and dynamics
rows (:class:`Stage`). The final time T belongs to no stage. This module must not import anything
else of :mod:`pyoptc.ocp`: it knows no problem, no robot and no particular method (it asks the method
object for its point groups).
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


def _variable_places(w: IndexMap, method) -> tuple[np.ndarray, np.ndarray]:
    """(stage (n_x,), slot (n_x,)) of every decision variable: knot k's variables stage k slot 0, those of
    interval k's j-th interior point stage k slot j, its slacks stage k slot G (G = number of point groups);
    T stage -1."""
    groups = len(method.groups)
    stage, slot = np.full(w.size, -1), np.zeros(w.size, dtype=np.int64)
    for name in w.names():
        if name == "T":
            continue
        blocks = w[name]
        group = groups if name.startswith("slack_") else next(
            (j for j, (suffix, _) in enumerate(method.groups) if j and name.endswith(suffix)), 0)
        stage[blocks] = np.arange(len(blocks))[:, None]
        slot[blocks] = group
    return stage, slot


def stage_keys(w: IndexMap, method):
    """A function x_index (instances, nz) -> (instances,) sort keys of constraint instances: k (G + 1) + slot
    for an instance within stage k (slot: the latest point group it involves), k (G + 1) + G for one that
    ties stage k to k + 1 (after the stage's points), N + 1 stages for one of T alone."""
    stage, slot = _variable_places(w, method)
    width = len(method.groups) + 1

    def keys(x_index) -> np.ndarray:
        x_index = np.atleast_2d(np.asarray(x_index, dtype=np.int64))
        s = stage[x_index]
        high = s.max(axis=1)
        low = np.where(s >= 0, s, np.iinfo(np.int64).max).min(axis=1)
        within = np.where(s == high[:, None], slot[x_index], -1).max(axis=1)
        out = np.where(high == low, high * width + within, low * width + width - 1)
        return np.where(high < 0, (method.N + 1) * width, out)

    return keys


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


def stages_of(w: IndexMap, g: IndexMap, block, method) -> list[Stage]:
    """The N + 1 stages of a transcription (decision vector ``w``, rows ``g`` of ``block``, ordered by
    BlockNLP.order_rows with :func:`stage_keys`)."""
    stage, _ = _variable_places(w, method)
    width = len(method.groups) + 1
    row_stage = block.row_keys // width
    defects = [name for name in g.names() if name.startswith("defect_")]
    out = []
    for k in range(method.N + 1):
        states = np.concatenate([w["q"][k], w["v"][k]])
        variables = np.flatnonzero(stage == k)
        dynamics = np.sort(np.concatenate([g[name][k] for name in defects])) if k < method.N and defects \
            else np.zeros(0, dtype=np.int64)
        out.append(Stage(k, states, np.setdiff1d(variables, states), np.flatnonzero(row_stage == k), dynamics))
    return out
