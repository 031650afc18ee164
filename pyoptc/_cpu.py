"""Which build of the compiled core this CPU runs, loaded as ``pyoptc._core``. Called by
pyoptc/__init__.py before anything imports _core, so this module must not import _core (or anything
that does); it decides from small text files and the CPU's flags, and only loads the build it chose.

The core is installed as one or more builds, each a complete extension module in
``pyoptc/_isa/<build>/`` beside its ``_core.isa``: the instruction-set extensions its compiler flags
allow (the compiler's predefined macro names without underscores, one per line, e.g. AVX2, FMA). A
build from source for developers is one build, ``native`` (-march=native: every extension of the
machine that compiled it); a wheel holds one per x86-64 level (``x86_64_v2``, ``x86_64_v3``;
CMakeLists.txt's PYOPTC_ISA_LEVELS) or one ``baseline`` build elsewhere (aarch64). :func:`load_core`
loads the build that uses the most extensions among those the CPU has (Linux: /proc/cpuinfo), or the
one named by the environment variable ``PYOPTC_ISA`` (``v2``, ``x86-64-v3``, ``native``, ...), under
the one module name ``pyoptc._core`` (so pickles name the same classes whichever build made them). A
build the CPU lacks an extension of is never loaded (that would stop the process with an illegal
instruction): an ImportError names the missing extensions instead. A build that fails to load (its
file missing or broken) gives way to the next with a warning saying which and why.
"""
from __future__ import annotations

import importlib.machinery
import importlib.util
import os
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path

MODULE = "pyoptc._core"
# (predefined-macro spelling -> /proc/cpuinfo spelling where they differ beyond case and "_")
_ALIASES = {"bmi": "bmi1", "lzcnt": "abm", "sse3": "pni", "lahf_sahf": "lahf_lm"}


@dataclass(frozen=True)
class Build:
    """One build of the core: its name (the folder's), the extensions it may use (``_core.isa``) and
    its extension module file (None when the folder has none for this Python)."""

    name: str
    required: tuple[str, ...]
    module: Path | None


def _normal(name: str) -> str:
    name = name.strip().lower()
    return _ALIASES.get(name, name).replace("_", "")


def missing(required, available) -> list[str]:
    """The extensions of ``required`` (macro names, e.g. ["AVX2", "AVX512F"]) that ``available``
    (cpuinfo flags, e.g. ["avx2", "avx512f"]) lacks."""
    have = {_normal(f) for f in available}
    return [r for r in required if r.strip() and _normal(r) not in have]


def cpu_flags() -> list[str] | None:
    """The CPU's flags from /proc/cpuinfo, or None where there is none (not Linux)."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return None
    for line in text.splitlines():
        if line.startswith("flags"):
            return line.split(":", 1)[1].split()
    return None


def find_builds(search_path) -> list[Build]:
    """The builds installed under ``<dir>/_isa/`` for each dir of ``search_path`` (the package's
    ``__path__``; an editable install has two), the one using the most extensions first."""
    found: dict[str, Build] = {}
    for base in search_path:
        for isa in sorted(Path(base, "_isa").glob("*/_core.isa")):
            folder = isa.parent
            module = next((folder / ("_core" + s) for s in importlib.machinery.EXTENSION_SUFFIXES
                           if (folder / ("_core" + s)).is_file()), None)
            found.setdefault(folder.name, Build(folder.name, tuple(isa.read_text().split()), module))
    return sorted(found.values(), key=lambda b: (-len(b.required), b.name))


def _matches(build: str, asked: str) -> bool:
    asked = asked.strip().lower().replace("-", "_")
    return build == asked or build.endswith("_" + asked)


def _lacking_message(build: Build, lacking) -> str:
    if build.name == "native":
        return (f"pyoptc's compiled core was built for instructions this CPU does not have ({', '.join(lacking)}): "
                "it was compiled on another machine with -march=native (PYOPTC_NATIVE=ON, the developer build). "
                "Build it again on this machine (bash run.sh, or pip install -e . in the source folder), or install "
                "the portable build (pip install . builds one, PYOPTC_NATIVE=OFF; or a wheel of pyoptc).")
    return (f"pyoptc's {build.name} build needs instructions this CPU does not have ({', '.join(lacking)}); "
            "unset PYOPTC_ISA to let pyoptc choose, or name a lower level.")


def check(required, available, name: str = "native") -> None:
    """ImportError naming the extensions of ``required`` that ``available`` (the CPU's flags; None:
    unknown, nothing checked) lacks, for the build ``name``."""
    lacking = missing(required, available) if available is not None else []
    if lacking:
        raise ImportError(_lacking_message(Build(name, tuple(required), None), lacking))


def choose(builds: list[Build], available, asked: str | None) -> list[Build]:
    """The builds to try, in order: the one named by ``asked`` (PYOPTC_ISA) alone, or every build the
    CPU can run (``available``: its flags), best first (flags unknown: fewest extensions first)."""
    if not builds:
        raise ImportError("pyoptc's compiled core is not installed (no pyoptc/_isa/*/_core.isa): reinstall pyoptc "
                          "(pip install pyoptc, or bash run.sh in the source folder).")
    names = ", ".join(b.name for b in builds)
    if asked:
        chosen = [b for b in builds if _matches(b.name, asked)]
        if len(chosen) != 1:
            raise ImportError(f"PYOPTC_ISA={asked!r} names {'no' if not chosen else 'more than one'} build of "
                              f"pyoptc's core; this installation has: {names}.")
        check(chosen[0].required, available, chosen[0].name)
        return chosen
    if available is None:
        return sorted(builds, key=lambda b: len(b.required))
    runnable = [b for b in builds if not missing(b.required, available)]
    if not runnable:
        lowest = min(builds, key=lambda b: len(b.required))
        raise ImportError(_lacking_message(lowest, missing(lowest.required, available)))
    return runnable


def _load(build: Build):
    if build.module is None:
        raise ImportError(f"its folder has no extension module for this Python ({sys.implementation.cache_tag})")
    loader = importlib.machinery.ExtensionFileLoader(MODULE, str(build.module))
    spec = importlib.util.spec_from_file_location(MODULE, build.module, loader=loader)
    module = importlib.util.module_from_spec(spec)  # (runs the extension's PyInit__core)
    loader.exec_module(module)
    return module


def load_core(search_path, available=None, environ=None, load=_load, modules=None):
    """Load the chosen build (:func:`choose`; ``PYOPTC_ISA`` from ``environ``, default os.environ) as
    ``pyoptc._core`` into ``modules`` (default sys.modules) and return it; ``available`` defaults to
    :func:`cpu_flags`. A build not forced that fails to load is skipped with a RuntimeWarning for the
    next one; ImportError when none loads."""
    modules = sys.modules if modules is None else modules
    if MODULE in modules:
        return modules[MODULE]
    environ = os.environ if environ is None else environ
    available = cpu_flags() if available is None else available
    candidates = choose(find_builds(search_path), available, environ.get("PYOPTC_ISA", "").strip() or None)
    failures = []
    for i, build in enumerate(candidates):
        try:
            module = load(build)
        except ImportError as error:
            failures.append(f"{build.name}: {error}")
            if i + 1 < len(candidates):
                warnings.warn(f"pyoptc: could not load the {build.name} build of the core ({error}); using the "
                              f"{candidates[i + 1].name} build instead (slower). Reinstall pyoptc to repair it.",
                              RuntimeWarning, stacklevel=3)
            continue
        modules[MODULE] = module
        return module
    raise ImportError("pyoptc's compiled core could not be loaded: " + "; ".join(failures))
