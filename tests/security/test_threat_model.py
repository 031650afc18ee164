"""The threat model (README, "Files from other people"): a plan, problem, study or model state read
from a file runs no code, loads no library, writes nowhere the file chooses and takes bounded time
and memory. Each test hands pyoptc a crafted file, through the API and the command line, and checks
that nothing happened besides a clear error (the issue's reproducers, rewritten, and variants of them:
other entry points, other options, other files).
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import pyoptc
from pyoptc.models import path as shipped_path
from pyoptc.ocp import Problem

ARM = shipped_path("two_link_arm")


def run_cli(*args, cwd=None, timeout=120):
    return subprocess.run([sys.executable, "-m", "pyoptc", *map(str, args)], capture_output=True, text=True,
                          cwd=cwd, timeout=timeout)


def small_problem(**solver_options) -> Problem:
    prob = Problem(pyoptc.Model.from_urdf(ARM), N=4, T=1.0).start(np.zeros(2)).goal(np.array([0.3, 0.2]))
    prob.minimize_effort()
    prob.solver_options = dict(solver_options)
    return prob


def plan_document(model: dict) -> dict:
    """A solution.json as pyoptc plan writes it, with the given model entry."""
    return {"method": "trapezoidal", "N": 1, "form": "inverse", "T": 1.0, "success": True, "status": "Solve_Succeeded",
            "message": "", "iterations": 1, "solve_time": 0.0, "build_time": 0.0, "cost": 0.0, "cost_terms": {},
            "joint_names": ["j"], "t": [0.0, 1.0], "q": [[0.0], [0.0]], "v": [[0.0], [0.0]], "a": [[0.0], [0.0]],
            "tau": [[0.0], [0.0]], "t_mid": None, "q_mid": None, "v_mid": None, "a_mid": None, "tau_mid": None,
            "model": model}


@pytest.mark.parametrize("model", [
    {"factory": "os.system", "kwargs": {"command": "touch {marker}"}},
    {"factory": "subprocess.run", "kwargs": {"args": ["touch", "{marker}"]}},
    {"shipped": "os.system", "kwargs": {"command": "touch {marker}"}},
    {"urdf_xml": "<robot name='x'/>", "factory": "os.system"},  # (two sources: refused, not the first one taken)
])
def test_a_plan_cannot_name_a_function_to_call(tmp_path, model):
    """simulate_factory_rce.py: pyoptc simulate plan.json called os.system with the file's arguments."""
    marker = tmp_path / "MARKER"
    text = json.dumps(plan_document(model)).replace("{marker}", str(marker))
    (tmp_path / "plan.json").write_text(text)
    r = run_cli("simulate", tmp_path / "plan.json", "--no-animation")
    assert r.returncode == 2, r.stderr
    assert "internal error" not in r.stderr and "model" in r.stderr
    assert not marker.exists()


# --------------------------------------------------------------------------- trusted-only options

def test_the_options_only_the_caller_may_give_are_found_by_type():
    """Every IPOPT option whose value is a free string (IPOPT documents it as "*") is trusted-only; the
    four of the issue are among them; an option with listed values or a number is not."""
    from pyoptc.ocp.ipopt import options
    from pyoptc.ocp.trusted import trusted_only

    free = sorted(name for name, o in options().items() if o.kind == "string" and not o.values)
    assert {"output_file", "option_file_name", "hsllib", "pardisolib"} <= set(free)
    assert "*" not in {v for o in options().values() for v in o.values}  # (IPOPT's placeholder is not a value)
    asked = {"compile": True, "cache_dir": "/tmp", "ipopt": {**{name: "x" for name in free}, "max_iter": 3,
                                                             "linear_solver": "mumps", "print_level": 0}}
    assert trusted_only(asked) == ["compile", "cache_dir", *(f"ipopt.{name}" for name in free)]


