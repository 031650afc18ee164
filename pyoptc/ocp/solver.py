"""The seam between a transcribed NLP and whatever solves it: the :class:`Solver` interface and its values.

A backend implements ``Solver.solve(transcription, arguments) -> (x, Stats)``: ``arguments`` (an
:class:`Arguments`) are the NLP's numbers for one solve — the starting point x0 (the guess), the
bounds on x and g and the parameters p — and the transcription gives the rest: its CasADi NLP
(``transcription.nlp``, its derivative functions ``transcription.functions()``), its stage
structure (``transcription.stages``: the variables and constraint rows of every knot and interval,
for a structure-exploiting solver such as FATROP), and ``transcription.solver_cache``, a place to
keep what a backend builds once per NLP. The backend returns the decision vector it ended at and a
:class:`Stats`; it never raises on a failed solve (a Stats with ``success=False`` and a readable
message). IPOPT's backend is :class:`pyoptc.ocp.ipopt.IpoptSolver`.

This module must not import the problem, the transcription or the solution.
"""
from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class Arguments(Mapping):
    """The numbers of one solve of an NLP: x0 (n_x,) the starting point, lbx <= x <= ubx, lbg <= g(x, p) <=
    ubg, p the parameters; warm_start: x0 is a converged solution of the same grid (a backend may then
    start without pushing it into the interior). As a mapping: x0, lbx, ubx, lbg, ubg, p (what CasADi's
    nlpsol takes, ``solver(**arguments)``)."""

    x0: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    p: np.ndarray
    warm_start: bool = False

    _KEYS = ("x0", "lbx", "ubx", "lbg", "ubg", "p")

    def __getitem__(self, key: str) -> np.ndarray:
        if key not in self._KEYS:
            raise KeyError(key)
        return getattr(self, key)

    def __iter__(self):
        return iter(self._KEYS)

    def __len__(self) -> int:
        return len(self._KEYS)


@dataclass(frozen=True, eq=False)
class Stats(Mapping):
    """What came out of a solve besides the trajectory: success, status (the solver's word for how it
    ended), message (readable), iterations, solve_time [s] (the solver call), build_time [s] (building
    the NLP and the solver for this solve: 0 when both were reused), cost (the objective), cost_terms
    ({term: unweighted value}), cost_weights ({term: weight}); as a mapping, the solver's own statistics
    (``solver``, e.g. IPOPT's t_wall_nlp_* timings through CasADi)."""

    success: bool = False
    status: str = ""
    message: str = ""
    iterations: int = 0
    solve_time: float = 0.0
    build_time: float = 0.0
    cost: float = float("nan")
    cost_terms: dict = field(default_factory=dict)
    cost_weights: dict = field(default_factory=dict)
    solver: dict = field(default_factory=dict)

    def __getitem__(self, key):
        return self.solver[key]

    def __iter__(self):
        return iter(self.solver)

    def __len__(self) -> int:
        return len(self.solver)


class Solver(ABC):
    """A solver backend (see the module docstring)."""

    #: the backend's name ("ipopt", ...)
    name: str = ""

    @abstractmethod
    def solve(self, transcription, arguments: Arguments) -> tuple[np.ndarray, Stats]:
        """Solve the transcription's NLP from ``arguments``; returns (the decision vector it ended at
        (n_x,), all NaN when the solver itself failed; Stats with success, status, message, iterations,
        solve_time and the solver's own statistics)."""
