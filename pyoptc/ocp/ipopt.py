"""IPOPT as the OCP's solver backend: :class:`IpoptSolver`, its options, their checks, its statuses in words.

:class:`IpoptSolver` implements :class:`pyoptc.ocp.solver.Solver` with CasADi's nlpsol: the options
(DEFAULT_IPOPT_OPTIONS under the user's, LIMITED_MEMORY_OPTIONS with a limited-memory Hessian,
COLLISION_OPTIONS on a cold start with collision rows, WARM_START_OPTIONS from a converged solution of
the same grid), one nlpsol per NLP and option set
(kept in the transcription's solver_cache), the call, the statistics. IPOPT documents every option
it registers (name, type, allowed strings) when asked with ``print_options_documentation``; the list
is read once per process from a one-variable solve (about 10 ms) and kept. A name IPOPT does not
know, a value of the wrong type or a string outside the allowed set is refused before a solve, with
the closest names or the allowed values, and so is a linear solver this IPOPT cannot load (HSL's,
Pardiso: tried once per process in a child process, :func:`linear_solver_works`); a free-form string
option (documented as "*": a file name or a library) takes any string; anything else IPOPT rejects (a
number out of range) is reported with IPOPT's own words by :func:`create_solver`. No IPOPT created
here reads an option file (ipopt.opt in the current folder, which a received folder may hold) unless
the caller names one (``NO_OPTION_FILE``). MUMPS's BLAS runs single-threaded (:func:`single_threaded_blas`).
This module must not import the problem, the transcription or the solution, nor decide which options a file
may give (pyoptc.ocp.trusted does).
"""
from __future__ import annotations

import contextlib
import ctypes
import difflib
import io
import os
import re
import threading
import time
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import casadi as cs
import numpy as np

from .solver import Solver, Stats

_LOCK = threading.Lock()


@dataclass(frozen=True)
class Option:
    name: str
    kind: str  # "integer" | "real" | "string"
    values: tuple[str, ...] = ()  # allowed strings (empty: any, a free-form string such as a file name)

    @property
    def free_string(self) -> bool:
        """A string option that takes any string (IPOPT documents its values as "*"): a file or a library."""
        return self.kind == "string" and not self.values


#: IPOPT reads the options file ipopt.opt of the current folder unless told otherwise, and such a file
#: (one that came with a received study, say) may name a file for IPOPT to overwrite (output_file) or
#: a library for it to load (hsllib): every IPOPT pyoptc creates reads none unless the caller names one.
NO_OPTION_FILE = {"option_file_name": ""}


#: Valid options IPOPT does not list in its documentation.
UNDOCUMENTED = {"sb": Option("sb", "string", ("yes", "no"))}  # suppress IPOPT's banner


@lru_cache(maxsize=1)
def options() -> dict[str, Option]:
    """{name: Option} of the IPOPT linked into CasADi (read from its doxygen-mode documentation)."""
    x = cs.SX.sym("x")
    text = io.StringIO()
    with _LOCK, contextlib.redirect_stdout(text):
        solver = cs.nlpsol("ipopt_documentation", "ipopt", {"x": x, "f": x * x}, {
            "print_time": False, "ipopt": {"print_options_documentation": "yes", "print_options_mode": "doxygen",
                                           "print_advanced_options": "yes", "max_iter": 0, **NO_OPTION_FILE}})
        solver(x0=1.0)
    out = {}
    for block in text.getvalue().split("\\anchor OPT_")[1:]:
        name = block.split(None, 1)[0]
        kind = re.search(r"this (integer|real|string) option", block)
        values = ()
        if kind and kind.group(1) == "string" and "Possible values:" in block:
            listed = block.split("Possible values:", 1)[1].split("</blockquote>", 1)[0]
            items = re.findall(r"^\s*-\s*([^:\s]+):", listed, re.M)
            values = tuple(items or (v.strip() for v in listed.split(",") if v.strip()))
            values = () if values == ("*",) else values  # (IPOPT's "*": any string)
        out[name] = Option(name, kind.group(1) if kind else "", values)
    return out


