"""pyoptc._cpu: a core built for instructions the CPU lacks is refused with an ImportError that names
them (before _core is loaded), instead of stopping the process with an illegal instruction."""
from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from pyoptc import _cpu as cpu


def test_missing_extensions_are_named_with_the_cpuinfo_spellings():
    required = ["AVX2", "AVX512F", "BMI", "LZCNT", "SSE4_1", "AVX512BF16", "AVXVNNI", "FMA"]
    available = ["avx2", "bmi1", "abm", "sse4_1", "avx512_bf16", "avx_vnni", "fma"]
    assert cpu.missing(required, available) == ["AVX512F"]
    assert cpu.missing(required, available + ["avx512f"]) == []


def test_a_build_for_another_cpu_raises_import_error():
    with pytest.raises(ImportError, match=r"AVX512F, AVX512BW.*PYOPTC_NATIVE=OFF"):
        cpu.check(required=["AVX2", "AVX512F", "AVX512BW"], available=["avx2", "fma"])
    cpu.check(required=["AVX2"], available=["avx2"])  # (nothing missing: no error)


@pytest.mark.skipif(cpu.cpu_flags() is None, reason="no /proc/cpuinfo")
def test_this_build_records_what_it_uses_and_this_cpu_has_it():
    isa = Path(importlib.util.find_spec("pyoptc._core").origin).with_name("_core.isa")
    assert isa.is_file()
    required = isa.read_text().split()
    assert all(name.replace("_", "").isalnum() and name.isupper() for name in required), required
    assert cpu.missing(required, cpu.cpu_flags()) == []  # every spelling the compiler writes is understood


def test_the_package_checks_before_it_loads_the_core():
    """In pyoptc/__init__.py the check runs before the first import of ._core (which would already
    execute the build's instructions)."""
    import ast

    import pyoptc

    body = ast.parse(Path(pyoptc.__file__).read_text()).body
    def position(test):
        return next(i for i, node in enumerate(body) if test(node))
    check = position(lambda n: isinstance(n, ast.Expr) and isinstance(n.value, ast.Call)
                     and getattr(n.value.func, "id", "") == "_check_cpu")
    core = position(lambda n: isinstance(n, ast.ImportFrom) and n.module == "_core")
    assert check < core