@pytest.mark.parametrize("options, named", [
    ({"compile": True}, "compile"),
    ({"cache_dir": "/tmp/planted"}, "cache_dir"),
    ({"compile": True, "cache_dir": "/tmp/planted"}, "(compile, cache_dir|cache_dir, compile)"),
    ({"ipopt": {"output_file": "/tmp/overwritten.txt"}}, "ipopt.output_file"),
    ({"ipopt": {"hsllib": "/tmp/evil.so", "max_iter": 5}}, "ipopt.hsllib"),
    ({"ipopt": {"option_file_name": "/tmp/options"}}, "ipopt.option_file_name"),
    ({"ipopt": {"pardisolib": "/tmp/evil.so"}}, "ipopt.pardisolib"),
])
@pytest.mark.parametrize("fmt", ["json", "yaml"])
def test_a_problem_file_cannot_reach_the_compiler_the_loader_or_the_disk(tmp_path, options, named, fmt):
    d = small_problem().to_dict()
    d["solver_options"] = options
    path = tmp_path / f"problem.{fmt}"
    if fmt == "json":
        path.write_text(json.dumps(d))
    else:
        import yaml

        path.write_text(yaml.safe_dump(d))
    with pytest.raises(ValueError, match=f"solver_options {named} reach the compiler") as info:
        getattr(Problem, f"from_{fmt}")(path)
    assert "command line" in str(info.value)  # (says how to give them)
    assert not Path("/tmp/planted").exists() or not any(Path("/tmp/planted").iterdir())


def test_a_description_written_to_a_file_leaves_the_trusted_options_out(tmp_path):
    prob = small_problem(compile=True, cache_dir=str(tmp_path), ipopt={"output_file": "log.txt", "max_iter": 7})
    d = prob.to_dict()
    assert d["solver_options"] == {"ipopt": {"max_iter": 7}}
    assert Problem.from_dict(json.loads(json.dumps(d))).solver_options == {"ipopt": {"max_iter": 7}}
    assert prob.solver_options["compile"] is True  # (the Problem keeps them)


def test_a_study_file_cannot_ask_for_compilation(tmp_path):
    """study_yaml_cache_dir_dlopen.py: a study's cache_dir was written into and dlopen'ed from."""
    cache = tmp_path / "elsewhere" / "cache"
    (tmp_path / "study.yaml").write_text(f"""
problem:
  robot: {{urdf: {ARM}}}
  N: 3
  T: 1.0
  start: {{q: [0.0, 0.0]}}
  goal: {{q: [0.3, 0.2]}}
  costs: {{effort: 1.0}}
  solver_options: {{compile: true, cache_dir: "{cache}"}}
sweep:
  product: {{N: [3, 4]}}
""")
    r = run_cli("study", tmp_path / "study.yaml", "--out", tmp_path / "out", "--workers", "1", "--no-progress")
    assert r.returncode == 2 and "solver_options compile, cache_dir reach the compiler" in r.stderr
    assert not cache.exists()


def test_ipopt_free_string_options_work_from_the_api(tmp_path):
    """ipopt_free_string_options_refused.py: output_file was refused with "is not one of *"."""
    from pyoptc.ocp.ipopt import check_options

    check_options({"output_file": "ipopt.log", "option_file_name": "", "hsllib": "libhsl.so"})
    log = tmp_path / "ipopt.txt"
    sol = small_problem().solve(ipopt_options={"output_file": str(log), "file_print_level": 5})
    assert sol.success and "Optimal Solution Found" in log.read_text()
    with pytest.raises(ValueError, match="linear_solver"):
        check_options({"linear_solver": "not_a_solver"})  # (options with listed values are still checked)


def test_an_ipopt_opt_in_the_current_folder_is_not_read(tmp_path, monkeypatch):
    """IPOPT reads ./ipopt.opt by default, and a received folder may hold one naming a file to write."""
    written = tmp_path / "written_by_ipopt.txt"
    (tmp_path / "ipopt.opt").write_text(f"output_file {written}\nmax_iter 1\n")
    monkeypatch.chdir(tmp_path)
    sol = small_problem().solve()
    assert sol.success and sol.iterations > 1 and not written.exists()


# --------------------------------------------------------------------------- bounded input

@pytest.mark.parametrize("source", ["/dev/zero", "fifo", "folder"])
def test_non_regular_files_are_refused_in_seconds(tmp_path, source):
    if source == "fifo":
        os.mkfifo(tmp_path / "fifo")  # (nobody writes: opening it must not wait)
        source = tmp_path / "fifo"
    elif source == "folder":
        (tmp_path / "folder").mkdir()
        source = tmp_path / "folder"
    from pyoptc.studies import Study

    started = time.perf_counter()
    for load in (pyoptc.Model.from_urdf, Problem.from_json, Problem.from_yaml, Study.load,
                 pyoptc.ocp.Solution.from_json):
        with pytest.raises(ValueError, match="regular file|is a directory|folder"):
            load(str(source))
    r = run_cli("info", source, timeout=60)
    assert r.returncode == 2 and "internal error" not in r.stderr
    assert time.perf_counter() - started < 60


