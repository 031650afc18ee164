"""IPOPT's own option list, to check ``ipopt_options`` before a solve (ValueError naming the option).

IPOPT documents every option it registers (name, type, allowed strings) when asked with
``print_options_documentation``; the list is read once per process from a one-variable solve
(about 10 ms) and kept. A name IPOPT does not know, a value of the wrong type or a string outside
the allowed set is refused here, with the closest names or the allowed values; anything else IPOPT
rejects (a number out of range) is reported with IPOPT's own words by :func:`solver_error`.
"""
from __future__ import annotations

import contextlib
import difflib
import io
import re
import threading
from dataclasses import dataclass
from functools import lru_cache

import casadi as cs

_LOCK = threading.Lock()


@dataclass(frozen=True)
class Option:
    name: str
    kind: str  # "integer" | "real" | "string"
    values: tuple[str, ...] = ()  # allowed strings (empty: any)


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
                                           "print_advanced_options": "yes", "max_iter": 0}})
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
