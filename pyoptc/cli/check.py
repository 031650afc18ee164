"""``pyoptc check ROBOT.urdf``: every algorithm in C++ and in CasADi at random states (pyoptc.crosscheck);
this module parses and prints, and must not compare anything itself.

Exit status 0 when all agree within the tolerance, 1 when one disagrees, 2 on any other error
(bad input, or a model one side cannot evaluate): a disagreement is the only failure.
"""
from __future__ import annotations

from .common import Output, UsageError, json_option, load_model, one_line


def register(subparsers, parents) -> None:
    p = subparsers.add_parser(
        "check", parents=parents,
        help="cross-check the C++ and CasADi dynamics on a URDF",
        description="Evaluate every algorithm (RNEA, ABA, CRBA, kinematics, energy, Euler-Lagrange) in C++ "
        "and in CasADi at random states and print the worst disagreement of each. "
        "Exit status 0 when all agree within the tolerance, 1 when one does not, 2 on bad input "
        "or any other error.",
    )
    p.add_argument("urdf", help="URDF file")
    p.add_argument("--floating-base", action="store_true", help="add a free-flyer root joint")
    p.add_argument("--samples", type=int, default=10, help="random states (default 10)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--tol", type=float, default=1e-9, help="relative tolerance (default 1e-9)")
    p.add_argument(
        "--perturb-mass",
        action="store_true",
        help="self-test: build the CasADi side from the model with its heaviest moving link 1%% heavier; "
        "the check must then FAIL (exit status 1)",
    )
    json_option(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ..analysis.consistency import crosscheck, perturbed_mass_model

    out = Output(args)
    if args.samples < 1:
        raise UsageError(f"--samples must be >= 1, got {args.samples}")
    if not args.tol > 0:
        raise UsageError(f"--tol must be > 0, got {args.tol}")
    model, _ = load_model(args.urdf, args.floating_base)
    symbolic_model = None
    try:
        if args.perturb_mass:
            symbolic_model, link = perturbed_mass_model(args.urdf, args.floating_base, 1.01)
            out.say(f"self-test: the CasADi side uses link '{link}' with 1% more mass\n")
        report = crosscheck(model, samples=args.samples, seed=args.seed, tol=args.tol,
                            symbolic_model=symbolic_model)
    except (ValueError, OSError):
        raise
    except Exception as e:  # not a disagreement: the check could not be made
        raise UsageError(f"{args.urdf}: the cross-check could not run: {type(e).__name__}: {one_line(e)}") from e
    out.say(str(report))
    if model.warnings:  # (what may explain a skipped row: a massless subtree, a singular mass matrix)
        out.say("", "warnings of loading:", *(f"  {w}" for w in model.warnings))
    out.summary = {"urdf": args.urdf, "passed": report.passed, "warnings": list(model.warnings), "tol": args.tol, "samples": args.samples,
                   "algorithms": {r.name: {"max_abs": r.max_abs, "max_rel": r.max_rel, "passed": r.passed,
                                           "skipped": r.skipped or None, "worst": r.worst} for r in report.rows}}
    out.finish()
    return 0 if report.passed else 1
