"""FATROP as the OCP's solver backend: :class:`FatropSolver`, its options and their check, its statuses in words.

FATROP (Vanroye, Sathya, De Schutter & Decré, "FATROP: A Fast Constrained Optimal Control Problem Solver
for Robot Trajectory Optimization and Control", IROS 2023) is an interior-point method of IPOPT's family
(filter line search, restoration phase) whose linear algebra is a Riccati recursion over the stages of an
optimal-control problem instead of a sparse LDL factorization of the whole KKT system: its cost grows with
N (nx + nu)^3 instead of with the fill-in of a general sparse factorization. CasADi ships it as the nlpsol
plugin "fatrop"; it is given the stage structure explicitly (``structure_detection="manual"`` with N, nx,
nu, ng per stage), from the transcription's stage form (:func:`pyoptc.ocp.stagewise.stagewise`, built once
per NLP and kept in its solver_cache). CasADi's plugin takes no derivative functions (IPOPT's takes
pyoptc's per-piece blocks): it differentiates the stage form's graph of mapped pieces itself, so FATROP
runs with the exact Hessian and uncompiled pieces only (anything else is refused, naming IPOPT). The
result is decoded back to the transcription's decision vector. Measured slower than IPOPT on every problem
class tried (docs/speed.md), so IPOPT is the default.

Options: DEFAULT_FATROP_OPTIONS under the user's; WARM_START_OPTIONS from a converged solution of the
same grid. FATROP rejects an unknown option only when it solves, so a given option is tried once per
process on a one-stage problem (about 1 ms) and refused before the solve with FATROP's words. This module
must not import the problem, the transcription or the solution.
"""
from __future__ import annotations

import contextlib
import io
import threading
import time

import casadi as cs
import numpy as np

from .solver import Solver, Stats
from .stagewise import StageNLP, stagewise

_LOCK = threading.Lock()

#: FATROP options used unless overridden (the tolerances of IpoptSolver's defaults).
DEFAULT_FATROP_OPTIONS = {"tol": 1e-8, "constr_viol_tol": 1e-8, "max_iter": 1000}

#: From a converged solution of the same grid: a small barrier, the point left where it is.
WARM_START_OPTIONS = {"mu_init": 1e-7, "bound_push": 1e-10, "bound_frac": 1e-10}

#: FATROP's return flags (its IpSolverReturnFlag) -> (status, what it means for the user).
RETURN_FLAGS = {
    0: ("Success", "optimal solution found"),
    1: ("Maximum_Iterations_Exceeded", "FATROP stopped at its iteration limit (max_iter) before converging"),
    2: ("Solved_To_Acceptable_Level", "solved to FATROP's acceptable tolerance only (less accurate than requested)"),
    3: ("Infeasible_Problem_Detected", "FATROP found the constraints locally infeasible: no motion satisfies the "
                                       "boundary conditions, bounds and dynamics from this start"),
    4: ("Line_Search_Failed", "FATROP's line search (and restoration phase) failed: the problem is probably "
                              "infeasible (or badly scaled)"),
    5: ("Error_In_Step_Computation", "FATROP could not compute a step (singular KKT system)"),
}

_CHECKED: dict = {}


def check_options(given: dict) -> None:
    """ValueError naming the first entry of ``given`` ({FATROP option: value}) that FATROP refuses (each name
    and value tried once per process on a one-stage problem)."""
    if not isinstance(given, dict):
        raise ValueError(f"fatrop options must be a dict {{option: value}}, got {type(given).__name__}")
    for name, value in given.items():
        key = (name, repr(value))
        if key not in _CHECKED:
            _CHECKED[key] = _refusal(name, value)
        if _CHECKED[key]:
            raise ValueError(f"FATROP refused its option {name!r} = {value!r}: {_CHECKED[key]}")


def _refusal(name: str, value) -> str:
    """FATROP's complaint about one option ("" if it takes it)."""
    if not isinstance(name, str) or isinstance(value, (dict, list, tuple)) or value is None:
        return "options are names with a number, a boolean or a string"
    x, u, x1 = cs.SX.sym("x"), cs.SX.sym("u"), cs.SX.sym("x1")
    nlp = {"x": cs.vertcat(x, u, x1), "f": u * u + (x1 - 1) ** 2, "g": x1 - x - u}
    options = {"structure_detection": "manual", "N": 1, "nx": [1, 1], "nu": [1, 0], "ng": [0, 0],
               "print_time": False, "error_on_fail": False, "fatrop": {"print_level": 0, name: value}}
    try:
        with _LOCK, contextlib.redirect_stdout(io.StringIO()):
            cs.nlpsol("fatrop_option_check", "fatrop", nlp, options)(x0=0, lbx=[0, -np.inf, -np.inf],
                                                                    ubx=[0, np.inf, np.inf], lbg=0, ubg=0)
    except RuntimeError as exc:
        return str(exc).strip().splitlines()[-1].split(": ", 1)[-1]
    return ""


