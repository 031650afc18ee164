"""Many trajectory optimizations at once, on any ``concurrent.futures.Executor``, with nothing lost.

    from pyoptc.studies import solve_many
    for r in solve_many(problems, ids=names, out="study/"):     # a process pool by default
        print(r.id, r.status, r.cost)                           # streamed as they complete

    from dask.distributed import Client                         # or on a Dask cluster, unchanged:
    results = list(solve_many(problems, executor=Client("tcp://host:8786").get_executor(), out="study/"))

Each problem is solved by a worker (``Problem.solve`` with the problem's ``solver_options``),
checked there with the C++ core (:meth:`pyoptc.ocp.Solution.verify`), and sent back; the calling
process writes it to ``out`` as soon as it arrives:

- ``out/solutions/<id>.json`` (:meth:`Solution.to_json`; read with ``Solution.from_json``) and
  ``out/rows/<id>.json`` (its row of the table, the record that the problem is done), each written
  to a temporary file in the same folder and moved into place with ``os.replace`` (atomic);
- ``out/results.csv`` (and ``out/results.parquet`` when pyarrow is importable): one row per problem,
  columns id, status, success, cost, iterations, solve_time, build_time, wall_time, the verification
  residuals (rnea_defect, rollout_q_error, rollout_v_error, collocation_error, bound_violation,
  boundary_error), worker, error, finished, problem_hash, then the swept parameters (a list-valued
  parameter as name[0], name[1], ...). Rewritten from the rows (atomically) at most once a second and
  at the end, so it is never half-written; after a kill the next run rewrites it.

A re-run with the same ``out`` skips every problem with a row (``retry_failed=True`` solves the
failed ones again), so a study interrupted by Ctrl-C or a killed process resumes with each problem
solved exactly once. A row remembers a hash of its problem: a re-run whose problem under the same id
differs is refused (ValueError) rather than silently mixed. One ``solve_many`` at a time may write
to a folder (a lock file). Ctrl-C stops the batch at once: the workers of the default pool ignore
SIGINT and are ended, nothing half-done is recorded; when the calling process is killed, they end
by themselves within a second.

Failures do not stop the batch; they are rows with a status:

- IPOPT's status (e.g. ``Infeasible_Problem_Detected``, ``Maximum_Iterations_Exceeded``) and its
  message when the solver fails;
- ``"error"`` with the traceback when the worker raises (a bad problem, an exception anywhere);
- ``"worker_died"`` when the worker process dies (a crash, out of memory, os._exit). The default
  process pool is then replaced and the problems that were running are re-run one at a time, so
  only the one that kills its worker is recorded as died; with an executor passed in, a broken
  process pool cannot be restarted: the problems in flight are not recorded and ``solve_many``
  raises at the end (re-run to solve them). On Dask, a task whose workers keep dying fails with
  KilledWorker: recorded as ``"worker_died"``.

Workers keep a cache (per process, keyed by the parameters of the robot model solved on, locked
joints included; at most 32 transcriptions, least recently used dropped first): the CasADi
dynamics of a robot, and the transcription (NLP, derivatives, IPOPT instance) of a problem
structure on it, are built once per worker and reused by every later problem of that robot and
structure — only the numbers (start, goals, bounds, weights, horizon) change between them.

With the default process pool (``forkserver`` start method) or a Dask LocalCluster, a script that
calls ``solve_many`` needs the ``if __name__ == "__main__":`` guard.

This module is the loop (submit, collect, retry alone after a broken pool, record): what a worker
runs is worker.py, the folder is store.py, the pools are executors.py; it must not solve a problem
or write a file itself.
"""
from __future__ import annotations

import concurrent.futures as cf
import time
import warnings
from collections import deque
from concurrent.futures.process import BrokenProcessPool
from typing import Iterable, Iterator, Sequence

from ..ocp.problem import Problem
from .executors import SerialExecutor, default_executor, terminate
from .store import ID, ResultFolder, problem_hash
from .worker import ERROR, WORKER_DIED, Result, solve_one


