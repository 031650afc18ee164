"""The ``pyoptc`` command.

    pyoptc check ROBOT.urdf [--floating-base] [--samples N] [--seed S] [--tol T] [--perturb-mass]

Subcommands are argparse sub-parsers: add one with a ``_<name>(subparsers)`` function that
registers its parser and sets ``func``.
"""

from __future__ import annotations

import argparse
import sys

from . import batch_cli


def _check(subparsers):
    p = subparsers.add_parser(
        "check",
        help="cross-check the C++ and CasADi dynamics on a URDF",
        description="Evaluate every algorithm (RNEA, ABA, CRBA, kinematics, energy, Euler-Lagrange) in C++ "
        "and in CasADi at random states and print the worst disagreement of each. "
        "Exit status 0 when all agree within the tolerance, 1 when one does not, 2 on bad input.",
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
    p.set_defaults(func=_run_check)


def _run_check(args) -> int:
    from . import _core
    from .crosscheck import crosscheck, perturbed_mass_model

    model = _core.Model.from_urdf(args.urdf, floating_base=args.floating_base)
    symbolic_model = None
    if args.perturb_mass:
        symbolic_model, link = perturbed_mass_model(args.urdf, args.floating_base, 1.01)
        print(f"self-test: the CasADi side uses link '{link}' with 1% more mass\n")
    report = crosscheck(model, samples=args.samples, seed=args.seed, tol=args.tol, symbolic_model=symbolic_model)
    print(report)
    return 0 if report.passed else 1


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="pyoptc", description="pyoptc robot dynamics tools")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    subparsers.required = True
    _check(subparsers)
    batch_cli.register(subparsers)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, OSError) as e:  # bad URDF, unreadable file, bad arguments
        print(f"pyoptc {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
