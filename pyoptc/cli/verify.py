"""``pyoptc verify PLAN.json``: a saved plan (``Solution.to_json``, ``pyoptc plan``'s solution.json)
checked with the C++ core on the model it carries (pyoptc.ocp.Solution.verify), and its verdict.
It reads the file and prints; it must not judge anything itself.

Exit status 0 when the plan passes, 1 when a check fails (the failures are printed, one per line),
2 when the file is no usable plan (not JSON, entries missing or of the wrong size, no model).
"""
from __future__ import annotations

from pathlib import Path

from .common import Failure, Output, UsageError, json_option, number


def register(subparsers, parents) -> None:
    p = subparsers.add_parser(
        "verify", parents=parents, help="check a saved plan with the C++ core",
        description="Check a saved plan (solution.json of 'pyoptc plan', or Solution.to_json) on the model it "
        "carries: RNEA defect, the collocation equations, bounds, boundary conditions, the floating base and the "
        "contacts (cone, slip, height, penetration), against tolerances scaled to the robot. "
        "Exit status 0 when it passes, 1 when a check fails, 2 when the file is no usable plan.")
    p.add_argument("plan", help="solution JSON file")
    p.add_argument("--tol", default=None, metavar="REL",
                   help="relative tolerance instead of the default 1e-6 (times the robot's scales)")
    json_option(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ..ocp import Solution

    out = Output(args)
    tol = None if args.tol is None else number(args.tol, "--tol")
    if tol is not None and tol <= 0:
        raise UsageError(f"--tol must be > 0, got {tol:g}")
    path = Path(args.plan)
    if not path.is_file():
        raise UsageError(f"{args.plan}: no such file (give a solution JSON file)")
    try:
        sol = Solution.from_json(path, verify=False)
    except ValueError as e:
        raise UsageError(f"{args.plan}: not a usable plan: {e}") from None
    if sol.model is None:
        raise UsageError(f"{args.plan}: the plan carries no model (files of earlier versions: save it again with "
                         "Solution.to_json, which embeds the model)")
    check = sol.verify(tol=tol)
    out.say(f"{args.plan}: {sol.method}, N = {sol.N}, T = {sol.T:.4g} s, {len(sol.joint_names)} joints"
            + (", floating base" if sol.floating_base else "") + (f", contacts {', '.join(c.frame for c in sol.contacts)}"
                                                                   if sol.contacts else "")
            + f"; the file says {sol.status}")
    out.say("verification: " + ("passed" if check.passed else f"FAILED ({len(check.failures)})"))
    out.say(*(f"  {f}" for f in check.failures))
    if out.verbose:
        out.say(str(check))
    out.summary = {"plan": args.plan, "passed": check.passed, "failures": check.failures, "status": sol.status,
                   "rnea_defect": check.rnea_defect, "defect": check.defect, "bound_violation": check.bound_violation,
                   "boundary_error": check.boundary_error, "contact": check.contact,
                   "tolerances": {k: v for k, v in vars(check.tolerances).items() if k != "scales"}}
    out.finish()
    if not check.passed:
        raise Failure(f"the plan fails its verification: {check.failures[0]}"
                      + (f" (and {len(check.failures) - 1} more)" if len(check.failures) > 1 else ""))
    return 0