def _check_ids(ids, n: int) -> list[str]:
    if ids is None:
        return [str(i) for i in range(n)]
    ids = [str(i) for i in ids]
    if len(ids) != n:
        raise ValueError(f"ids: {len(ids)} given for {n} problems")
    bad = [i for i in ids if not ID.fullmatch(i)]
    if bad:
        raise ValueError(f"ids must be file names (letters, digits, _ . = + , -; not starting with . or -), "
                         f"got {bad[:5]}")
    seen = set()
    dup = [i for i in ids if i in seen or seen.add(i)]
    if dup:
        raise ValueError(f"ids must be unique, repeated: {sorted(set(dup))[:5]}")
    return ids


def solve_many(problems: Iterable[Problem], ids: Sequence | None = None, executor: cf.Executor | None = None,
               out=None, progress: bool = True, *, params: Sequence[dict] | None = None, verify: bool = True,
               cache: bool = True, retry_failed: bool = False, workers: int | None = None,
               max_in_flight: int | None = None) -> Iterator[Result]:
    """Solve ``problems`` (pyoptc.ocp.Problem) on ``executor``; an iterator of :class:`Result` in the
    order they complete (iterate it to run the batch). See the module docstring.

    ids: file-name-safe unique strings (default "0", "1", ...); executor: any concurrent.futures
    Executor (default :func:`default_executor`: one process per core; ``SerialExecutor()`` solves in
    this process; a Dask ``Client.get_executor()``); out: folder for solutions and results (None:
    nothing written, nothing skipped); progress: tqdm bar; params: one dict per problem, the swept
    parameters, kept in the rows; verify: check each solution with the C++ core (residual columns);
    cache: reuse dynamics and transcriptions on the workers; retry_failed: with ``out``, solve again
    the problems recorded as failed; workers: processes of the default pool (default: one per core);
    max_in_flight: problems submitted at once (default 2 per worker of a process pool, 1 for a
    SerialExecutor, else 256).

    Raises ValueError at once for bad ids, params or a folder that holds other problems' results."""
    problems = list(problems)
    for k, p in enumerate(problems):
        if not isinstance(p, Problem):
            raise ValueError(f"problems[{k}] is a {type(p).__name__}, not a pyoptc.ocp.Problem")
    ids = _check_ids(ids, len(problems))
    params = [dict(p) for p in params] if params is not None else [{} for _ in problems]
    if executor is not None and workers is not None:
        raise ValueError("workers= sizes the default process pool: not with an executor")
    if len(params) != len(problems):
        raise ValueError(f"params: {len(params)} given for {len(problems)} problems")
    hashes = [problem_hash(p) for p in problems] if out is not None else [""] * len(problems)
    store = ResultFolder(out) if out is not None else None
    rows = store.open() if store else {}
    try:
        changed = [i for i, h in zip(ids, hashes) if i in rows and rows[i].get("problem_hash") != h]
        if changed:
            raise ValueError(f"{out} holds results for ids {changed[:5]}{' ...' if len(changed) > 5 else ''} of "
                             "other problems (their description changed): use another out folder or delete them")
    except BaseException:
        store.close()
        raise
    todo = [k for k, i in enumerate(ids) if i not in rows or (retry_failed and not rows[i].get("success"))]
    return _run(problems, ids, params, hashes, todo, executor, workers, store, rows, progress, verify, cache,
                max_in_flight)


def _submit(pool: cf.Executor, id: str, problem: Problem, verify: bool, cache: bool) -> cf.Future:
    """pool.submit(solve_one, ...); an executor that fails to take the task (e.g. Dask pickling the
    problem at once) gives a failed future, recorded as an "error" like any exception of a task."""
    try:
        return pool.submit(solve_one, id, problem, verify, cache)
    except BrokenProcessPool:
        raise
    except Exception as error:
        future = cf.Future()
        future.set_exception(error)
        return future


