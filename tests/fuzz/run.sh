#!/usr/bin/env bash
# Fuzz for a while: bash tests/fuzz/run.sh [urdf|arrays|files|meshes] [seconds] (default: urdf 600).
# Needs atheris in .venv (.venv/bin/python -m pip install atheris; not a dependency of the package).
# The fuzzer runs in a child process; when an input crashes it (or runs > 10 s), libFuzzer writes
# the input to tests/fuzz/crashes/ and exits, and this loop starts it again on the grown corpus
# until the time is up. The log (executions, crashes) goes to tests/fuzz/corpus-<what>/log.
set -uo pipefail
cd "$(dirname "$0")/../.."
what="${1:-urdf}"; seconds="${2:-600}"
corpus="tests/fuzz/corpus-$what"; mkdir -p "$corpus" tests/fuzz/crashes
log="$corpus/log"; : > "$log"
if [ "$what" = urdf ]; then
  cp tests/fuzz/seeds/*.urdf pyoptc/models/*.urdf "$corpus"/
  .venv/bin/python - "$corpus" <<'PY'
import importlib.metadata as md, pathlib, shutil, sys
robots = pathlib.Path(md.distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots"))
for f in robots.rglob("*.urdf"):
    shutil.copy(f, pathlib.Path(sys.argv[1]) / f"erd-{f.parent.parent.name}-{f.name}")
PY
fi
if [ "$what" = meshes ]; then  # each seed: a byte naming its format (its index in MESH_FORMATS), then the file
  .venv/bin/python - "$corpus" <<'PY'
import importlib.metadata as md, json, pathlib, sys
import trimesh
from pyoptc.geometry.mesh_files import MESH_FORMATS
out = pathlib.Path(sys.argv[1])
box = trimesh.creation.box(extents=(0.1, 0.2, 0.3))
for i, kind in enumerate(MESH_FORMATS):
    if kind == "gltf":  # one triangle from the harness's part.bin
        data = json.dumps({"asset": {"version": "2.0"}, "buffers": [{"uri": "part.bin", "byteLength": 36}],
                           "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}],
                           "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                                          "max": [1, 1, 0], "min": [0, 0, 0]}],
                           "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": [{"mesh": 0}],
                           "scenes": [{"nodes": [0]}], "scene": 0})
    elif kind != "dae":
        data = box.export(file_type=kind)
    else:
        continue  # the DAE seeds are example-robot-data's
    data = data.encode() if isinstance(data, str) else data
    (out / f"box.{kind}").write_bytes(bytes([i]) + data)
robots = pathlib.Path(md.distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots"))
for f in sorted(robots.rglob("*")):
    kind = f.suffix.lower().lstrip(".")
    if kind in MESH_FORMATS and f.stat().st_size < 200_000:
        (out / f"erd-{f.parent.name}-{f.name}").write_bytes(bytes([MESH_FORMATS.index(kind)]) + f.read_bytes())
PY
fi
end=$(( $(date +%s) + seconds )); runs=0
while [ "$(date +%s)" -lt "$end" ]; do
  left=$(( end - $(date +%s) )); runs=$((runs + 1))
  nice -n 10 .venv/bin/python "tests/fuzz/fuzz_$what.py" "$corpus" -timeout=10 -rss_limit_mb=4096 \
    -max_len=262144 -max_total_time="$left" -artifact_prefix=tests/fuzz/crashes/ -print_final_stats=1 \
    >> "$log" 2>&1
  echo "=== fuzzer exited with status $? (run $runs)" >> "$log"
done
.venv/bin/python - "$log" "$seconds" <<'PY'
import re, sys
text = open(sys.argv[1], errors="replace").read()
sessions = text.split("=== fuzzer exited")
execs = sum(max([int(n) for n in re.findall(r"^#(\d+)", s, re.M)] or [0]) for s in sessions)
crashes = len(re.findall(r"Test unit written to .*crash-", text))
timeouts = len(re.findall(r"Test unit written to .*timeout-", text))
print(f"{execs} executions in {sys.argv[2]} s, {len(sessions) - 1} fuzzer runs, {crashes} crashes, {timeouts} timeouts")
PY
