"""Study throughput (pyoptc.studies.solve_many): 100 small problems solved directly, through solve_many serially, on 2 worker
processes and on a Dask LocalCluster of 2 workers; the executor's per-problem overhead; the
per-worker cache.

Problems: a planar 2-joint arm (0.3 m links, point masses, gravity), from rest at 0 to rest at
(g, -g / 2), minimum integral of tau^T tau, N = 10, Hermite-Simpson, T = 1 s; 25 goals g x 4
link masses (4 robots, so a worker's cache serves 25 problems per robot).

Rows (wall time for all problems, problems/s, and per problem):
  direct              for p in problems: p.solve()  (each Problem builds its own NLP)
  serial, no cache    solve_many(SerialExecutor(), cache=False, verify=False)  -- same work as direct
  serial, cached      solve_many(SerialExecutor(), verify=False): NLPs built once per robot
  serial, full        + verify=True (C++ checks) + out= (atomic files, results.csv)
  1 process, no cache solve_many on a 1-worker process pool: the executor path's overhead over direct
  2 processes         solve_many(workers=2), cached, verified, out=
  dask 2 workers      solve_many(Client(LocalCluster(2)).get_executor()), cached, verified, out=
Pools and clusters are started (and warmed up) before their clock starts; their start-up is a row of
its own. Each row is the best of 2 runs (a fresh pool / cluster / empty cache for each). The last
column, overhead per problem = (wall time x workers - time inside solve_one on the workers) / problems:
submission, pickling, transport, the caller writing the files, idle workers.

    .venv/bin/python benchmarks/bench_studies.py [--n 100] [--no-dask]

The machine is shared with other jobs: compare rows of one run, as ratios; numbers are noisy.
"""
from __future__ import annotations

import argparse
import contextlib
import shutil
import sys
import tempfile
import time
from pathlib import Path


from pyoptc.studies import SerialExecutor, clear_cache, default_executor, solve_many

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from small_problems import reach  # noqa: E402


def problems(n: int):
    return [reach(goal=0.2 + 0.04 * (i % 25), mass=1.0 + 0.25 * (i // 25 % 4)) for i in range(n)]


def warm(executor, workers: int) -> float:
    """Start the workers (and import pyoptc on them) before timing; returns the seconds it took."""
    started = time.perf_counter()
    list(solve_many(problems(workers), executor=executor, progress=False, verify=False, cache=False))
    return time.perf_counter() - started


REPEAT = 2


def timed(label: str, run, n: int, rows: list, before=None, workers: int = 1) -> float:
    """Best of REPEAT runs (``before`` runs untimed ahead of each: clearing a cache or a folder). For
    solve_many runs, also the overhead per problem: wall time x workers - time spent inside solve_one
    on the workers (Result.wall_time), over n: submission, pickling, transport, writing the files."""
    best, overhead = float("inf"), float("nan")
    for _ in range(REPEAT):
        if before is not None:
            before()
        started = time.perf_counter()
        results = run()
        elapsed = time.perf_counter() - started
        bad = [r for r in results if not getattr(r, "success", True)]
        assert len(results) == n and not bad, (label, len(results), bad[:1])
        if elapsed < best:
            best = elapsed
            busy = [r.wall_time for r in results if hasattr(r, "wall_time")]
            overhead = (elapsed * workers - sum(busy)) / n if busy else float("nan")
    rows.append((label, best, n, overhead))
    return best


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=100)
    parser.add_argument("--no-dask", action="store_true")
    args = parser.parse_args(argv)
    n, rows = args.n, []
    tmp = Path(tempfile.mkdtemp(prefix="bench_studies_"))

    fresh = lambda name: lambda: shutil.rmtree(tmp / name, ignore_errors=True)  # noqa: E731
    problems(2)[0].solve()  # (imports and first-use costs out of the clock)
    timed("direct (Problem.solve each)", lambda: [p.solve() for p in problems(n)], n, rows)
    rows[-1] = rows[-1][:3] + (None,)
    timed("serial, no cache", lambda: list(solve_many(problems(n), executor=SerialExecutor(), progress=False,
                                                      verify=False, cache=False)), n, rows)
    timed("serial, cached", lambda: list(solve_many(problems(n), executor=SerialExecutor(), progress=False,
                                                    verify=False)), n, rows, before=clear_cache)
    timed("serial, cached, verify + out", lambda: list(solve_many(problems(n), executor=SerialExecutor(),
                                                                  progress=False, out=tmp / "serial")), n, rows,
          before=lambda: (clear_cache(), fresh("serial")()))

    with default_executor(1) as pool:
        rows.append(("  (start-up: 1 process)", warm(pool, 1), 0, None))
        timed("1 process, no cache", lambda: list(solve_many(problems(n), executor=pool, progress=False,
                                                             verify=False, cache=False)), n, rows)

    # A fresh pool / cluster per repetition (each worker's cache starts empty), started before the clock.
    def on_fresh(label: str, make, name: str, workers: int = 2) -> None:
        best = (float("inf"), 0.0, 0.0)  # (solve wall time, start-up, overhead per problem)
        for _ in range(REPEAT):
            fresh(name)()
            started = time.perf_counter()
            with make() as executor:
                startup = time.perf_counter() - started + warm(executor, workers)
                clock = time.perf_counter()
                results = list(solve_many(problems(n), executor=executor, progress=False, out=tmp / name))
                elapsed = time.perf_counter() - clock
            assert len(results) == n and all(r.success for r in results), label
            if elapsed < best[0]:
                best = (elapsed, startup, (elapsed * workers - sum(r.wall_time for r in results)) / n)
        rows.append((f"  (start-up: {label.split(',')[0]})", best[1], 0, None))
        rows.append((label, best[0], n, best[2]))

    on_fresh("2 processes, cached, verify + out", lambda: default_executor(2), "pool2")
    if not args.no_dask:
        from dask.distributed import Client, LocalCluster

        @contextlib.contextmanager
        def dask_executor():
            with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                              dashboard_address=None) as cluster, Client(cluster) as client:
                yield client.get_executor()

        on_fresh("dask 2 workers, cached, verify + out", dask_executor, "dask")

    base = {label: t for label, t, _, _ in rows}
    direct = base["direct (Problem.solve each)"]
    print(f"{n} problems (2-joint arm, N = 10, 4 robots): best of {REPEAT} runs")
    print(f"{'':46s} {'total [s]':>9s} {'problems/s':>10s} {'ms/problem':>10s} {'/ direct':>8s} "
          f"{'overhead ms/problem':>19s}")
    for label, t, count, overhead in rows:
        if count:
            extra = "" if overhead is None or overhead != overhead else f"{1e3 * overhead:19.1f}"
            print(f"{label:46s} {t:9.2f} {count / t:10.1f} {1e3 * t / count:10.1f} {t / direct:8.2f} {extra}")
        else:
            print(f"{label:46s} {t:9.2f}")
    saved = (base["serial, no cache"] - base["serial, cached"]) / n
    print("\noverhead = (wall time x workers - time inside solve_one on the workers) / problems: what the executor "
          "path adds to a direct solve (submission, pickling, transport, the caller writing files, idle workers)")
    print(f"per-worker cache saves {1e3 * saved:.1f} ms/problem "
          f"({100 * saved * n / base['serial, no cache']:.0f}% of the uncached serial time)")
    print("(shared machine: noisy; compare within this run)")


if __name__ == "__main__":
    main()
