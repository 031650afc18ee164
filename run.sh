#!/usr/bin/env bash
# Set up everything on a fresh Debian machine, then run the demo or the tests.
#   bash run.sh demo [--out DIR]    |    bash run.sh test [pytest args...]    |    bash run.sh docs
set -euo pipefail
cd "$(dirname "$0")"
what="${1:-demo}"; shift || true

# System packages: Eigen and urdfdom (+ a compiler), through sudo when not root.
missing=()
for pkg in libeigen3-dev liburdfdom-dev g++ doctest-dev; do
  dpkg -s "$pkg" >/dev/null 2>&1 || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
fi

# Python environment and the (editable, release) build.
[ -x .venv/bin/python ] || "${PYTHON:-python3}" -m venv .venv
pip() { .venv/bin/python -m pip --disable-pip-version-check -q "$@"; }
stamp=".venv/.deps-$(sha1sum pyproject.toml | cut -c1-12)"
if [ ! -f "$stamp" ]; then
  pip install --upgrade pip
  pip install "scikit-build-core>=0.10" "pybind11>=2.12" cmake ninja
  pip install numpy casadi matplotlib tqdm pyyaml pytest pin example-robot-data "dask[distributed]" mujoco gymnasium coal trimesh pycollada fast-simplification
  touch "$stamp"
fi
pip install --no-build-isolation --no-deps -e .

# The tests of the HTML page run it in headless Chromium: install Debian's package when missing.
# Not fatal: without it those tests are skipped with the reason.
if [ "$what" = test ] && ! command -v chromium >/dev/null 2>&1; then
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  { $sudo apt-get update -qq && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium; } >/dev/null 2>&1 \
    || echo "run.sh: could not install chromium; the browser tests will be skipped" >&2
fi

case "$what" in
  demo) exec .venv/bin/python -m pyoptc demo "$@" ;;
  test)
    # The C++ library tested as C++ (tests/cpp, doctest + CTest), in a debug build so its
    # assertions are checked; then the Python suite.
    .venv/bin/cmake -S . -B build/cpp-tests -G Ninja -DCMAKE_BUILD_TYPE=Debug -DPYOPTC_PYTHON=OFF \
      -DPYOPTC_BUILD_TESTS=ON -DCMAKE_MAKE_PROGRAM="$PWD/.venv/bin/ninja" >/dev/null
    .venv/bin/cmake --build build/cpp-tests --target pyoptc_core_tests
    (cd build/cpp-tests && ../../.venv/bin/ctest --output-on-failure)
    exec .venv/bin/pytest -q "$@" ;;
  docs)
    # The documentation site (docs/, pyproject's docs extra): build/docs/html, the tutorials executed.
    pip install sphinx furo myst-parser sphinx-gallery
    exec bash scripts/build_docs.sh .venv/bin/python ;;
  *) echo "usage: bash run.sh demo|test|docs" >&2; exit 2 ;;
esac
