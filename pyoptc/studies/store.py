"""The folder a study writes: ``solutions/<id>.json`` and ``rows/<id>.json`` (the row marks the problem
done) written atomically as each result arrives, ``results.csv`` (and ``results.parquet`` with
pyarrow) rewritten from the rows, and a lock file so that one ``solve_many`` at a time writes there.

A folder may come from someone else (a study to resume), so it is data: every file is opened
relative to the folder's own descriptors, never through a symbolic link (O_NOFOLLOW): a symbolic
link among the store's entries (.lock, solutions/, rows/, results.*, or any entry of solutions/ and
rows/) is refused with a ValueError naming it. Writes go to a temporary file created in the same
folder (O_CREAT | O_EXCL | O_NOFOLLOW), fsynced, then renamed over the name (os.replace: atomic, and
a link under that name is replaced, not followed); file names are problem ids, which must be plain
names (``check_id``: no path, no "..", no NUL). Reading a folder back (``load_rows``) reads only
regular files of at most 1 MiB each and only parses JSON. This module must not solve or schedule
anything, and writes nowhere but inside its folder.
"""
from __future__ import annotations

import contextlib
import csv
import errno
import hashlib
import io
import json
import os
import pickle
import re
import tempfile
import warnings
from datetime import datetime, timezone
from pathlib import Path
from typing import Sequence

from .._files import read_bytes
from ..ocp.problem import Problem
from .worker import COLUMNS, Result

#: A problem id, also a file name: letters, digits, _ . = + , - (not starting with . or -), up to 200.
ID = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.=+,-]{0,199}")
#: Largest row file read back [bytes].
MAX_ROW_BYTES = 2**20
_NOFOLLOW = os.O_NOFOLLOW | getattr(os, "O_CLOEXEC", 0)
_OWN_ENTRIES = (".lock", "solutions", "rows", "results.csv", "results.parquet")


def check_id(id_: str) -> str:
    """``id_`` if it is a plain file name (see ID), else ValueError."""
    if not isinstance(id_, str) or not ID.fullmatch(id_):
        raise ValueError(f"problem id {id_!r} is not a plain file name (letters, digits, _ . = + , -; not starting "
                         "with . or -; no path)")
    return id_


def _refused(folder: str, name: str, why: str) -> ValueError:
    return ValueError(f"{folder}/{name}: {why} (refused: a result folder may come from someone else; remove it or "
                      "use another out folder)")


def _subfolder(root: int, name: str, shown: str) -> int:
    """The descriptor of folder ``name`` inside the folder ``root`` (made if missing), never through a link."""
    with contextlib.suppress(FileExistsError):
        os.mkdir(name, 0o777, dir_fd=root)
    try:
        return os.open(name, os.O_RDONLY | os.O_DIRECTORY | _NOFOLLOW, dir_fd=root)
    except OSError as error:
        if error.errno in (errno.ELOOP, errno.ENOTDIR):
            raise _refused(shown, name, "a symbolic link or not a folder") from None
        raise


def _no_links(folder: int, shown: str, names=None) -> None:
    """ValueError if an entry of ``folder`` (those in ``names``, or all) is a symbolic link."""
    with os.scandir(folder) as entries:
        for entry in entries:
            if (names is None or entry.name in names) and entry.is_symlink():
                raise _refused(shown, entry.name, "a symbolic link")


def _atomic_write(folder: int, name: str, write) -> None:
    """write(binary file) into a new temporary file of ``folder``, fsync, then os.replace onto ``name``."""
    tmp = f".{name}.{os.getpid()}.tmp"
    with contextlib.suppress(FileNotFoundError):
        os.unlink(tmp, dir_fd=folder)
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW, 0o644, dir_fd=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, name, src_dir_fd=folder, dst_dir_fd=folder)
    finally:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp, dir_fd=folder)


def _solution_json(solution) -> bytes:
    """The bytes Solution.to_json writes (into a private temporary folder, read back)."""
    with tempfile.TemporaryDirectory(prefix="pyoptc-solution-") as folder:  # (mode 0700)
        path = Path(folder) / "solution.json"
        solution.to_json(path)
        return read_bytes(path, "solution", 1 << 40, follow_symlinks=False)


