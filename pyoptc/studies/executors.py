"""Where the problems of a study run: ``SerialExecutor`` (each task in the calling thread, for
debugging and the serial baseline) and ``default_executor`` (a process pool, one worker per core,
forkserver start method, whose workers ignore Ctrl-C, run single-threaded BLAS and end by themselves
when the process that started them is gone). Any other ``concurrent.futures.Executor`` (a Dask
``Client.get_executor()``) works as well. This module only starts and stops workers: it must not
know what a task solves.
"""
from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import signal
import threading
import time


class SerialExecutor(cf.Executor):
    """Runs each task in the calling thread when it is submitted (for debugging, and the serial baseline)."""

    def submit(self, fn, /, *args, **kwargs) -> cf.Future:
        future = cf.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as error:  # noqa: B036  (handed to the caller through the future, as a pool does)
            future.set_exception(error)
        return future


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


def terminate(pool: cf.ProcessPoolExecutor) -> None:
    """End the workers of our own pool now (their running solves would only be thrown away)."""
    if hasattr(pool, "terminate_workers"):  # Python >= 3.14
        pool.terminate_workers()
        return
    for process in list(getattr(pool, "_processes", {}).values()):
        process.terminate()
