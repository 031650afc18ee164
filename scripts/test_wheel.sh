#!/usr/bin/env bash
# Test the wheel as a user gets it (docs/release.md): build and repair it
# (scripts/build_wheel.sh), then in a fresh venv with nothing but the wheel and its dependencies:
#   1. every shared library the wheel's extensions need is in the wheel or in the manylinux policy;
#   2. the lowest build needs no more than x86-64-v2: its _core.isa, and no AVX register in its code
#      or in the bundled libraries;
#   3. the smoke test (scripts/smoke_test.py) with the system's urdfdom, console_bridge and tinyxml
#      out of reach (scripts/without_system_urdfdom.sh: root and unshare needed), and the dynamic
#      loader's own account (LD_DEBUG=libs) of which urdfdom it loaded;
#   4. the tests of the builds (tests/package: the choice by CPU, PYOPTC_ISA, v2 against v3 to
#      round-off) and the dynamics tests against Pinocchio, at the default build and at x86_64_v2.
# Not part of `bash run.sh test` (two builds of the core: too slow for CI on 2 cores).
#   bash scripts/test_wheel.sh [--from-tree] [--no-build] [--no-system-packages]
#     --no-system-packages  build as on a machine without Eigen and urdfdom's packages (hidden by
#                           scripts/without_system_urdfdom.sh --packages): pip's cmeel-eigen and
#                           cmeel-urdfdom are used, and bundled
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build_args=()
no_build=0
hide=()
for arg in "$@"; do
  case "$arg" in
    --from-tree) build_args+=(--from-tree) ;;
    --no-build) no_build=1 ;;
    --no-system-packages) hide=(bash scripts/without_system_urdfdom.sh --packages) ;;
    *) echo "usage: bash scripts/test_wheel.sh [--from-tree] [--no-build] [--no-system-packages]" >&2; exit 2 ;;
  esac
done
dist=dist
[ "$no_build" = 1 ] || "${hide[@]}" bash scripts/build_wheel.sh "${build_args[@]}" "$dist"
wheel=$(ls "$dist"/pyoptc-*manylinux*.whl)
tools="$root/build/release-tools"
step() { echo; echo "== $*"; }

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
step "fresh venv: $work/venv, $(basename "$wheel") and its dependencies, binaries only"
"${PYTHON:-python3}" -m venv "$work/venv"
py="$work/venv/bin/python"
CC=/bin/false CXX=/bin/false "$py" -m pip --disable-pip-version-check -q install --only-binary :all: "$wheel"

step "1. the libraries the extensions need: in the wheel or in the manylinux policy"
"$tools/bin/python" - "$wheel" <<'EOF'
import json, re, subprocess, sys, tempfile, zipfile
from pathlib import Path
import auditwheel

wheel = Path(sys.argv[1])
tag = re.search(r"(manylinux_\d+_\d+)_(\w+)\.whl$", wheel.name)
policies = json.loads((Path(auditwheel.__file__).parent / "policy" / "manylinux-policy.json").read_text())
# (the policy's libraries, and the dynamic loader itself: the ELF interpreter of every program)
allowed = set(next(p for p in policies if p["name"] == tag.group(1))["lib_whitelist"])
with tempfile.TemporaryDirectory() as tmp:
    zipfile.ZipFile(wheel).extractall(tmp)
    objects = [p for p in Path(tmp).rglob("*.so*") if p.is_file()]
    inside = {p.name for p in objects}
    for p in objects:
        dyn = subprocess.run(["readelf", "-d", str(p)], capture_output=True, text=True, check=True).stdout
        needed = re.findall(r"\(NEEDED\).*\[(.+)\]", dyn)
        outside = [n for n in needed if n not in inside and n not in allowed and not n.startswith("ld-linux")]
        print(f"  {p.relative_to(tmp)}: {', '.join(needed)}")
        assert not outside, f"{p.name} needs {outside}, neither in the wheel nor in {tag.group(1)}'s policy"
print(f"  policy {tag.group(1)}: nothing else needed")
EOF

step "2. the lowest build needs no more than x86-64-v2"
cd "$work"  # (not the source folder: python puts the working folder first on sys.path)
"$py" - <<'EOF'
import platform, re, subprocess
from pathlib import Path
import importlib.util
spec = importlib.util.find_spec("pyoptc")
from pyoptc._cpu import find_builds  # (imports the package: loads one build)
builds = find_builds(spec.submodule_search_locations)
for b in builds:
    print(f"  {b.name}: {' '.join(b.required)}")
lowest = builds[-1]
if platform.machine() == "x86_64":
    v2 = {"LAHF_SAHF", "POPCNT", "SSE3", "SSE4_1", "SSE4_2", "SSSE3"}  # (gcc's -march=x86-64-v2)
    assert lowest.name == "x86_64_v2" and set(lowest.required) <= v2, lowest
    libs = Path(spec.submodule_search_locations[0]).parent / "pyoptc.libs"
    for f in [lowest.module, *sorted(libs.glob("*.so*"))]:
        code = subprocess.run(["objdump", "-d", "--no-show-raw-insn", str(f)], capture_output=True, text=True,
                              check=True).stdout
        wide = len(re.findall(r"%[yz]mm\d", code))
        print(f"  {f.name}: {wide} uses of ymm/zmm registers")
        assert wide == 0, f"{f} uses AVX registers"
EOF

step "3. smoke test, the system's urdfdom, console_bridge and tinyxml out of reach"
cp "$root/scripts/smoke_test.py" "$work/"
bash "$root/scripts/without_system_urdfdom.sh" "$py" smoke_test.py --bundled
echo "  the dynamic loader (LD_DEBUG=libs):"
LD_DEBUG=libs "$py" -c "import pyoptc" 2>&1 | grep -E "calling init: .*(urdfdom|console_bridge|tinyxml)" | sed 's/^ *[0-9]*: */    /'
cd "$root"

step "4. the tests of the builds and of the dynamics, against the installed wheel"
"$py" -m pip --disable-pip-version-check -q install --only-binary :all: pytest pin example-robot-data
# (run from the venv's folder: the tests' own `python -c` subprocesses must not import the source tree)
tests=("$root/tests/package/test_cpu_check.py" "$root/tests/package/test_isa_builds.py" "$root/tests/dynamics")
cd "$work"
PYOPTC_TEST_WHEEL=1 "$work/venv/bin/pytest" -q -p no:cacheprovider -c "$root/pyproject.toml" --rootdir "$root" "${tests[@]}"
PYOPTC_ISA=v2 PYOPTC_TEST_WHEEL=1 "$work/venv/bin/pytest" -q -p no:cacheprovider -c "$root/pyproject.toml" \
  --rootdir "$root" "${tests[@]}"
cd "$root"
echo
echo "test_wheel: $(basename "$wheel") passed"
