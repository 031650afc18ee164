"""Progress on a terminal: IPOPT's iterations as one updating line. It only rewrites what IPOPT prints
and must not change the solve (options, iterations, result).

IPOPT writes its iteration log through CasADi to Python's ``sys.stdout``.
:class:`IpoptProgress` stands in for ``sys.stdout`` while a solve runs with IPOPT's
``print_level`` 5 and turns each iteration line (``iter objective inf_pr inf_du ...``, Wächter &
Biegler 2006, sec. 3) into one line rewritten in place:

    IPOPT  iter 12  objective 3.4567e+01  infeasibility 2.1e-05

Nothing else of the log is shown; when the solve ends the line is cleared. Use
:func:`solve_with_progress` to solve a ``pyoptc.ocp.Problem`` that way.
"""
from __future__ import annotations

import re
import sys

# "  12  3.4567890e+01 2.10e-05 1.00e-02  -1.0 2.50e-01    -  1.00e+00 1.00e+00f  1"
_ITERATION = re.compile(r"^\s*(\d+)r?\s+([-+]?\d\.\d+e[-+]\d+)\s+(\d\.\d+e[-+]\d+)\s+(\d\.\d+e[-+]\d+)\s")

#: IPOPT options that make it print its iteration lines (and nothing is parsed from the rest).
IPOPT_OPTIONS = {"print_level": 5}


class IpoptProgress:
    """A stand-in for sys.stdout that shows IPOPT's last iteration on one line of ``stream``.

    Use as a context manager around the solve; ``iterations`` keeps the parsed
    (iteration, objective, primal infeasibility, dual infeasibility) tuples."""

    def __init__(self, stream=None, label: str = "IPOPT"):
        self.stream = stream if stream is not None else sys.stdout
        self.label = label
        self.iterations: list[tuple[int, float, float, float]] = []
        self._buffer = ""
        self._width = 0
        self._saved = None

    # file-like interface used by CasADi's output
    def write(self, text: str) -> int:
        """Take IPOPT's output (as a file's write): parse its iteration lines, show the last one."""
        self._buffer += text
        *lines, self._buffer = self._buffer.split("\n")
        for line in lines:
            match = _ITERATION.match(line)
            if match:
                it, obj, inf_pr, inf_du = match.groups()
                self.iterations.append((int(it), float(obj), float(inf_pr), float(inf_du)))
                self._show(f"{self.label}  iter {int(it):4d}  objective {float(obj):.4e}  "
                           f"infeasibility {float(inf_pr):.1e}")
        return len(text)

    def flush(self) -> None:
        """Flush the stream shown on."""
        self.stream.flush()

    def isatty(self) -> bool:
        """False: IPOPT's output goes to a parser, not to a terminal."""
        return False

    def _show(self, text: str) -> None:
        self.stream.write("\r" + text.ljust(self._width))
        self.stream.flush()
        self._width = len(text)

    def __enter__(self) -> "IpoptProgress":
        self._saved, sys.stdout = sys.stdout, self
        return self

    def __exit__(self, *exc) -> None:
        sys.stdout = self._saved
        if self._width:
            self.stream.write("\r" + " " * self._width + "\r")
            self.stream.flush()


def solve_with_progress(problem, *, progress: bool, verbose: bool = False, **solve_options):
    """``problem.solve(**solve_options)`` showing IPOPT's iterations on one updating line when
    ``progress`` (stdout is a terminal; not with method="multiple-shooting", solved by its own solvers), its full log
    when ``verbose``, nothing otherwise.
    Returns the Solution."""
    if verbose:
        return problem.solve(verbose=True, **solve_options)
    shooting = problem.discretization(solve_options.get("method"), N=solve_options.get("N")).discretization().shooting
    if not progress or shooting:  # (multiple shooting's SQP has no IPOPT iterations to show)
        return problem.solve(**solve_options)
    options = dict(solve_options.pop("ipopt_options", None) or {})
    options.update(IPOPT_OPTIONS)
    with IpoptProgress():
        return problem.solve(ipopt_options=options, **solve_options)
