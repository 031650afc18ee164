"""pyoptc.studies.solve_many and `pyoptc study`: same costs on every executor, failures recorded, nothing lost on a kill."""
from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from pyoptc.studies import SerialExecutor, clear_cache, load_rows, solve_many
from pyoptc.ocp import Solution

from small_problems import reach

HERE = Path(__file__).resolve().parents[1]  # tests/ (small_problems)


def sweep(n=6):
    """n small problems: goal angle x link mass."""
    return [reach(goal=0.3 + 0.15 * (i % 3), mass=1.0 + 0.5 * (i // 3)) for i in range(n)]


@pytest.fixture(scope="module")
def serial_costs():
    return [p.solve().cost for p in sweep()]


def check_costs(results, expected, workers=None):
    assert sorted(r.id for r in results) == [str(i) for i in range(len(expected))]
    if workers is not None:  # each worker builds the NLP of each robot (2 link masses) at most once
        assert sum(r.build_time > 0 for r in results) <= 2 * workers
    for r in results:
        assert r.success and r.status == "Solve_Succeeded", (r.id, r.error)
        assert r.cost == pytest.approx(expected[int(r.id)], rel=1e-10)
        assert r.solution.cost == r.cost and r.verification["rnea_defect"] < 1e-8


def test_process_pool_gives_the_serial_costs(serial_costs, tmp_path):
    results = list(solve_many(sweep(), workers=2, out=tmp_path, progress=False))
    check_costs(results, serial_costs, workers=2)
    assert all(not r.worker.endswith(f":{os.getpid()}") for r in results)  # (solved on the workers)
    with open(tmp_path / "results.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert [row["id"] for row in table] == [str(i) for i in range(6)]
    for row, cost in zip(table, serial_costs):
        assert float(row["cost"]) == pytest.approx(cost, rel=1e-10) and row["success"] == "True"
    loaded = Solution.from_json(tmp_path / "solutions" / "4.json")
    np.testing.assert_array_equal(loaded.q, next(r for r in results if r.id == "4").solution.q)


@pytest.fixture(scope="module")
def dask_cluster():
    """A Dask cluster of 2 worker processes on loopback."""
    from dask.distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster:
        yield cluster


def test_dask_local_cluster_gives_the_serial_costs(serial_costs, tmp_path, dask_cluster):
    from dask.distributed import Client

    with Client(dask_cluster) as client:
        results = list(solve_many(sweep(), executor=client.get_executor(), out=tmp_path, progress=False))
    check_costs(results, serial_costs, workers=2)
    assert len(load_rows(tmp_path)) == 6
    assert all(not r.worker.endswith(f":{os.getpid()}") for r in results)


def test_serial_executor_and_the_worker_cache(serial_costs, tmp_path):
    clear_cache()
    cached = list(solve_many(sweep(), executor=SerialExecutor(), progress=False))
    check_costs(cached, serial_costs)
    # same robot (link mass) and structure as an earlier problem: nothing rebuilt (1, 2 reuse 0's NLP; 4, 5 3's)
    assert [r.build_time > 0 for r in cached] == [True, False, False, True, False, False]
    stream = solve_many(sweep(), executor=SerialExecutor(), progress=False, out=tmp_path)
    assert next(stream).id == "0" and len(load_rows(tmp_path)) == 1  # written as it completes, one at a time
    stream.close()
    uncached = list(solve_many(sweep(), executor=SerialExecutor(), progress=False, cache=False))
    check_costs(uncached, serial_costs)
    assert all(r.build_time > 0 for r in uncached)


class DiesWhenUnpickled:
    """Unpickling this (in a worker) ends the worker process at once."""

    def __reduce__(self):
        return os._exit, (3,)


def test_failures_are_recorded_and_do_not_stop_the_batch(tmp_path):
    good = sweep(4)
    infeasible = reach(goal=0.5).set_bounds(tau_max=0.5)  # cannot even hold the arm against gravity
    raises = reach(goal=0.5)
    raises.q0 = None  # no start: the worker's solve raises ValueError
    dies = reach(goal=0.5)
    dies.poison = DiesWhenUnpickled()
    unpicklable = reach(goal=0.5)
    unpicklable.note = lambda: "a local function does not pickle"
    problems = good[:2] + [infeasible, raises, dies, unpicklable] + good[2:]
    ids = ["a", "b", "infeasible", "raises", "dies", "unpicklable", "c", "d"]
    results = {r.id: r for r in solve_many(problems, ids, workers=2, out=tmp_path, progress=False)}
    assert sorted(results) == sorted(ids)
    for i in "abcd":
        assert results[i].success, results[i].error
    assert results["infeasible"].status in ("Infeasible_Problem_Detected", "Restoration_Failed")
    assert not results["infeasible"].success and results["infeasible"].error
    assert results["raises"].status == "error" and "no start state" in results["raises"].error
    assert results["raises"].solution is None
    assert results["dies"].status == "worker_died" and "worker process died" in results["dies"].error
    assert results["unpicklable"].status == "error" and "pickle" in results["unpicklable"].error
    rows = {row["id"]: row for row in load_rows(tmp_path)}
    assert {i: rows[i]["status"] for i in ("raises", "dies")} == {"raises": "error", "dies": "worker_died"}
    assert not (tmp_path / "solutions" / "raises.json").exists() and (tmp_path / "solutions" / "a.json").exists()
    # a re-run skips everything recorded, failures included; retry_failed solves those again
    assert list(solve_many(problems, ids, workers=2, out=tmp_path, progress=False)) == []
    again = list(solve_many(problems[:4], ids[:4], executor=SerialExecutor(), out=tmp_path, progress=False,
                            retry_failed=True))  # (in this process: the ones that fail again are recorded again)
    assert sorted(r.id for r in again) == ["infeasible", "raises"]


def test_each_distinct_worker_warning_is_shown_once(tmp_path, capsys):
    """Three problems that each warn the same (the first joint cannot travel 0.5 rad in 1 s at |v| <= 0.3)
    and one that warns something else, on two worker processes: the caller sees each distinct warning once
    (they went to the workers' stderr, once per problem and worker); the CLI counts the successes."""
    import warnings

    same = [reach(goal=0.5).set_bounds(v_max=0.3) for _ in range(3)]
    other = reach(goal=0.5).set_bounds(v_max=0.2)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        results = list(solve_many(same + [other], ["s0", "s1", "s2", "o"], workers=2, progress=False))
    assert len(results) == 4 and not any(r.success for r in results)
    infeasible = [str(w.message) for w in caught if "probably infeasible" in str(w.message)]
    assert len(infeasible) == 2, infeasible
    assert any("|v| <= 0.3 allows" in t for t in infeasible) and any("|v| <= 0.2 allows" in t for t in infeasible)
    assert all(r.warnings and "probably infeasible" in r.warnings[0] for r in results)
    assert "probably infeasible" not in capsys.readouterr().err  # (nothing printed by the workers themselves)


def test_bad_arguments_are_clear_errors(tmp_path):
    problems = sweep(2)
    with pytest.raises(ValueError, match="unique"):
        solve_many(problems, ids=["x", "x"])
    with pytest.raises(ValueError, match="file names"):
        solve_many(problems, ids=["ok", "../escape"])
    with pytest.raises(ValueError, match="2 problems"):
        solve_many(problems, ids=["one"])
    with pytest.raises(ValueError, match="not a pyoptc.ocp.Problem"):
        solve_many([problems[0], "problem"])
    list(solve_many(problems, executor=SerialExecutor(), out=tmp_path, progress=False))
    changed = sweep(2)
    changed[1].minimize_acceleration(0.1)
    with pytest.raises(ValueError, match=r"ids \['1'\] of other problems"):
        solve_many(changed, out=tmp_path)


SCRIPT = """
import sys, time
sys.path.insert(0, {tests!r})
from small_problems import reach
from pyoptc.studies import solve_many

if __name__ == "__main__":
    problems = [reach(goal=0.2 + 0.05 * i) for i in range({n})]
    for count, r in enumerate(solve_many(problems, out={out!r}, workers=2, progress=False), 1):
        print(r.id, r.status, r.worker, flush=True)
        # (held after `hold` results, so that it is killed in the middle however slowly the test runs:
        # on a loaded machine a batch paced by a short pause alone could finish before the kill)
        time.sleep({pause} if count < {hold} else 600)
"""


@pytest.mark.parametrize("ctrl_c", [False, True], ids=["SIGKILL", "Ctrl-C"])
def test_kill_and_resume_solves_every_problem_exactly_once(tmp_path, ctrl_c):
    n, k, out = 12, 3, tmp_path / "out"
    script = tmp_path / "study.py"
    script.write_text(SCRIPT.format(tests=str(HERE), n=n, out=str(out), pause=0.05, hold=k))
    rows = out / "rows"
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while not (rows.is_dir() and len(list(rows.glob("*.json"))) >= k):
            assert proc.poll() is None and time.monotonic() < deadline, "the batch ended before it could be killed"
            time.sleep(0.05)
        if ctrl_c:  # what a terminal does: SIGINT to the whole foreground process group
            os.killpg(proc.pid, signal.SIGINT)
        else:  # the batch's process only: its workers must end by themselves
            proc.send_signal(signal.SIGKILL)
        proc.wait(30)
        assert proc.returncode != 0
        first = {p.stem: p.read_text() for p in rows.glob("*.json")}
        assert k <= len(first) < n
        workers = {int(json.loads(text)["worker"].rsplit(":", 1)[1]) for text in first.values()}
        deadline = time.monotonic() + 10
        while any(Path(f"/proc/{pid}").exists() for pid in workers):
            assert time.monotonic() < deadline, "workers outlived the killed batch"
            time.sleep(0.1)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    script.write_text(SCRIPT.format(tests=str(HERE), n=n, out=str(out), pause=0.0, hold=n + 1))
    rerun = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300)
    assert rerun.returncode == 0, rerun.stderr
    second = [line.split()[0] for line in rerun.stdout.splitlines()]
    assert len(second) == len(set(second))
    assert set(second) == {str(i) for i in range(n)} - set(first)  # each problem solved exactly once
    assert {p.stem: p.read_text() for p in rows.glob("*.json") if p.stem in first} == first  # untouched
    with open(out / "results.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert sorted(int(row["id"]) for row in table) == list(range(n))
    assert all(row["success"] == "True" for row in table)
    for i in range(n):
        sol = Solution.from_json(out / "solutions" / f"{i}.json")
        assert sol.success and sol.N == 10
    assert not [p for p in out.rglob("*.tmp")]


# --------------------------------------------------------------------------- studies and the CLI

STUDY = """
problem:
  robot: {urdf: arm.urdf, payload: {link: tool, mass: 0.5}}
  N: 8
  T: 1.0
  start: {q: [0.0, 0.0]}
  goal: {q: [0.5, 0.2]}
  costs: {effort: 1.0}
sweep:
  product:
    goal.q.0: [0.3, 0.6]
    robot.payload.mass: [0.0, 1.0]
  list:
    - {}
    - {N: 10, T: 1.5}
"""


def write_study(folder: Path) -> Path:
    from pyoptc.models import path as shipped_model

    (folder / "arm.urdf").write_text(Path(shipped_model("two_link_arm")).read_text())
    (folder / "study.yaml").write_text(STUDY)
    return folder / "study.yaml"


def test_study_is_the_product_crossed_with_the_list(tmp_path):
    from pyoptc.studies import Study

    ids, problems, params = Study.load(write_study(tmp_path)).problems()
    assert ids == [f"{i:04d}" for i in range(8)]
    expected = [(N, T, g, m) for N, T in ((8, 1.0), (10, 1.5)) for g in (0.3, 0.6) for m in (0.0, 1.0)]
    got = [(p.N, p.t_max, p.goal_spec.q[0], params[i]["robot.payload.mass"]) for i, p in enumerate(problems)]
    assert got == expected
    assert all(p.goal_spec.q[1] == 0.2 for p in problems)  # (the rest of the base problem stays)
    assert params[5] == {"N": 10, "T": 1.5, "goal.q.0": 0.3, "robot.payload.mass": 1.0}




@pytest.mark.parametrize("sweep, fragment", [
    ("sweep: {grid: {}}", "sweep: expected"),
    ("sweep: {product: {N: []}}", "non-empty list"),
    ("sweep: {product: {N.x: [1]}}", "N holds a int value, not a dict or list"),
    ("sweep: {product: {start.q.5: [1.0]}}", "start.q is a list of 2"),
])
def test_bad_study_is_a_clear_error(tmp_path, sweep, fragment):
    from pyoptc.studies import Study

    path = write_study(tmp_path)
    path.write_text(STUDY.split("sweep:")[0] + sweep + "\n")
    with pytest.raises(ValueError) as info:
        Study.load(path).problems()
    assert fragment in str(info.value)


def test_cli_batch_runs_and_resumes_a_study(tmp_path, capsys):
    from pyoptc.cli import main

    study, out = write_study(tmp_path), tmp_path / "out"
    assert main(["study", str(study), "--out", str(out), "--workers", "1", "--no-progress"]) == 0
    assert "8 of the 8 attempted in this run succeeded, 0 done before; 0 failed in all" in capsys.readouterr().out
    with open(out / "results.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert [row["id"] for row in table] == [f"{i:04d}" for i in range(8)]
    assert [float(row["robot.payload.mass"]) for row in table] == [0.0, 1.0] * 4
    assert [float(row["goal.q.0"]) for row in table] == [0.3, 0.3, 0.6, 0.6] * 2
    costs = [float(row["cost"]) for row in table]
    assert costs[1] > costs[0] and costs[3] > costs[2]  # a payload costs effort
    assert main(["batch", str(study), "--out", str(out), "--no-progress"]) == 0  # the old name: the same, warned
    resumed = capsys.readouterr()
    assert "0 of the 0 attempted in this run succeeded, 8 done before" in resumed.out and "'pyoptc batch' is now 'pyoptc study'" in resumed.err
    assert main(["study", str(tmp_path / "missing.yaml"), "--out", str(out)]) == 2
    (tmp_path / "broken.yaml").write_text("problem: [unclosed\n")
    assert main(["study", str(tmp_path / "broken.yaml"), "--out", str(out)]) == 2
    assert "not valid YAML" in capsys.readouterr().err


def test_cli_batch_on_a_dask_scheduler(tmp_path, capsys, dask_cluster):
    from pyoptc.cli import main

    out = tmp_path / "out"
    assert main(["study", str(write_study(tmp_path)), "--out", str(out), "--scheduler",
                 dask_cluster.scheduler_address, "--no-progress"]) == 0
    assert "8 of the 8 attempted in this run succeeded" in capsys.readouterr().out
    rows = load_rows(out)
    assert len(rows) == 8 and all(row["success"] for row in rows)
    assert not [row for row in rows if row["worker"].endswith(f":{os.getpid()}")]  # solved on the cluster
