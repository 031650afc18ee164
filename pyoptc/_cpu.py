"""Is this CPU able to run the compiled core? Checked before pyoptc._core is loaded, so this module
must not import _core (or anything that does); it reads two small text files and compares names.

A build made with -march=native (PYOPTC_NATIVE, the default for builds from source) uses every
instruction-set extension of the machine that compiled it (AVX-512, AVX2, FMA, ...); copied to a CPU
without them (a shared file system, a wheel built elsewhere), loading it would stop the process
with an illegal instruction. The build writes the extensions it may use next to the extension
module (``_core.isa``, one per line: the compiler's predefined macro names without underscores,
e.g. AVX2, AVX512F); :func:`check` compares them with the CPU's flags (Linux, /proc/cpuinfo) and
raises ImportError naming the missing ones. Elsewhere, or without the file, nothing is checked.
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

# (predefined-macro spelling -> /proc/cpuinfo spelling where they differ beyond case and "_")
_ALIASES = {"bmi": "bmi1", "lzcnt": "abm"}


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


def check(required=None, available=None) -> None:
    """ImportError if the CPU lacks an extension the core was built for (defaults: the ``_core.isa``
    file of the installed extension, and :func:`cpu_flags`)."""
    if required is None:
        spec = importlib.util.find_spec("pyoptc._core")
        isa = Path(spec.origin).with_name("_core.isa") if spec and spec.origin else None
        if isa is None or not isa.is_file():
            return
        required = isa.read_text().split()
    available = cpu_flags() if available is None else available
    if available is None:
        return
    lacking = missing(required, available)
    if lacking:
        raise ImportError(
            f"pyoptc's compiled core was built for instructions this CPU does not have ({', '.join(lacking)}): "
            "it was compiled on another machine with -march=native (PYOPTC_NATIVE=ON, the default). Build it "
            "again on this machine (pip install --force-reinstall . in the source folder), or build a portable "
            "one with CMAKE_ARGS=-DPYOPTC_NATIVE=OFF.")
