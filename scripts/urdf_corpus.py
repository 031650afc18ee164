"""A held-out corpus: every URDF under the given folders through ``pyoptc info`` and ``pyoptc check
--samples 2`` (the CLI's own main(), files in chunks of 10 per child process: a crash names its file and
the rest of its chunk goes on in a new process), two chunks at a time. Prints one line per file (exit
statuses, seconds, the first error line) and the counts of (info, check) exit statuses: 0 everywhere but
files urdfdom refuses (2, with its reason). For example, example-robot-data and pybullet_data:

    .venv/bin/python scripts/urdf_corpus.py $(python -c "import sys; sys.path.insert(0, 'tests'); \
        from robots import ROBOTS_DIR; print(ROBOTS_DIR)") path/to/pybullet_data
"""
import collections
import concurrent.futures as cf
import json
import random
import subprocess
import sys
from pathlib import Path

DRIVER = r'''
import contextlib, io, json, sys, time
from pyoptc.cli import main
for path in sys.argv[1:]:
    print(json.dumps({"start": path}), flush=True)
    out, t0 = {"path": path}, time.time()
    for name, argv in (("info", ["info", path]), ("check", ["check", path, "--samples", "2"])):
        err = io.StringIO()
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
            rc = main(argv)
        out[name] = [rc, [l for l in err.getvalue().splitlines() if "error" in l or "failed" in l][:1]]
    out["seconds"] = time.time() - t0
    print(json.dumps(out), flush=True)
'''


def chunk(paths):
    """The results of ``paths``, one child process at a time (a new one after a crash, without its file)."""
    results, todo = [], list(paths)
    while todo:
        try:
            done = subprocess.run([sys.executable, "-c", DRIVER, *map(str, todo)], capture_output=True, text=True,
                                  timeout=3600)
            lines, rc, tail = done.stdout.splitlines(), done.returncode, done.stderr.strip()[-300:]
        except subprocess.TimeoutExpired as e:
            out = e.stdout.decode() if isinstance(e.stdout, bytes) else (e.stdout or "")
            lines, rc, tail = out.splitlines(), "timeout", ""
        started = None
        for line in lines:
            d = json.loads(line)
            if "start" in d:
                started = d["start"]
            else:
                results.append(d)
                started = None
        finished = {r["path"] for r in results}
        if started is not None:  # it died on this file
            results.append({"path": started, "info": [f"crash {rc}", [tail]], "check": ["crash", []], "seconds": 0})
            finished.add(started)
        todo = [p for p in todo if str(p) not in finished]
        if started is None and todo:  # (died outside a file: report the rest)
            for p in todo:
                results.append({"path": str(p), "info": [f"lost {rc}", [tail]], "check": ["lost", []], "seconds": 0})
            todo = []
    return results

def main(folders) -> None:
    files = sorted(p for folder in folders for p in Path(folder).rglob("*.urdf"))
    order = files[:]
    random.Random(0).shuffle(order)  # (the big robots spread over the run: a partial run is a sample)
    chunks = [order[i:i + 10] for i in range(0, len(order), 10)]
    counts = collections.Counter()
    with cf.ThreadPoolExecutor(2) as pool:
        for results in (f.result() for f in cf.as_completed([pool.submit(chunk, c) for c in chunks])):
            for r in results:
                key = (str(r["info"][0]), str(r["check"][0]))
                counts[key] += 1
                first = (r["info"][1] + r["check"][1])[:1]
                print(f"{r['path']}\tinfo={key[0]}\tcheck={key[1]}\t{r['seconds']:.1f}s\t{first}", flush=True)
    print(f"{len(files)} files; (info, check) exit statuses:", dict(counts), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