def _died(id: str, message: str) -> Result:
    return Result(id, WORKER_DIED, False, error=message)


def _run(problems, ids, params, hashes, todo, executor, workers, store, rows, progress, verify, cache, max_in_flight):
    from tqdm.auto import tqdm

    own = executor is None
    pool = default_executor(workers) if own and todo else executor
    limit = max_in_flight or (1 if isinstance(pool, SerialExecutor) else 2 * getattr(pool, "_max_workers", 128))
    queue, suspects = deque(todo), deque()
    alone: set[int] = set()  # problems re-run alone after a pool broke
    inflight: dict[cf.Future, int] = {}
    lost: list[str] = []  # not solved because a pool passed in broke
    failures, last_table = 0, time.monotonic()
    shown: set[str] = set()  # the workers' warnings shown so far
    bar = tqdm(total=len(todo), disable=not progress or not todo, unit="problem", desc="solve_many")
    broken = False  # the pool broke: submit nothing until its futures are collected and it is replaced
    try:
        while queue or suspects or inflight:
            if broken and not inflight:
                if not own:  # (a pool passed in cannot be restarted)
                    lost.extend(ids[k] for k in list(suspects) + list(queue))
                    break
                pool.shutdown(wait=False, cancel_futures=True)
                pool, broken = default_executor(pool._max_workers), False
            if not broken and suspects and not inflight:  # after a break: one at a time, alone
                k = suspects.popleft()
                alone.add(k)
                inflight[_submit(pool, ids[k], problems[k], verify, cache)] = k
            while not broken and not suspects and queue and len(inflight) < limit:
                k = queue[0]
                try:
                    inflight[_submit(pool, ids[k], problems[k], verify, cache)] = k
                except BrokenProcessPool:
                    broken = True
                    continue
                queue.popleft()
            if not inflight:
                continue
            done, _ = cf.wait(inflight, return_when=cf.FIRST_COMPLETED)
            for future in sorted(done, key=inflight.get):  # (submission order within one wakeup)
                k = inflight.pop(future)
                try:
                    result = future.result()
                except BrokenProcessPool:
                    broken = True
                    if not own:
                        lost.append(ids[k])
                        continue
                    if k not in alone:
                        suspects.append(k)
                        continue
                    result = _died(ids[k], "the worker process died while solving this problem (it was run "
                                           "alone in a new pool and killed that worker too)")
                except Exception as error:  # raised outside solve_one: unpickling, Dask's KilledWorker, ...
                    status = WORKER_DIED if type(error).__name__ == "KilledWorker" else ERROR
                    result = Result(ids[k], status, False, error=f"{type(error).__name__}: {error}")
                result.params = params[k]
                for text in getattr(result, "warnings", ()):  # each distinct warning of the workers once
                    if text not in shown:
                        shown.add(text)
                        warnings.warn(f"{text} (problem {result.id})", UserWarning, stacklevel=2)
                if store is not None:
                    rows[ids[k]] = store.save(result, hashes[k])
                failures += not result.success
                bar.update(1)
                bar.set_postfix(failed=failures, refresh=False)
                yield result
            if store is not None and time.monotonic() - last_table > 1.0:
                store.write_tables(rows, ids)
                last_table = time.monotonic()
    except BaseException:  # Ctrl-C, or the caller stopped iterating: nothing more is recorded
        for future in inflight:
            future.cancel()
        if own and pool is not None:
            terminate(pool)
        raise
    finally:
        bar.close()
        if own and pool is not None:
            pool.shutdown(wait=False, cancel_futures=True)
        if store is not None:
            store.write_tables(rows, ids)
            store.close()
    if lost:
        raise BrokenProcessPool(f"the executor's process pool broke (a worker died) with {len(lost)} problem(s) "
                                f"not solved: {lost[:5]}{' ...' if len(lost) > 5 else ''}; they are not recorded: "
                                "re-run (with the default executor, which replaces a broken pool and records the "
                                "problem that kills its worker)")