def check_options(given: dict) -> None:
    """ValueError naming the first unknown or ill-typed entry of ``given`` ({IPOPT option: value})."""
    if not isinstance(given, dict):
        raise ValueError(f"ipopt_options must be a dict {{option: value}}, got {type(given).__name__}")
    known = options()
    for name, value in given.items():
        option = known.get(name, UNDOCUMENTED.get(name))
        if option is None:
            close = difflib.get_close_matches(str(name), known, n=3)
            hint = f"; did you mean {', '.join(repr(c) for c in close)}?" if close else ""
            raise ValueError(f"unknown IPOPT option {name!r}{hint} (see IPOPT's option documentation)")
        if option.kind == "integer" and (isinstance(value, bool) or not isinstance(value, int)):
            if not (isinstance(value, float) and value.is_integer()):
                raise ValueError(f"IPOPT option {name!r} takes an integer, got {value!r}")
        if option.kind == "real" and (isinstance(value, bool) or not isinstance(value, (int, float))):
            raise ValueError(f"IPOPT option {name!r} takes a number, got {value!r}")
        if option.kind == "string":
            if not isinstance(value, str):
                raise ValueError(f"IPOPT option {name!r} takes a string, got {value!r}")
            if option.values and value not in option.values:
                raise ValueError(f"IPOPT option {name!r} = {value!r} is not one of {', '.join(option.values)}")
    check_linear_solver(given)


#: Options that name the libraries IPOPT loads its linear solvers from (they decide what linear_solver can be).
LIBRARY_OPTIONS = ("hsllib", "pardisolib")

_PROBE = """
import sys, json, casadi as cs
x = cs.SX.sym("x")
options = {"linear_solver": sys.argv[1], "print_level": 0, "sb": "yes", **json.loads(sys.argv[2])}
solver = cs.nlpsol("probe", "ipopt", {"x": x, "f": (x - 1) ** 2}, {"print_time": False, "error_on_fail": False,
                                                                  "ipopt": options})
solver(x0=0.0)
print(solver.stats()["return_status"])
"""


@lru_cache(maxsize=None)
def linear_solver_works(name: str, libraries: tuple = ()) -> bool:
    """Whether IPOPT solves a one-variable problem with linear_solver ``name`` (and the library options
    ``libraries``, ((option, value), ...)), tried in a child process: IPOPT lists every linear solver it
    was compiled for, but HSL's (ma27 ... ma97) and Pardiso load a library at run time and stop with
    Invalid_Option when it is missing (and trying several in one process has crashed IPOPT here)."""
    import json
    import subprocess
    import sys

    try:
        done = subprocess.run([sys.executable, "-c", _PROBE, name, json.dumps(dict(libraries))], capture_output=True,
                              text=True, timeout=120)
    except (OSError, subprocess.SubprocessError):
        return False
    return done.returncode == 0 and done.stdout.strip().endswith("Solve_Succeeded")


def available_linear_solvers(libraries: tuple = ()) -> list[str]:
    """The values of IPOPT's linear_solver this IPOPT can use (each tried: :func:`linear_solver_works`)."""
    from concurrent.futures import ThreadPoolExecutor

    names = [v for v in options()["linear_solver"].values if v != "custom"]
    with ThreadPoolExecutor(2) as pool:
        works = list(pool.map(lambda n: linear_solver_works(n, libraries), names))
    return [n for n, ok in zip(names, works) if ok]


