"""The ``pyoptc`` command (also ``python -m pyoptc``): the parser, the subcommands' registry and the
mapping of errors to exit statuses. The command uses the package's public functions only; it must
not hold an algorithm of its own.

    pyoptc info ROBOT.urdf            the tree, sizes, masses, frames, warnings
    pyoptc check ROBOT.urdf           C++ vs CasADi on every algorithm
    pyoptc plan ROBOT.urdf ...        a trajectory optimization, verified, plotted and animated
    pyoptc verify SOLUTION.json       a saved plan checked with the C++ core (exit 1 when it fails)
    pyoptc simulate SOLUTION.json     a saved plan executed in the C++ simulator
    pyoptc study STUDY.yaml --out D   every problem of a study (a sweep) solved into a folder
    pyoptc demo                       the main job on the shipped models

Each subcommand is a module of this package with ``register(subparsers, parents)``, which adds
its parser and sets ``func(args) -> exit status``. Exit status 0 on success, 1 on failure, 2 on
bad input; errors are one line on stderr (the traceback with ``--debug``).
"""
from __future__ import annotations

import argparse
import sys
import warnings

from .common import Failure, UsageError, common_options, one_line

SUBCOMMANDS = ("info", "check", "plan", "verify", "simulate", "study", "demo")


class _Parser(argparse.ArgumentParser):
    """argparse with usage errors on one line (and the hint to --help)."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def parser() -> argparse.ArgumentParser:
    import importlib

    top = _Parser(prog="pyoptc", description="pyoptc: robot dynamics, trajectory optimization and simulation "
                  "on URDF robots. Run 'pyoptc COMMAND --help' for each command.")
    from .._version import __version__

    top.add_argument("--version", action="version", version=f"pyoptc {__version__}")
    subparsers = top.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    subparsers.required = True
    parents = [common_options()]
    for name in SUBCOMMANDS:
        importlib.import_module(f".{name}", __name__).register(subparsers, parents)
    return top


def _warning_line(message, category, filename, lineno, file=None, line=None):
    print(f"pyoptc: warning: {one_line(message)}", file=sys.stderr)


def main(argv=None) -> int:
    """Run the command line ``argv`` (default sys.argv[1:]); returns the exit status."""
    args = parser().parse_args(argv)
    with warnings.catch_warnings():  # warnings as one line each (restored on return)
        if args.quiet:
            warnings.simplefilter("ignore")
        else:
            warnings.showwarning = _warning_line
        return _run(args)


def _quiet_stdout() -> None:
    """stdout to /dev/null, so that the interpreter's last flush of a closed pipe prints nothing."""
    import os

    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):  # (stdout is not a file: a test's capture)
        pass


def _run(args) -> int:
    where = f"pyoptc {args.command}"
    try:
        return int(args.func(args))
    except BrokenPipeError:  # the reader went away (pyoptc info ... | head): stop quietly, as cat does
        _quiet_stdout()
        return 141  # (128 + SIGPIPE)
    except (UsageError, ValueError, OSError) as e:  # bad URDF, unreadable file, bad arguments
        if args.debug:
            raise
        print(f"{where}: error: {one_line(e)}", file=sys.stderr)
        return 2
    except Failure as e:
        if args.debug:
            raise
        print(f"{where}: failed: {one_line(e)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{where}: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # a bug: still one line, the traceback on request
        if args.debug:
            raise
        print(f"{where}: internal error: {type(e).__name__}: {one_line(e)} (run with --debug for the traceback)",
              file=sys.stderr)
        return 1
