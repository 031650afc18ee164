"""A result folder may come from someone else (a study to resume): the store never follows a symbolic
link, writes only inside its folder (atomically), and reads back only regular files of bounded size.
resume_store_symlinks.py, rewritten: a planted .lock link emptied its target and a solutions/ link
received the results.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

import pyoptc
from pyoptc.models import path as shipped_path
from pyoptc.ocp import Problem
from pyoptc.studies import SerialExecutor, load_rows, solve_many
from pyoptc.studies.store import MAX_ROW_BYTES, check_id


def problem() -> Problem:
    prob = Problem(pyoptc.Model.from_urdf(shipped_path("two_link_arm")), N=4, T=1.0)
    return prob.start(np.zeros(2)).goal(np.array([0.3, 0.2])).minimize_effort()


def solve(out, ids=("p0",)):
    return list(solve_many([problem() for _ in ids], ids=list(ids), executor=SerialExecutor(), out=out,
                           progress=False))


@pytest.fixture
def victim(tmp_path):
    path = tmp_path / "victim.txt"
    path.write_text("IMPORTANT USER DATA\n")
    return path


@pytest.mark.parametrize("entry", [".lock", "solutions", "rows", "results.csv", "results.parquet"])
def test_a_symbolic_link_among_the_store_entries_is_refused(tmp_path, victim, entry):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    out = tmp_path / "received"
    out.mkdir()
    target = elsewhere if entry in ("solutions", "rows") else victim
    os.symlink(target, out / entry)
    with pytest.raises(ValueError, match=f"{entry}: a symbolic link.*may come from someone else"):
        solve(out)
    assert victim.read_text() == "IMPORTANT USER DATA\n" and list(elsewhere.iterdir()) == []


@pytest.mark.parametrize("folder", ["solutions", "rows"])
def test_a_symbolic_link_inside_solutions_or_rows_is_refused(tmp_path, victim, folder):
    out = tmp_path / "received"
    (out / folder).mkdir(parents=True)
    os.symlink(victim, out / folder / "p0.json")  # (the name a result is written under)
    with pytest.raises(ValueError, match="p0.json: a symbolic link"):
        solve(out)
    assert victim.read_text() == "IMPORTANT USER DATA\n"
    if folder == "rows":
        with pytest.raises(ValueError, match="symbolic link"):
            load_rows(out)


def test_rows_read_back_are_regular_files_of_bounded_size(tmp_path):
    out = tmp_path / "out"
    solve(out)
    assert [row["id"] for row in load_rows(out)] == ["p0"]
    (out / "rows" / "big.json").write_text(json.dumps({"id": "big", "pad": "x" * MAX_ROW_BYTES}))
    with pytest.raises(ValueError, match="more than the limit"):
        load_rows(out)
    (out / "rows" / "big.json").unlink()
    os.mkfifo(out / "rows" / "fifo.json")
    with pytest.raises(ValueError, match="FIFO"):
        solve(out)  # (resume: the FIFO is refused, not waited on)


def test_writes_are_atomic_and_leave_no_temporary_file(tmp_path):
    out = tmp_path / "out"
    solve(out, ids=("a", "b"))
    names = sorted(str(p.relative_to(out)) for p in out.rglob("*"))
    assert [n for n in names if n.endswith(".tmp")] == []
    assert {"rows/a.json", "rows/b.json", "solutions/a.json", "solutions/b.json", "results.csv"} <= set(names)
    assert json.loads((out / "rows" / "a.json").read_text())["id"] == "a"
    assert pyoptc.ocp.Solution.from_json(out / "solutions" / "b.json").success


@pytest.mark.parametrize("bad", ["../escape", "/etc/passwd", "a/b", "..", ".hidden", "-x", "a\0b", ""])
def test_ids_that_are_paths_are_refused(tmp_path, bad):
    with pytest.raises(ValueError, match="file name"):
        check_id(bad)
    with pytest.raises(ValueError, match="ids must be file names"):
        solve(tmp_path / "out", ids=(bad,))
    assert not (tmp_path / "escape.json").exists() and not (tmp_path / "out" / "escape.json").exists()
