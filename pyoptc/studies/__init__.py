"""pyoptc.studies: many trajectory optimizations at once: ``solve_many`` (problems solved on any
``concurrent.futures.Executor``, each result written into a folder as it arrives, resumable), and
study files (a base problem and a sweep of named parameters, ``Study``). The OCP itself is
pyoptc.ocp's: this package must not build or change a transcription other than through
``Problem`` and must not import the CLI.
"""
from .executors import SerialExecutor, default_executor
from .runner import solve_many
from .store import ResultFolder, load_rows, problem_hash
from .study import Study, example_robot_data_path, set_parameter
from .worker import COLUMNS, ERROR, WORKER_DIED, Result, clear_cache, solve_one

__all__ = ["COLUMNS", "ERROR", "WORKER_DIED", "Result", "ResultFolder", "SerialExecutor", "Study", "clear_cache",
           "default_executor", "example_robot_data_path", "load_rows", "problem_hash", "set_parameter", "solve_many",
           "solve_one"]
