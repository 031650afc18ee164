"""Many trajectory optimizations at once, on any ``concurrent.futures.Executor``, with nothing lost.

    from pyoptc.batch import solve_many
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
"""
from __future__ import annotations

import concurrent.futures as cf
import csv
import hashlib
import json
import multiprocessing
import os
import pickle
import re
import signal
import socket
import threading
import time
import traceback
import warnings
from collections import OrderedDict, deque
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Iterable, Iterator, Sequence

from .ocp.dynamics import RobotDynamics
from .ocp.problem import Problem
from .ocp.solution import Solution

ERROR = "error"
WORKER_DIED = "worker_died"
#: Columns of results.csv before the swept parameters.
COLUMNS = ("id", "status", "success", "cost", "iterations", "solve_time", "build_time", "wall_time", "rnea_defect",
           "rollout_q_error", "rollout_v_error", "collocation_error", "bound_violation", "boundary_error", "worker",
           "error", "finished", "problem_hash")
_ID = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.=+,-]{0,199}")
_NAN = float("nan")


@dataclass
class Result:
    """One problem's outcome.

    id; status (IPOPT's return status, "error" or "worker_died"); success; cost (nan unless solved
    or failed with a finite iterate); solution (a :class:`pyoptc.ocp.Solution`, or None after an
    error); error (None on success; IPOPT's message, or the traceback); iterations; solve_time [s]
    (IPOPT); build_time [s] (NLP and solver built for this problem: 0 when the worker's cache had
    them); wall_time [s] (on the worker, everything); verification (residuals of Solution.verify,
    see COLUMNS); params (the swept parameters given to solve_many); worker ("host:pid")."""

    id: str
    status: str
    success: bool
    cost: float = _NAN
    solution: Solution | None = None
    error: str | None = None
    iterations: int = 0
    solve_time: float = _NAN
    build_time: float = _NAN
    wall_time: float = _NAN
    verification: dict = field(default_factory=dict)
    params: dict = field(default_factory=dict)
    worker: str = ""

    def row(self) -> dict:
        """The row of results.csv (without finished / problem_hash, added when written)."""
        return {"id": self.id, "status": self.status, "success": self.success, "cost": self.cost,
                "iterations": self.iterations, "solve_time": self.solve_time, "build_time": self.build_time,
                "wall_time": self.wall_time, **{k: self.verification.get(k, _NAN) for k in COLUMNS[8:14]},
                "worker": self.worker, "error": self.error or "", "params": dict(self.params)}


class SerialExecutor(cf.Executor):
    """Runs each task in the calling thread when it is submitted (for debugging, and the serial baseline)."""

    def submit(self, fn, /, *args, **kwargs) -> cf.Future:
        future = cf.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as error:  # noqa: B036  (handed to the caller through the future, as a pool does)
            future.set_exception(error)
        return future


# =============================================================================== worker side

class _Cache:
    """Per-process cache: robot key -> RobotDynamics; (robot, discretization, structure, options) -> Transcription."""

    def __init__(self, size: int = 32):  # (a Panda transcription with N = 20 holds ~7 MB)
        self.size = size
        self.dynamics: OrderedDict = OrderedDict()
        self.transcriptions: OrderedDict = OrderedDict()

    def _get(self, table: OrderedDict, key, build):
        if key in table:
            table.move_to_end(key)
            return table[key]
        value = table[key] = build()
        while len(table) > self.size:
            table.popitem(last=False)
        return value

    def solve(self, problem: Problem) -> Solution:
        """problem.solve(), reusing what an earlier problem of the same robot (and structure) built."""
        robot = hashlib.sha1(pickle.dumps(problem.reduced_model.to_state())).hexdigest()
        dynamics = self._get(self.dynamics, robot, lambda: RobotDynamics.from_model(problem.reduced_model))
        spec = problem.spec()  # (checks and diagnosis; the rest reads only this value)
        ipopt, options = spec.options()  # (as Problem.solve uses them)
        if spec.custom_costs or spec.path_constraints:  # (their functions are per problem object)
            return problem.transcribe(casadi_dynamics=dynamics, **options).solve(spec, ipopt_options=ipopt)
        key = (robot, problem.discretization(), spec.structure, repr(sorted(options.items())))
        transcription = self._get(self.transcriptions, key,
                                  lambda: problem.transcribe(casadi_dynamics=dynamics, **options))
        return transcription.solve(spec, ipopt_options=ipopt)