def check_linear_solver(given: dict) -> None:
    """ValueError when ``given`` asks for a linear solver this IPOPT cannot load (HSL's ma27 ... ma97, Pardiso
    without their libraries), naming the ones it can; before the solve, where IPOPT would stop with
    Invalid_Option after its first iteration's output."""
    name = given.get("linear_solver")
    if name is None or name == "custom":
        return
    libraries = tuple(sorted((k, given[k]) for k in LIBRARY_OPTIONS if k in given))
    if linear_solver_works(name, libraries):
        return
    where = " with " + ", ".join(f"{k}={v!r}" for k, v in libraries) if libraries else ""
    raise ValueError(f"IPOPT option 'linear_solver' = {name!r}: this IPOPT cannot use it{where} (HSL's ma27 ... ma97 "
                     "and Pardiso are libraries installed separately, given with hsllib / pardisolib); available: "
                     f"{', '.join(available_linear_solvers(libraries)) or 'none'}")


def normalized(given: dict) -> dict:
    """The options with integer-valued floats of integer options made ints (IPOPT is strict)."""
    known = options()
    return {k: int(v) if k in known and known[k].kind == "integer" and isinstance(v, float) else v
            for k, v in given.items()}


def create_solver(name: str, nlp: dict, options_: dict) -> cs.Function:
    """cs.nlpsol(name, "ipopt", nlp, options_), with IPOPT's own complaint as a ValueError (e.g. a
    value out of an option's range), not a RuntimeError with CasADi's internals."""
    text = io.StringIO()
    try:
        with _LOCK, contextlib.redirect_stdout(text):
            return cs.nlpsol(name, "ipopt", nlp, options_)
    except RuntimeError:
        said = [line.strip() for line in text.getvalue().splitlines() if line.strip()]
        if not said:  # not IPOPT's complaint about an option: CasADi's own error, as it is
            raise
        raise ValueError(f"IPOPT refused its options: {'; '.join(said[:4])}") from None


#: The environment variables by which a user chooses OpenBLAS's threads (then :func:`single_threaded_blas` leaves them).
BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS")

_BLAS_SET = False


def casadi_blas():
    """The OpenBLAS CasADi bundles (libcasadi-tp-openblas: the BLAS of MUMPS, IPOPT's linear solver) as a ctypes
    library if this process has loaded it, else None: only the loaded ones are looked up (RTLD_NOLOAD), so this
    never loads a library."""
    if not hasattr(os, "RTLD_NOLOAD"):
        return None
    for path in sorted(Path(cs.__file__).parent.glob("libcasadi-tp-openblas*")):
        try:
            library = ctypes.CDLL(str(path), mode=os.RTLD_NOLOAD | os.RTLD_LAZY)
            library.openblas_set_num_threads  # noqa: B018 (an OpenBLAS: AttributeError otherwise)
        except (OSError, AttributeError):
            continue
        return library
    return None


def single_threaded_blas() -> bool:
    """Run CasADi's bundled OpenBLAS (:func:`casadi_blas`) with one thread, once per process; True once done.
    Left alone when the user chose its threads (BLAS_THREAD_VARIABLES set) or when it is not loaded. Why: by
    default it starts a thread per core, and on the KKT systems of contact plans (frontal matrices of tens to
    hundreds of rows) the threads cost more than they give: IPOPT's own time 27.8 s vs 35.5 s on the Solo12
    jump (N = 59, the same 76 iterations), 7.3 vs 10.8 s on the Talos squat (N = 40), 9.4 vs 9.7 s on the
    Solo12 trot (2 cores, a loaded machine); and they make the factorization's round-off depend on the core
    count (the squat took 28 iterations with one thread, 32 with two, its costs apart in the 10th digit),
    where a plan should not depend on the machine."""
    global _BLAS_SET
    if _BLAS_SET or any(os.environ.get(name) for name in BLAS_THREAD_VARIABLES):
        return _BLAS_SET
    library = casadi_blas()
    if library is not None:
        library.openblas_set_num_threads(ctypes.c_int(1))
        _BLAS_SET = True
    return _BLAS_SET


# --------------------------------------------------------------------------- the backend

