"""The solver backends by name: what ``Problem.solve(solver=...)`` accepts, and the backend it makes of it.

"ipopt" (the default: :class:`pyoptc.ocp.ipopt.IpoptSolver`, a sparse LDL of the whole KKT system,
for any problem) and "fatrop" (:class:`pyoptc.ocp.fatrop.FatropSolver`, a Riccati recursion over the
stages, for stage-structured problems), "sqp" (:class:`pyoptc.ocp.shooting.sqp.ShootingSQP`, the Gauss-Newton
SQP of method="multiple-shooting", its default with a guess) and "interior-point"
(:class:`pyoptc.ocp.shooting.interior.ShootingInteriorPoint`, its interior point, one factorization an
iteration: its default from the first guess), or a :class:`pyoptc.ocp.solver.Solver` instance used as
given. This module only chooses: it must not build, solve or read a problem.
"""
from __future__ import annotations

from .fatrop import FatropSolver
from .ipopt import IpoptSolver
from .shooting.interior import ShootingInteriorPoint
from .shooting.sqp import ShootingSQP
from .solver import Solver

#: name -> backend class
BACKENDS = {IpoptSolver.name: IpoptSolver, FatropSolver.name: FatropSolver, ShootingSQP.name: ShootingSQP,
            ShootingInteriorPoint.name: ShootingInteriorPoint}


def backend_for(solver, ipopt_options: dict | None, defaults: dict, verbose: bool) -> Solver:
    """The backend of Problem.solve(solver=..., ipopt_options=..., verbose=...): None or "ipopt" an
    IpoptSolver with ``defaults`` (Problem.solver_options["ipopt"]) under ``ipopt_options``; "fatrop" a
    FatropSolver with its defaults; a Solver as it is (its own options: ValueError if ipopt_options are given
    too, or with "fatrop")."""
    if solver is None or (isinstance(solver, str) and solver == IpoptSolver.name):
        return IpoptSolver({**defaults, **(ipopt_options or {})}, verbose=verbose)
    if isinstance(solver, str) and solver in BACKENDS:
        if ipopt_options:
            raise ValueError(f"ipopt_options are IPOPT's options: with solver={solver!r} give the solver's own "
                             f"options to its backend, e.g. solver={BACKENDS[solver].__name__}(options)")
        return BACKENDS[solver](verbose=verbose)
    if isinstance(solver, Solver):
        if ipopt_options:
            raise ValueError("solver= is a Solver with its own options: give them to it (e.g. IpoptSolver(options)),"
                             " not as ipopt_options=")
        return solver
    raise ValueError(f"solver must be one of {sorted(BACKENDS)} or a pyoptc.ocp.solver.Solver, got {solver!r}")