_CACHE = _Cache()


def clear_cache() -> None:
    """Empty this process's cache of dynamics and transcriptions (see the module docstring)."""
    _CACHE.dynamics.clear()
    _CACHE.transcriptions.clear()


def _residuals(solution: Solution) -> dict:
    """The verification residuals of a solution with a finite trajectory (nan where it has none)."""
    try:
        v = solution.verify()
    except Exception:  # a non-finite iterate: nothing to verify
        return {}
    return {"rnea_defect": v.rnea_defect, "rollout_q_error": v.rollout_q_error, "rollout_v_error": v.rollout_v_error,
            "collocation_error": float(v.collocation_error.sum()),
            "bound_violation": max(v.bound_violation.values(), default=0.0),
            "boundary_error": max(v.boundary_error.values(), default=0.0)}


def solve_one(id: str, problem: Problem, verify: bool = True, cache: bool = True) -> Result:
    """Solve one problem on this process (what a worker runs); exceptions become an "error" Result."""
    started = time.perf_counter()
    worker = f"{socket.gethostname()}:{os.getpid()}"
    try:
        solution = _CACHE.solve(problem) if cache else problem.solve()
        if solution.status == "User_Requested_Stop":  # Ctrl-C inside IPOPT: interrupted, not a result to record
            raise KeyboardInterrupt(f"problem {id} interrupted")
        residuals = _residuals(solution) if verify else {}
    except Exception as error:
        return Result(id, ERROR, False, error=f"{type(error).__name__}: {error}\n{traceback.format_exc()}",
                      wall_time=time.perf_counter() - started, worker=worker)
    return Result(id, solution.status, solution.success, cost=solution.cost, solution=solution,
                  error=None if solution.success else solution.message, iterations=solution.iterations,
                  solve_time=solution.solve_time, build_time=solution.build_time,
                  wall_time=time.perf_counter() - started, verification=residuals, worker=worker)


def _watch_parent(parent: int) -> None:
    """A worker of the default pool ends when the process that started it is gone (even after SIGKILL)."""
    def watch():
        while True:
            time.sleep(0.5)
            try:
                os.kill(parent, 0)  # (the worker's own parent is the forkserver: watch the caller itself)
            except ProcessLookupError:
                os._exit(1)
            except PermissionError:  # (alive, another user's: cannot happen for our parent)
                pass

    os.environ.setdefault("OMP_NUM_THREADS", "1")  # one solve per core: no threads inside the solver
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the caller's: it stops the batch and ends the pool
    threading.Thread(target=watch, daemon=True).start()


def default_executor(workers: int | None = None) -> cf.ProcessPoolExecutor:
    """A process pool with one worker per core available to this process (forkserver start method)."""
    if workers is None:
        workers = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    method = "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"
    return cf.ProcessPoolExecutor(max_workers=max(1, int(workers)), mp_context=multiprocessing.get_context(method),
                                  initializer=_watch_parent, initargs=(os.getpid(),))


# =============================================================================== the folder