#: IPOPT options used unless overridden by ``ipopt_options``.
DEFAULT_IPOPT_OPTIONS = {
    "tol": 1e-8,
    "constr_viol_tol": 1e-8,  # dynamics, defects and boundary conditions hold to this (unscaled)
    "acceptable_constr_viol_tol": 1e-6,  # IPOPT's default 1e-2 would accept visibly infeasible motions
    "max_iter": 1000,
    **NO_OPTION_FILE,  # (no ipopt.opt from the current folder; ipopt_options={"option_file_name": ...} reads one)
}

# IPOPT from a converged solution of the same grid: start the barrier small and leave the point
# (and the slacks) where they are, rather than pushing them 1e-2 into the interior (the initialization
# of Waechter & Biegler 2006, the IPOPT paper, is for a cold start).
WARM_START_OPTIONS = {"mu_init": 1e-7, "bound_push": 1e-10, "bound_frac": 1e-10,
                      "slack_bound_push": 1e-10, "slack_bound_frac": 1e-10}

#: With hessian="limited-memory": IPOPT's L-BFGS approximation converges slowly to tight tolerances
#: (its iterates approach the optimum linearly), so the optimality tolerance is the one a
#: quasi-Newton method reaches in a few hundred iterations; feasibility stays as tight as with the
#: exact Hessian (constr_viol_tol), so the motion is as dynamically consistent.
LIMITED_MEMORY_OPTIONS = {"hessian_approximation": "limited-memory", "tol": 1e-6, "acceptable_tol": 1e-4,
                          "acceptable_iter": 10, "limited_memory_max_history": 20}

#: On a cold start of an NLP with collision rows (prob.avoid / avoid_self_collision): the first guess
#: (start to goal in joint space) often runs through the obstacles, and from IPOPT's default first barrier
#: (mu_init = 0.1) the fraction-to-the-boundary rule cuts the steps to 1-5 % for tens of iterations while
#: the Newton steps are large (a Lagrangian with little curvature in q); a larger first barrier (Waechter &
#: Biegler 2006, section 3.1: mu_init scales the first subproblem) keeps the steps longer. An empirical
#: choice, measured on a Panda reach past nine obstacle settings (docs/guide/ocp.md): 824 iterations in
#: all instead of 1195 (and one failure), the best of mu_init 0.1, 0.3, 1, 3 and of IPOPT's restoration
#: start; the counts of single settings move either way. The user's ipopt_options override it.
COLLISION_OPTIONS = {"mu_init": 1.0}

#: IPOPT return status -> what it means for the user.
STATUS_MESSAGES = {
    "Solve_Succeeded": "optimal solution found",
    "Solved_To_Acceptable_Level": "solved to IPOPT's acceptable tolerance only (less accurate than requested)",
    "Infeasible_Problem_Detected": "IPOPT found the constraints locally infeasible: no motion satisfies the "
                                   "boundary conditions, bounds and dynamics from this start",
    "Restoration_Failed": "IPOPT's restoration phase failed: the problem is probably infeasible "
                          "(or badly scaled)",
    "Maximum_Iterations_Exceeded": "IPOPT stopped at its iteration limit (max_iter) before converging",
    "Maximum_CpuTime_Exceeded": "IPOPT stopped at its CPU-time limit before converging",
    "Maximum_WallTime_Exceeded": "IPOPT stopped at its wall-time limit before converging",
    "Search_Direction_Becomes_Too_Small": "IPOPT's steps became too small to make progress",
    "Diverging_Iterates": "the iterates diverged (unbounded problem or very bad scaling)",
    "Not_Enough_Degrees_Of_Freedom": "more equality constraints than free variables",
    "Invalid_Number_Detected": "a function returned NaN or inf during the solve",
    "Error_In_Step_Computation": "IPOPT could not compute a step (singular KKT system)",
    "Feasible_Point_Found": "a feasible point was found (not optimized)",
    "User_Requested_Stop": "stopped by a callback",
    "Invalid_Option": "an IPOPT option is invalid",
}


