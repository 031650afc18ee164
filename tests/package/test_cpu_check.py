"""pyoptc._cpu: which build of the core a CPU gets. A build needing instructions the CPU lacks is
refused with an ImportError naming them (before it is loaded, not an illegal instruction); of the
builds a wheel holds (x86_64_v2, x86_64_v3, ...) the best one the CPU runs is loaded, PYOPTC_ISA
forces one, and a build that fails to load gives way to the next with a warning. The CPUs here are
mocked (their /proc/cpuinfo flags), the builds are folders with a ``_core.isa`` and a stand-in
module file; tests/package/test_isa_builds.py loads the real builds of an installed wheel."""
from __future__ import annotations

import ast
import importlib.machinery
import importlib.util
from pathlib import Path

import pytest

from pyoptc import _cpu as cpu

# The _core.isa files CMakeLists.txt writes for -march=x86-64-v2, -v3 and -v4 (gcc 12's predefined macros)
V2 = ["LAHF_SAHF", "POPCNT", "SSE3", "SSE4_1", "SSE4_2", "SSSE3"]
V3 = V2 + ["AVX", "AVX2", "BMI", "BMI2", "F16C", "FMA", "LZCNT", "MOVBE"]
V4 = V3 + ["AVX512BW", "AVX512CD", "AVX512DQ", "AVX512F", "AVX512VL"]
# /proc/cpuinfo flags (the part that matters): a Nehalem (2008, x86-64-v2), a Zen 3 (v3, no AVX-512),
# an Ice Lake server (v4), a Core 2 (no SSE4.2: below v2)
NEHALEM = "fpu sse sse2 pni ssse3 cx16 sse4_1 sse4_2 popcnt lahf_lm".split()
ZEN3 = NEHALEM + "avx avx2 bmi1 bmi2 f16c fma abm movbe sha_ni vaes".split()
ICELAKE = ZEN3 + "avx512f avx512bw avx512cd avx512dq avx512vl avx512_vnni".split()
CORE2 = "fpu sse sse2 pni ssse3 cx16 lahf_lm".split()


def make_builds(root: Path, **builds) -> Path:
    """``root/_isa/<name>/`` for each name=required, with _core.isa and a module file for this Python
    (None: the folder without it)."""
    for name, required in builds.items():
        folder = root / "_isa" / name
        folder.mkdir(parents=True)
        (folder / "_core.isa").write_text("\n".join(required) + "\n")
        (folder / ("_core" + importlib.machinery.EXTENSION_SUFFIXES[0])).write_bytes(b"not a real module")
    return root


def names(builds) -> list[str]:
    return [b.name for b in builds]


def test_missing_extensions_are_named_with_the_cpuinfo_spellings():
    required = ["AVX2", "AVX512F", "BMI", "LZCNT", "SSE4_1", "AVX512BF16", "AVXVNNI", "FMA", "SSE3", "LAHF_SAHF"]
    available = ["avx2", "bmi1", "abm", "sse4_1", "avx512_bf16", "avx_vnni", "fma", "pni", "lahf_lm"]
    assert cpu.missing(required, available) == ["AVX512F"]
    assert cpu.missing(required, available + ["avx512f"]) == []


def test_a_native_build_for_another_cpu_raises_import_error():
    with pytest.raises(ImportError, match=r"AVX512F, AVX512BW.*another machine.*PYOPTC_NATIVE=OFF"):
        cpu.check(required=["AVX2", "AVX512F", "AVX512BW"], available=["avx2", "fma"])
    cpu.check(required=["AVX2"], available=["avx2"])  # (nothing missing: no error)
    cpu.check(required=["AVX2"], available=None)  # (flags unknown: nothing checked)


def test_the_builds_are_found_best_first_once_each(tmp_path):
    first = make_builds(tmp_path / "a", x86_64_v2=V2, x86_64_v3=V3)
    second = make_builds(tmp_path / "b", x86_64_v2=["SSE3"], x86_64_v4=V4)  # (an editable install's second folder)
    builds = cpu.find_builds([str(first), str(second), str(tmp_path / "none")])
    assert names(builds) == ["x86_64_v4", "x86_64_v3", "x86_64_v2"]
    assert builds[2].required == tuple(V2)  # (the first folder's, in search-path order)
    assert builds[0].module == second / "_isa" / "x86_64_v4" / ("_core" + importlib.machinery.EXTENSION_SUFFIXES[0])


@pytest.mark.parametrize("flags, expected", [(NEHALEM, ["x86_64_v2"]), (ZEN3, ["x86_64_v3", "x86_64_v2"]),
                                             (ICELAKE, ["x86_64_v4", "x86_64_v3", "x86_64_v2"])])
def test_each_cpu_gets_the_best_build_it_runs(tmp_path, flags, expected):
    builds = cpu.find_builds([make_builds(tmp_path, x86_64_v2=V2, x86_64_v3=V3, x86_64_v4=V4)])
    assert names(cpu.choose(builds, flags, None)) == expected