def test_file_size_caps_are_documented_and_overridable(tmp_path):
    from pyoptc._files import MAX_FILE_BYTES

    assert MAX_FILE_BYTES == 64 * 2**20
    text = Path(ARM).read_text()
    padded = tmp_path / "padded.urdf"
    padded.write_text(text + "<!--" + " " * 5000 + "-->")
    with pytest.raises(ValueError, match="more than the limit of 1000"):
        pyoptc.Model.from_urdf(str(padded), max_bytes=1000)
    assert pyoptc.Model.from_urdf(str(padded), max_bytes=10**6).nv == 2
    path = tmp_path / "p.json"
    small_problem().to_json(path)
    with pytest.raises(ValueError, match="more than the limit of 100 "):
        Problem.from_json(path, max_bytes=100)
    assert Problem.from_json(path).N == 4


def test_a_yaml_alias_bomb_is_refused_before_it_is_built(tmp_path):
    """A billion-laughs document: nine levels of a list of ten aliases of the level below."""
    levels = ["a0: &a0 [x, x, x, x, x, x, x, x, x, x]"]
    levels += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 9)]
    (tmp_path / "p.yaml").write_text("\n".join(levels) + "\n")
    from pyoptc.studies import Study

    started = time.perf_counter()
    for load in (Problem.from_yaml, Study.load):
        with pytest.raises(ValueError, match="expands .* beyond 1000000 nodes"):
            load(tmp_path / "p.yaml")
    assert time.perf_counter() - started < 10


def test_a_sweep_is_counted_before_it_is_built(tmp_path):
    """study_sweep_bomb.py: a 277-byte study of 10^9 combinations was built in memory."""
    from pyoptc.studies import Study
    from pyoptc.studies.study import MAX_COMBINATIONS

    path = tmp_path / "study.yaml"
    path.write_text("problem: {robot: {urdf: none.urdf}, N: 2, T: 1}\nsweep:\n  product:\n"
                    "    start.q.0: &x [0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]\n"
                    + "".join(f"    start.q.{i}: *x\n" for i in range(1, 9)))
    started = time.perf_counter()
    with pytest.raises(ValueError, match=f"1000000000 combinations .* more than the limit of {MAX_COMBINATIONS}"):
        Study.load(path)
    assert time.perf_counter() - started < 10
    path.write_text("problem: {robot: {urdf: none.urdf}, N: 2, T: 1}\nsweep:\n  product:\n"
                    "    N: [2, 3, 4]\n    T: [1, 2]\n  list: [{}, {}]\n")
    with pytest.raises(ValueError, match="12 combinations"):
        Study.load(path, max_combinations=11)
    assert len(Study.load(path, max_combinations=12)) == 12


@pytest.mark.parametrize("edit", [
    lambda d: d.update(T=None),  # (found by tests/fuzz/fuzz_files.py: a TypeError from float(None))
    lambda d: d.update(T=[1.0, "x"]),
    lambda d: d.update(T=True),
    lambda d: d.update(costs={"effort": None}),
    lambda d: d.update(costs={"effort": [1.0]}),
    lambda d: d.update(start={"q": {"a": 1}}),
    lambda d: d.update(waypoints=[None]),
    lambda d: d.update(contacts=[{"frame": "link2", "phases": None}]),
])
def test_a_malformed_problem_description_is_a_value_error(edit):
    d = json.loads(json.dumps(small_problem().to_dict()))
    edit(d)
    with pytest.raises(ValueError):  # (not TypeError, KeyError, AttributeError)
        Problem.from_dict(d)


@pytest.mark.parametrize("edit", [
    lambda d: d.pop("q"),
    lambda d: d.update(T=[1, 2]),
    lambda d: d.update(waypoints=[{"q": None}]),
    lambda d: d.update(joint_names=None),
])
def test_a_malformed_solution_file_is_a_value_error(tmp_path, edit):
    path = tmp_path / "sol.json"
    small_problem().solve().to_json(path)
    d = json.loads(path.read_text())
    edit(d)
    path.write_text(json.dumps(d))
    with pytest.raises(ValueError, match="sol.json"):
        pyoptc.ocp.Solution.from_json(path)
    path.write_text("[1, 2]")
    with pytest.raises(ValueError, match="not a solution file"):
        pyoptc.ocp.Solution.from_json(path)