class IpoptSolver(Solver):
    """IPOPT through CasADi's nlpsol, with the transcription's own derivative functions (grad_f, jac_g and,
    with an exact Hessian, hess_lag; compiled when the transcription is).

    options: IPOPT options over DEFAULT_IPOPT_OPTIONS (checked here: ValueError naming an unknown or
    ill-typed one); verbose: IPOPT's iteration log and CasADi's timings printed."""

    name = "ipopt"

    def __init__(self, options: dict | None = None, verbose: bool = False):
        if options:
            check_options(options)  # ValueError naming an unknown or ill-typed option
        self.given, self.verbose = dict(options or {}), bool(verbose)

    def options(self, transcription, warm_start: bool = False) -> dict:
        """The IPOPT options of a solve of ``transcription``: the defaults, the limited-memory ones if its
        Hessian is, the collision ones for a cold start with collision rows, the warm-start ones for a warm
        start, then the given ones."""
        given = {**WARM_START_OPTIONS, **self.given} if warm_start else self.given
        options = dict(DEFAULT_IPOPT_OPTIONS)
        options.update({"print_level": 5 if self.verbose else 0, "sb": "yes"})
        if transcription.hessian == "limited-memory":
            options.update(LIMITED_MEMORY_OPTIONS)
        if transcription.avoids_collisions and not warm_start:
            options.update(COLLISION_OPTIONS)
        if given:
            check_options(given)
            options.update(normalized(given))
        return options

    def nlpsol(self, transcription, warm_start: bool = False) -> cs.Function:
        """The nlpsol for these options on ``transcription`` (created once per NLP and option set; the
        seconds creating it, compilation included, are counted in the transcription's next build_time)."""
        ipopt = self.options(transcription, warm_start)
        key = ("ipopt", repr(sorted(ipopt.items())))
        if key not in transcription.solver_cache:
            started = time.perf_counter()
            functions = transcription.functions()
            options = {"ipopt": ipopt, "print_time": self.verbose, "error_on_fail": False,
                       "grad_f": functions["nlp_grad_f"], "jac_g": functions["nlp_jac_g"]}
            if "nlp_hess_l" in functions:
                options["hess_lag"] = functions["nlp_hess_l"]
            # (f and g stay CasADi graphs: CasADi differentiates them for the multipliers)
            transcription.solver_cache[key] = create_solver("pyoptc_ocp", transcription.nlp, options)
            transcription.add_build_time(time.perf_counter() - started)
        return transcription.solver_cache[key]

    def solve(self, transcription, arguments):
        solver = self.nlpsol(transcription, arguments.warm_start)
        single_threaded_blas()  # (after nlpsol: IPOPT's plugin has loaded MUMPS and its BLAS)
        started = time.perf_counter()
        error = None
        try:
            x = np.asarray(solver(**arguments)["x"]).ravel()
        except RuntimeError as exc:  # an evaluation error inside CasADi: a failed result, not a crash
            error, x = str(exc), np.full(len(arguments.x0), np.nan)
        solve_time = time.perf_counter() - started
        stats = dict(solver.stats())
        status = "CasADi_Error" if error else str(stats.get("return_status", "unknown"))
        message = f"CasADi raised: {error}" if error else STATUS_MESSAGES.get(status, status.replace("_", " "))
        if status == "Maximum_Iterations_Exceeded" and transcription.hessian == "limited-memory":
            message += (" with the limited-memory Hessian, whose quasi-Newton iterates converge only linearly: raise "
                        "max_iter (ipopt_options={'max_iter': ...}) or use the exact Hessian (hessian='exact')")
        # (after a CasADi error the statistics may hold an uninitialized iteration count)
        return x, Stats(success=error is None and bool(stats.get("success", False)), status=status, message=message,
                        iterations=0 if error else int(stats.get("iter_count", 0)), solve_time=solve_time,
                        solver=stats)

