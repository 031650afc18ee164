"""The folder a study writes: ``solutions/<id>.json`` and ``rows/<id>.json`` (the row marks the problem
done) written atomically as each result arrives, ``results.csv`` (and ``results.parquet`` with
pyarrow) rewritten from the rows, and a lock file so that one ``solve_many`` at a time writes there.
Reading a folder back (``load_rows``) only parses JSON. This module must not solve or schedule
anything, and writes nowhere but inside its folder.
"""
from __future__ import annotations

import csv
import hashlib
import json
import os
import pickle
import warnings
from datetime import datetime, timezone
from pathlib import Path
from typing import Sequence

from ..ocp.problem import Problem
from .worker import COLUMNS, Result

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


class ResultFolder:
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
        """Release the folder's lock (another solve_many may then write to it)."""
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