def test_a_cpu_below_the_lowest_level_is_refused_naming_what_it_lacks(tmp_path):
    builds = cpu.find_builds([make_builds(tmp_path, x86_64_v2=V2, x86_64_v3=V3)])
    with pytest.raises(ImportError, match=r"x86_64_v2 build needs .*\(POPCNT, SSE4_1, SSE4_2\)"):
        cpu.choose(builds, CORE2, None)


def test_unknown_flags_try_the_build_needing_least_first(tmp_path):
    builds = cpu.find_builds([make_builds(tmp_path, x86_64_v2=V2, x86_64_v3=V3)])
    assert names(cpu.choose(builds, None, None)) == ["x86_64_v2", "x86_64_v3"]


@pytest.mark.parametrize("asked, build", [("v2", "x86_64_v2"), ("x86-64-v2", "x86_64_v2"), ("X86_64_V3", "x86_64_v3"),
                                          (" v3 ", "x86_64_v3")])
def test_pyoptc_isa_forces_one_build(tmp_path, asked, build):
    builds = cpu.find_builds([make_builds(tmp_path, x86_64_v2=V2, x86_64_v3=V3)])
    assert names(cpu.choose(builds, ZEN3, asked)) == [build]


def test_pyoptc_isa_naming_no_build_or_one_the_cpu_lacks_is_refused(tmp_path):
    builds = cpu.find_builds([make_builds(tmp_path, x86_64_v2=V2, x86_64_v3=V3)])
    with pytest.raises(ImportError, match=r"PYOPTC_ISA='v4' names no build.*has: x86_64_v3, x86_64_v2"):
        cpu.choose(builds, ICELAKE, "v4")
    with pytest.raises(ImportError, match=r"x86_64_v3 build needs .*\(AVX, AVX2, BMI, BMI2, F16C, FMA, LZCNT, MOVBE\)"
                                          r".*unset PYOPTC_ISA"):
        cpu.choose(builds, NEHALEM, "v3")
    with pytest.raises(ImportError, match="not installed"):
        cpu.choose([], ZEN3, None)


def test_a_build_that_fails_to_load_gives_way_to_the_next_with_a_warning(tmp_path):
    root = make_builds(tmp_path, x86_64_v2=V2, x86_64_v3=V3)
    tried = []

    def load(build):
        tried.append(build.name)
        if build.name == "x86_64_v3":
            raise ImportError("libfoo.so: cannot open shared object file")
        return "the v2 module"

    with pytest.warns(RuntimeWarning, match=r"could not load the x86_64_v3 build.*libfoo.*using the x86_64_v2 build"):
        assert cpu.load_core([root], ZEN3, {}, load, modules={}) == "the v2 module"
    assert tried == ["x86_64_v3", "x86_64_v2"]
    # forced, it does not fall back
    with pytest.raises(ImportError, match="x86_64_v3: libfoo"):
        cpu.load_core([root], ZEN3, {"PYOPTC_ISA": "v3"}, load, modules={})


def test_a_build_folder_without_its_module_falls_back_and_a_broken_module_is_an_import_error(tmp_path):
    root = make_builds(tmp_path, x86_64_v2=V2, x86_64_v3=V3)
    (root / "_isa" / "x86_64_v3" / ("_core" + importlib.machinery.EXTENSION_SUFFIXES[0])).unlink()
    with pytest.warns(RuntimeWarning, match=r"x86_64_v3 build .*no extension module for this Python"), \
            pytest.raises(ImportError, match=r"could not be loaded: x86_64_v3: .*; x86_64_v2: .*"):
        cpu.load_core([root], ZEN3, {}, modules={})  # (v2's file is no shared library either)


@pytest.mark.skipif(cpu.cpu_flags() is None, reason="no /proc/cpuinfo")
def test_the_loaded_build_records_what_it_uses_and_this_cpu_has_it():
    core = importlib.util.find_spec("pyoptc._core")
    isa = Path(core.origin).with_name("_core.isa")
    assert isa.is_file() and isa.parent.parent.name == "_isa"
    required = isa.read_text().split()
    assert all(name.replace("_", "").isalnum() and name.isupper() for name in required), required
    assert cpu.missing(required, cpu.cpu_flags()) == []  # every spelling the compiler writes is understood


def test_the_package_loads_the_core_before_anything_imports_it():
    """In pyoptc/__init__.py the build is chosen and loaded before the first import of ._core."""
    import pyoptc

    body = ast.parse(Path(pyoptc.__file__).read_text()).body

    def position(test):
        return next(i for i, node in enumerate(body) if test(node))
    load = position(lambda n: isinstance(n, ast.Assign) and isinstance(n.value, ast.Call)
                    and getattr(n.value.func, "id", "") == "_load_core")
    core = position(lambda n: isinstance(n, ast.ImportFrom) and n.module == "_core")
    assert load < core
