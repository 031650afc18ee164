#!/usr/bin/env bash
# Fuzz for a while: bash tests/fuzz/run.sh [urdf|arrays] [seconds] (default: urdf 600).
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
