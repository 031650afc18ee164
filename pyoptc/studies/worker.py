"""What a worker runs for one problem of a study: ``solve_one`` (solve, verify with the C++ core,
and return a :class:`Result`, exceptions turned into an "error" result), with a per-process cache of
the CasADi dynamics of each robot and of the transcription of each problem structure on it (at most
32, least recently used dropped first), so that later problems of the same robot and structure
only change numbers. Runs on the worker: it must not write files or know about the folder or the
loop that schedules it.
"""
from __future__ import annotations

import hashlib
import os
import pickle
import socket
import time
import traceback
import warnings
from collections import OrderedDict
from dataclasses import dataclass, field

from ..ocp.diagnosis import before_solve
from ..ocp.dynamics import RobotDynamics
from ..ocp.problem import Problem
from ..ocp.solution import Solution

ERROR = "error"
WORKER_DIED = "worker_died"
#: Columns of results.csv before the swept parameters.
COLUMNS = ("id", "status", "success", "cost", "iterations", "solve_time", "build_time", "wall_time", "rnea_defect",
           "rollout_q_error", "rollout_v_error", "collocation_error", "bound_violation", "boundary_error", "worker",
           "error", "finished", "problem_hash")
_NAN = float("nan")


@dataclass
class Result:
    """One problem's outcome.

    id; status (IPOPT's return status, "error" or "worker_died"); success; cost (nan unless solved
    or failed with a finite iterate); solution (a :class:`pyoptc.ocp.Solution`, or None after an
    error); error (None on success; IPOPT's message, or the traceback); iterations; solve_time [s]
    (IPOPT); build_time [s] (NLP and solver built for this problem: 0 when the worker's cache had
    them); wall_time [s] (on the worker, everything); verification (residuals of Solution.verify,
    see COLUMNS); params (the swept parameters given to solve_many); worker ("host:pid"); warnings (the
    distinct texts of the warnings the worker's solve issued, which solve_many shows once each)."""

    id: str
    status: str
    success: bool
    cost: float = _NAN
    solution: Solution | None = None
    error: str | None = None
    iterations: int = 0
    solve_time: float = _NAN
    build_time: float = _NAN
    wall_time: float = _NAN
    verification: dict = field(default_factory=dict)
    params: dict = field(default_factory=dict)
    worker: str = ""
    warnings: list = field(default_factory=list)

    def row(self) -> dict:
        """The row of results.csv (without finished / problem_hash, added when written)."""
        return {"id": self.id, "status": self.status, "success": self.success, "cost": self.cost,
                "iterations": self.iterations, "solve_time": self.solve_time, "build_time": self.build_time,
                "wall_time": self.wall_time, **{k: self.verification.get(k, _NAN) for k in COLUMNS[8:14]},
                "worker": self.worker, "error": self.error or "", "params": dict(self.params)}


# =============================================================================== worker side

class _Cache:
    """Per-process cache: robot key -> RobotDynamics; (robot, discretization, structure, options) -> Transcription."""

    def __init__(self, size: int = 32):  # (a Panda transcription with N = 20 holds ~7 MB)
        self.size = size
        self.dynamics: OrderedDict = OrderedDict()
        self.transcriptions: OrderedDict = OrderedDict()

    def _get(self, table: OrderedDict, key, build):
        if key in table:
            table.move_to_end(key)
            return table[key]
        value = table[key] = build()
        while len(table) > self.size:
            table.popitem(last=False)
        return value

    def solve(self, problem: Problem) -> Solution:
        """problem.solve(), reusing what an earlier problem of the same robot (and structure) built."""
        robot = hashlib.sha1(pickle.dumps(problem.reduced_model.to_state())).hexdigest()
        dynamics = self._get(self.dynamics, robot, lambda: RobotDynamics.from_model(problem.reduced_model))
        spec = problem.spec()  # (checks and diagnosis; the rest reads only this value)
        for text in before_solve(spec):  # (as Problem.solve warns them)
            warnings.warn(text, UserWarning, stacklevel=2)
        ipopt, options = spec.options()  # (as Problem.solve uses them)
        if spec.custom_costs or spec.path_constraints:  # (their functions are per problem object)
            return problem.transcribe(casadi_dynamics=dynamics, **options).solve(spec, ipopt_options=ipopt)
        key = (robot, problem.discretization(), spec.structure, repr(sorted(options.items())))
        transcription = self._get(self.transcriptions, key,
                                  lambda: problem.transcribe(casadi_dynamics=dynamics, **options))
        return transcription.solve(spec, ipopt_options=ipopt)


_CACHE = _Cache()


def clear_cache() -> None:
    """Empty this process's cache of dynamics and transcriptions (see the module docstring)."""
    _CACHE.dynamics.clear()
    _CACHE.transcriptions.clear()


def _residuals(solution: Solution) -> dict:
    """The verification residuals of a solution with a finite trajectory (nan where it has none)."""
    try:
        v = solution.verify()
    except Exception:  # a non-finite iterate: nothing to verify
        return {}
    return {"rnea_defect": v.rnea_defect, "rollout_q_error": v.rollout_q_error, "rollout_v_error": v.rollout_v_error,
            "collocation_error": float(v.collocation_error.sum()),
            "bound_violation": max(v.bound_violation.values(), default=0.0),
            "boundary_error": max(v.boundary_error.values(), default=0.0)}


def solve_one(id: str, problem: Problem, verify: bool = True, cache: bool = True) -> Result:
    """Solve one problem on this process (what a worker runs); exceptions become an "error" Result."""
    started = time.perf_counter()
    worker = f"{socket.gethostname()}:{os.getpid()}"
    with warnings.catch_warnings(record=True) as caught:  # (sent back with the result: shown once by the caller)
        warnings.simplefilter("always")
        try:
            solution = _CACHE.solve(problem) if cache else problem.solve()
            if solution.status == "User_Requested_Stop":  # Ctrl-C inside IPOPT: interrupted, not a result to record
                raise KeyboardInterrupt(f"problem {id} interrupted")
            residuals = _residuals(solution) if verify else {}
        except Exception as error:
            solution, failure = None, error
    texts = list(dict.fromkeys(str(w.message) for w in caught))
    if solution is None:
        return Result(id, ERROR, False, error=f"{type(failure).__name__}: {failure}\n"
                      f"{''.join(traceback.format_exception(failure))}", wall_time=time.perf_counter() - started,
                      worker=worker, warnings=texts)
    return Result(id, solution.status, solution.success, cost=solution.cost, solution=solution,
                  error=None if solution.success else solution.message, iterations=solution.iterations,
                  solve_time=solution.solve_time, build_time=solution.build_time,
                  wall_time=time.perf_counter() - started, verification=residuals, worker=worker, warnings=texts)