def _atomic_write(path: Path, write) -> None:
    """write(temporary path), fsync, then os.replace onto ``path`` (same folder: atomic)."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        write(tmp)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def _flat_params(params: dict) -> dict:
    out = {}
    for name, value in params.items():
        if isinstance(value, (list, tuple)):
            out.update((f"{name}[{k}]", x) for k, x in enumerate(value))
        else:
            out[name] = value
    return out


class _Store:
    """The output folder: solutions/, rows/, results.csv (+ .parquet), a lock file."""

    def __init__(self, out):
        self.root = Path(out)
        self.solutions, self.rows_dir = self.root / "solutions", self.root / "rows"
        self._lock = None
        self._parquet_warned = False

    def open(self) -> dict:
        """Create the folder, take the lock, remove temporary files of an interrupted run; return the rows."""
        import fcntl

        for folder in (self.root, self.solutions, self.rows_dir):
            folder.mkdir(parents=True, exist_ok=True)
        self._lock = open(self.root / ".lock", "w")
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            self._lock.close()
            self._lock = None
            raise ValueError(f"{self.root}: another solve_many is writing to this folder") from None
        for folder in (self.root, self.solutions, self.rows_dir):
            for tmp in folder.glob(".*.tmp"):
                tmp.unlink()
        rows = {}
        for path in self.rows_dir.glob("*.json"):
            try:
                rows[path.stem] = json.loads(path.read_text())
            except (OSError, ValueError):  # (cannot happen with atomic writes; solve it again)
                continue
        return rows

    def close(self) -> None:
        if self._lock is not None:
            self._lock.close()
            self._lock = None

    def save(self, result: Result, problem_hash: str) -> dict:
        """Write the solution, then the row (the row marks the problem done). Returns the row."""
        if result.solution is not None:
            _atomic_write(self.solutions / f"{result.id}.json", result.solution.to_json)
        row = {**result.row(), "finished": datetime.now(timezone.utc).isoformat(timespec="milliseconds"),
               "problem_hash": problem_hash}
        text = json.dumps(row, default=str)  # (Python's json writes nan / inf, read back by json.loads)
        _atomic_write(self.rows_dir / f"{result.id}.json", lambda p: p.write_text(text))
        return row

    def write_tables(self, rows: dict, order: Sequence[str]) -> None:
        """results.csv (and results.parquet with pyarrow) from the rows: the study's ids in order, then others."""
        ids = [i for i in order if i in rows] + sorted(set(rows) - set(order))
        records = [{**{k: v for k, v in rows[i].items() if k != "params"}, **_flat_params(rows[i].get("params", {}))}
                   for i in ids]
        columns = list(COLUMNS) + [c for c in dict.fromkeys(k for r in records for k in r) if c not in COLUMNS]

        def write_csv(path):
            with open(path, "w", newline="") as f:
                writer = csv.DictWriter(f, columns, restval="")
                writer.writeheader()
                writer.writerows(records)

        _atomic_write(self.root / "results.csv", write_csv)
        try:
            import pyarrow
            import pyarrow.parquet
        except ImportError:
            return
        try:
            table = pyarrow.Table.from_pylist([{c: r.get(c) for c in columns} for r in records]) if records else \
                pyarrow.table({c: [] for c in columns})
        except (pyarrow.ArrowException, TypeError, ValueError) as error:  # e.g. a parameter both text and number
            if not self._parquet_warned:
                warnings.warn(f"results.parquet not written ({error}); results.csv has every row", UserWarning)
                self._parquet_warned = True
            (self.root / "results.parquet").unlink(missing_ok=True)  # (no stale table beside the CSV)
            return
        _atomic_write(self.root / "results.parquet", lambda p: pyarrow.parquet.write_table(table, p))


def load_rows(out) -> list[dict]:
    """The rows recorded in ``out`` (one dict per problem done), sorted by id."""
    rows_dir = Path(out) / "rows"
    return [json.loads(p.read_text()) for p in sorted(rows_dir.glob("*.json"))]


def problem_hash(problem: Problem) -> str:
    """A hash of the problem's description (its JSON when it has one, else its pickle)."""
    try:
        data = json.dumps(problem.to_dict(), sort_keys=True, default=str).encode()
    except ValueError:  # custom costs: not data
        data = pickle.dumps(problem)
    return hashlib.sha1(data).hexdigest()


# =============================================================================== the loop

def _check_ids(ids, n: int) -> list[str]:
    if ids is None:
        return [str(i) for i in range(n)]
    ids = [str(i) for i in ids]
    if len(ids) != n:
        raise ValueError(f"ids: {len(ids)} given for {n} problems")
    bad = [i for i in ids if not _ID.fullmatch(i)]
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
    store = _Store(out) if out is not None else None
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


def _terminate(pool: cf.ProcessPoolExecutor) -> None:
    """End the workers of our own pool now (their running solves would only be thrown away)."""
    if hasattr(pool, "terminate_workers"):  # Python >= 3.14
        pool.terminate_workers()
        return
    for process in list(getattr(pool, "_processes", {}).values()):
        process.terminate()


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
            _terminate(pool)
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
