"""pyoptc.studies: many trajectory optimizations at once: ``solve_many`` (problems solved on any
``concurrent.futures.Executor``, each result written into a folder as it arrives, resumable), and
study files (a base problem and a sweep of named parameters, ``Study``). The OCP itself is
pyoptc.ocp's: this package must not build or change a transcription other than through
``Problem`` and must not import the CLI.
"""
from .runner import (COLUMNS, ERROR, WORKER_DIED, Result, SerialExecutor, clear_cache, default_executor, load_rows,
                     problem_hash, solve_many, solve_one)
from .study import Study, set_parameter

__all__ = ["COLUMNS", "ERROR", "WORKER_DIED", "Result", "SerialExecutor", "Study", "clear_cache", "default_executor",
           "load_rows", "problem_hash", "set_parameter", "solve_many", "solve_one"]
