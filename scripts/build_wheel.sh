#!/usr/bin/env bash
# Build pyoptc's release files into dist/: the sdist, and from it a portable binary wheel (the core
# compiled for x86-64-v2 and x86-64-v3, chosen at import) repaired by auditwheel into a manylinux wheel
# with urdfdom, console_bridge and tinyxml bundled. docs/release.md.
#   bash scripts/build_wheel.sh [--from-tree] [OUT_DIR]
#     --from-tree  build the wheel from the working tree in build/wheel/ (incremental; a release is
#                  built from the sdist, which also proves the sdist complete)
# Tools (build, auditwheel, patchelf) come from pip into build/release-tools; the wheel's build
# requirements (pyproject.toml) into pip's isolated build environment. Needs a C++17 compiler; Eigen
# and urdfdom from the system (Debian: libeigen3-dev liburdfdom-dev) or, without them, from pip.
set -euo pipefail
cd "$(dirname "$0")/.."
from_tree=0
if [ "${1:-}" = --from-tree ]; then from_tree=1; shift; fi
out="${1:-dist}"

tools=build/release-tools
[ -x "$tools/bin/python" ] || "${PYTHON:-python3}" -m venv "$tools"
"$tools/bin/python" -m pip --disable-pip-version-check -q install build auditwheel patchelf

raw="$out/raw"
rm -rf "$raw" && mkdir -p "$raw"
rm -f "$out"/pyoptc-*.whl "$out"/pyoptc-*.tar.gz
if [ "$from_tree" = 1 ]; then
  "$tools/bin/python" -m build --sdist --outdir "$out" .
  "$tools/bin/python" -m build --wheel --outdir "$raw" .
else
  "$tools/bin/python" -m build --outdir "$raw" .   # (the sdist, then the wheel built from it)
  mv "$raw"/pyoptc-*.tar.gz "$out"/
fi
# manylinux: the lowest policy the wheel's symbols allow; the libraries outside the policy are copied
# into pyoptc.libs/ (renamed with their hash) and the extensions' RPATH points at them
PATH="$PWD/$tools/bin:$PATH" "$tools/bin/auditwheel" repair --wheel-dir "$out" "$raw"/pyoptc-*.whl
wheel=$(ls "$out"/pyoptc-*manylinux*.whl)
"$tools/bin/auditwheel" show "$wheel"
echo "built: $(ls "$out"/pyoptc-*.tar.gz) $wheel"
