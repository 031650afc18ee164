"""Which solver options only the caller may choose: the one place that decides it.

A problem description, a study or a plan may come from someone else, and reading one must never
run a compiler, load a library or write a file where the file says. So the options that reach the C
compiler, the dynamic loader or the file system are taken from Python (``prob.solve(compile=True,
cache_dir=...)``, ``ipopt_options={...}``, ``prob.solver_options[...] = ...``) and the command line
(``pyoptc study --compile --cache-dir DIR``) only, and a file that holds one is refused with a
ValueError naming it:

- ``compile`` (C code generated, compiled with $CC, loaded with dlopen) and ``cache_dir`` (where the
  libraries are written and loaded from) of the transcription;
- every IPOPT option whose value is a free-form string (IPOPT documents its values as "*"), decided
  by the option's type as IPOPT itself reports it, not by a list of names: such an option names a
  file IPOPT writes or reads or a library it loads (IPOPT 3.14: output_file, option_file_name,
  hsllib, pardisolib).

This module decides and refuses; it must not read files, solve, or change the options it is given.
"""
from __future__ import annotations

from .ipopt import options as ipopt_options

#: Transcription options (Problem.solve / solver_options) that reach the compiler, the loader or the disk.
TRANSCRIPTION_OPTIONS = ("compile", "cache_dir")


def ipopt_names_a_file(name: str) -> bool:
    """Whether IPOPT's option ``name`` takes a free-form string (a file or a library); False for
    unknown names (the option check refuses those)."""
    option = ipopt_options().get(name)
    return option is not None and option.free_string


def trusted_only(solver_options: dict) -> list[str]:
    """The entries of ``solver_options`` ({"ipopt": {...}, "compile": ..., ...}) that only the caller may
    give, as "compile", "cache_dir", "ipopt.output_file", ... (in the dict's order)."""
    names = [k for k in solver_options if k in TRANSCRIPTION_OPTIONS]
    ipopt = solver_options.get("ipopt")
    if isinstance(ipopt, dict):
        names += [f"ipopt.{k}" for k in ipopt if isinstance(k, str) and ipopt_names_a_file(k)]
    return names


def without_trusted_only(solver_options: dict) -> dict:
    """A copy of ``solver_options`` without the entries :func:`trusted_only` names (what a description
    written to a file keeps: they belong to this machine, its compiler, folders and libraries)."""
    out = {k: v for k, v in solver_options.items() if k not in TRANSCRIPTION_OPTIONS}
    if isinstance(out.get("ipopt"), dict):
        out["ipopt"] = {k: v for k, v in out["ipopt"].items() if not (isinstance(k, str) and ipopt_names_a_file(k))}
    return out


def refuse_from_file(solver_options: dict, source: str = "a problem description") -> None:
    """ValueError naming the entries of ``solver_options`` read from ``source`` (a file) that only the
    caller may give (see the module docstring); nothing when there are none."""
    names = trusted_only(solver_options)
    if names:
        raise ValueError(
            f"{source}: solver_options {', '.join(names)} reach the compiler, the dynamic loader or the file system, "
            "so a file may not set them (it may come from someone else). Give them from Python "
            "(prob.solve(compile=True, cache_dir=DIR), ipopt_options={...}, prob.solver_options) or on the command line "
            "(pyoptc study --compile --cache-dir DIR), and remove them from the file")