def _read_rows(rows: int, shown: str) -> dict:
    """{id: row} of the regular files ``<id>.json`` in the folder ``rows`` (symbolic links and other kinds of
    entries under such names are refused; an unreadable row is left out: its problem is solved again)."""
    out = {}
    for name in sorted(os.listdir(rows)):
        stem, dot, ext = name.rpartition(".")
        if not dot or ext != "json" or not ID.fullmatch(stem):
            continue
        try:
            data = read_bytes(name, f"{shown}/{name}", MAX_ROW_BYTES, dir_fd=rows, follow_symlinks=False)
        except ValueError as error:  # a link, a folder, a FIFO, too large
            raise ValueError(f"{error} (a result folder may come from someone else)") from None
        try:
            row = json.loads(data)
        except (ValueError, RecursionError):  # (cannot happen with atomic writes; solve it again)
            continue
        if isinstance(row, dict):
            out[stem] = row
    return out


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
        self._fds: dict[str, int] = {}
        self._lock = None
        self._parquet_warned = False

    def open(self) -> dict:
        """Create the folder, take the lock, remove temporary files of an interrupted run; return the rows."""
        import fcntl

        shown = str(self.root)
        self.root.mkdir(parents=True, exist_ok=True)
        try:
            root = self._fds["root"] = os.open(self.root, os.O_RDONLY | os.O_DIRECTORY | getattr(os, "O_CLOEXEC", 0))
            _no_links(root, shown, _OWN_ENTRIES)
            try:
                lock = os.open(".lock", os.O_RDWR | os.O_CREAT | _NOFOLLOW, 0o644, dir_fd=root)
            except OSError as error:
                if error.errno == errno.ELOOP:
                    raise _refused(shown, ".lock", "a symbolic link") from None
                raise
            try:
                fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError:
                os.close(lock)
                raise ValueError(f"{self.root}: another solve_many is writing to this folder") from None
            self._lock = lock
            for name in ("solutions", "rows"):
                self._fds[name] = _subfolder(root, name, shown)
                _no_links(self._fds[name], f"{shown}/{name}")
            for fd in self._fds.values():
                for name in os.listdir(fd):
                    if name.startswith(".") and name.endswith(".tmp"):
                        os.unlink(name, dir_fd=fd)  # (an interrupted write; unlink never follows a link)
            return _read_rows(self._fds["rows"], f"{shown}/rows")
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        """Release the lock and the folder's descriptors (the results written stay)."""
        for fd in self._fds.values():
            os.close(fd)
        self._fds = {}
        if self._lock is not None:
            os.close(self._lock)
            self._lock = None

    def save(self, result: Result, problem_hash: str) -> dict:
        """Write the solution, then the row (the row marks the problem done). Returns the row."""
        name = check_id(result.id) + ".json"
        if result.solution is not None:
            text = _solution_json(result.solution)
            _atomic_write(self._fds["solutions"], name, lambda f: f.write(text))
        row = {**result.row(), "finished": datetime.now(timezone.utc).isoformat(timespec="milliseconds"),
               "problem_hash": problem_hash}
        text = json.dumps(row, default=str).encode()  # (Python's json writes nan / inf, read back by json.loads)
        _atomic_write(self._fds["rows"], name, lambda f: f.write(text))
        return row

    def write_tables(self, rows: dict, order: Sequence[str]) -> None:
        """results.csv (and results.parquet with pyarrow) from the rows: the study's ids in order, then others."""
        ids = [i for i in order if i in rows] + sorted(set(rows) - set(order))
        records = [{**{k: v for k, v in rows[i].items() if k != "params"}, **_flat_params(rows[i].get("params", {}))}
                   for i in ids]
        columns = list(COLUMNS) + [c for c in dict.fromkeys(k for r in records for k in r) if c not in COLUMNS]

        def write_csv(f):
            text = io.StringIO(newline="")
            writer = csv.DictWriter(text, columns, restval="")
            writer.writeheader()
            writer.writerows(records)
            f.write(text.getvalue().encode())

        root = self._fds["root"]
        _atomic_write(root, "results.csv", write_csv)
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
            with contextlib.suppress(FileNotFoundError):
                os.unlink("results.parquet", dir_fd=root)  # (no stale table beside the CSV)
            return
        _atomic_write(root, "results.parquet", lambda f: pyarrow.parquet.write_table(table, f))


def load_rows(out) -> list[dict]:
    """The rows recorded in ``out`` (one dict per problem done), sorted by id; read as ResultFolder.open
    reads them (regular files only, no link followed)."""
    root = os.open(out, os.O_RDONLY | os.O_DIRECTORY | getattr(os, "O_CLOEXEC", 0))
    try:
        try:
            rows = os.open("rows", os.O_RDONLY | os.O_DIRECTORY | _NOFOLLOW, dir_fd=root)
        except FileNotFoundError:
            return []
        except OSError as error:
            if error.errno in (errno.ELOOP, errno.ENOTDIR):
                raise _refused(str(out), "rows", "a symbolic link or not a folder") from None
            raise
        try:
            return [row for _, row in sorted(_read_rows(rows, f"{out}/rows").items())]
        finally:
            os.close(rows)
    finally:
        os.close(root)


def problem_hash(problem: Problem) -> str:
    """A hash of the problem's description (its JSON when it has one, else its pickle)."""
    try:
        data = json.dumps(problem.to_dict(), sort_keys=True, default=str).encode()
    except ValueError:  # custom costs: not data
        data = pickle.dumps(problem)
    return hashlib.sha1(data).hexdigest()