class FatropSolver(Solver):
    """FATROP through CasADi's nlpsol on the transcription's stage form (see the module docstring).

    options: FATROP options over DEFAULT_FATROP_OPTIONS (checked here: ValueError naming a refused one);
    verbose: FATROP's iteration log and CasADi's timings printed."""

    name = "fatrop"

    def __init__(self, options: dict | None = None, verbose: bool = False):
        if options:
            check_options(options)
        self.given, self.verbose = dict(options or {}), bool(verbose)

    def options(self, warm_start: bool = False) -> dict:
        """The FATROP options of a solve: the defaults, the warm-start ones for a warm start, then the given ones."""
        options = {**DEFAULT_FATROP_OPTIONS, "print_level": 5 if self.verbose else 0}
        return {**options, **(WARM_START_OPTIONS if warm_start else {}), **self.given}

    @staticmethod
    def stage_nlp(transcription) -> StageNLP:
        """The transcription's stage form (built once, kept in its solver_cache; its seconds are counted in the
        transcription's next build_time)."""
        if "stagewise" not in transcription.solver_cache:
            started = time.perf_counter()
            try:
                staged = stagewise(transcription.block, transcription.w_index, transcription.places)
            except ValueError as exc:
                raise ValueError(f"FATROP cannot take this NLP: {exc}; use solver='ipopt'") from None
            transcription.solver_cache["stagewise"] = staged
            transcription.add_build_time(time.perf_counter() - started)
        return transcription.solver_cache["stagewise"]

    def nlpsol(self, transcription, warm_start: bool = False) -> cs.Function:
        """The nlpsol for these options on the transcription's stage form (created once per NLP and option set);
        ValueError for an NLP FATROP cannot take (another Hessian than the exact one, compiled blocks, rows
        beyond consecutive stages)."""
        if transcription.hessian != "exact":
            raise ValueError(f"FATROP takes the exact Hessian only, not hessian={transcription.hessian!r} (CasADi's FATROP "
                             "plugin differentiates the NLP itself): use hessian='exact', or solver='ipopt'")
        if transcription.compile:
            raise ValueError("compile=True compiles pyoptc's derivative blocks, which CasADi's FATROP plugin cannot take "
                             "(it differentiates the NLP itself): use compile=False with FATROP, or solver='ipopt'")
        fatrop = self.options(warm_start)
        key = ("fatrop", repr(sorted(fatrop.items())))
        if key not in transcription.solver_cache:
            staged = self.stage_nlp(transcription)
            started = time.perf_counter()
            options = {"structure_detection": "manual", "N": staged.N, "nx": staged.nx, "nu": staged.nu,
                       "ng": staged.ng, "fatrop": fatrop, "print_time": self.verbose, "error_on_fail": False}
            # (CasADi's FATROP plugin takes no derivative functions of ours: it differentiates the graph itself)
            nlp = staged.block.functions(transcription.use_map, transcription.map_parallelization,
                                         derivatives=False)["nlp"]
            with _LOCK, contextlib.redirect_stdout(io.StringIO()):
                transcription.solver_cache[key] = cs.nlpsol("pyoptc_ocp_fatrop", "fatrop", nlp, options)
            transcription.add_build_time(time.perf_counter() - started)
        return transcription.solver_cache[key]

    def solve(self, transcription, arguments):
        solver = self.nlpsol(transcription, arguments.warm_start)
        staged = self.stage_nlp(transcription)
        started = time.perf_counter()
        error = None
        output = io.StringIO()
        try:
            with contextlib.nullcontext() if self.verbose else contextlib.redirect_stdout(output):
                y = np.asarray(solver(**staged.arguments(arguments))["x"]).ravel()
            x = staged.decode(y)
        except RuntimeError as exc:  # an evaluation error inside CasADi: a failed result, not a crash
            error, x = str(exc), np.full(len(arguments.x0), np.nan)
        solve_time = time.perf_counter() - started
        stats = dict(solver.stats())
        flag = int(stats.get("fatrop", {}).get("return_flag", -1))
        status, message = RETURN_FLAGS.get(flag, (f"FATROP_return_flag_{flag}", f"FATROP ended with flag {flag}"))
        if error:
            status, message = "CasADi_Error", f"CasADi raised: {error}"
        elif flag in (1, 3, 4, 5):
            message += ("; FATROP, unlike IPOPT, does not regularize dependent equality rows (e.g. a goal the held "
                        "contacts imply): if IPOPT solves it, use solver='ipopt'")
        return x, Stats(success=error is None and bool(stats.get("success", False)), status=status, message=message,
                        iterations=0 if error else int(stats.get("iter_count", 0)), solve_time=solve_time,
                        solver=stats)
