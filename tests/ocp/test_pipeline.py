"""pyoptc.ocp flows one way (problem -> spec -> method -> transcription -> solver -> solution): the
import graph and the tree's rules (no cycle, no upward import, no branch on the discretization outside
its package, modules that say what they are), the spec as a frozen value, the solver seam with a fake
backend, the solution as plain data, and the deprecated spellings."""
from __future__ import annotations

import ast
import dataclasses
import io
import pickle
import tokenize
import warnings
from pathlib import Path

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import (Collocation, HermiteSimpson, IpoptSolver, Problem, ProblemSpec, RobotDynamics, Solver, Stats,
                        Transcription, Trapezoidal)
from pyoptc.ocp.methods import METHODS

from small_problems import rest_to_rest


PACKAGE = Path(pyoptc.__file__).resolve().parent


def _imports(path: Path, module: str, modules=()) -> set[str]:
    """Every pyoptc module `module` imports, at any depth of the file (function-local imports too).
    ``from package import name`` counts as importing the submodule package.name when that is one of
    ``modules`` (else the package itself)."""
    out = set()
    package = module.rsplit(".", 1)[0] if path.name != "__init__.py" else module
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            names = [f"{target}.{a.name}" if f"{target}.{a.name}" in modules else target for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        out.update(n for n in names if n.startswith("pyoptc"))
    return out


def _module_graph() -> dict[str, set[str]]:
    files = {}
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        files[".".join(parts)] = path
    graph = {m: {t for t in _imports(p, m, files) if t in files and t != m} for m, p in files.items()}
    return graph


def _reachable(graph, start):
    seen, stack = set(), [start]
    while stack:
        for t in graph[stack.pop()]:
            if t not in seen:
                seen.add(t)
                stack.append(t)
    return seen


def test_no_module_of_ocp_imports_a_module_that_imports_it_back():
    graph = _module_graph()
    ocp = [m for m in graph if m.startswith("pyoptc.ocp.")]
    assert "pyoptc.ocp.spec" in ocp and "pyoptc.ocp.problem" in ocp
    cycles = [m for m in ocp if m in _reachable(graph, m)]
    assert not cycles, f"import cycles through {cycles}"
    # the leaves import nothing else of ocp; nothing downstream reaches what is upstream of it
    for leaf in ("spec", "rotations", "solver", "trajectory", "stages", "nlp", "dynamics", "methods.discretization"):
        assert not {t for t in graph[f"pyoptc.ocp.{leaf}"] if t.startswith("pyoptc.ocp")}, leaf
    upstream = {"pyoptc.ocp.problem", "pyoptc.ocp.transcription"}
    for downstream in ("solution", "methods", "contacts", "solver", "ipopt", "pieces", "guess", "verification",
                       "violations", "floating_base", "serialization"):
        assert not _reachable(graph, f"pyoptc.ocp.{downstream}") & upstream, downstream
    assert "pyoptc.ocp.problem" not in _reachable(graph, "pyoptc.ocp.transcription")
    # no module imports a package it is part of (an upward arrow, e.g. `from .. import X`): each imports the
    # defining module
    upward = [(m, t) for m in ocp for t in graph[m] if m.startswith(t + ".")]
    assert not upward, upward


def _code_tokens(path: Path):
    """(names, strings) of a module's code: docstrings and comments left out."""
    tree = ast.parse(path.read_text())
    docs = {(n.body[0].lineno, n.body[0].col_offset) for n in ast.walk(tree)
            if isinstance(n, (ast.Module, ast.ClassDef, ast.FunctionDef)) and n.body
            and isinstance(n.body[0], ast.Expr) and isinstance(n.body[0].value, ast.Constant)}
    names, strings = set(), set()
    for tok in tokenize.generate_tokens(io.StringIO(path.read_text()).readline):
        if tok.type == tokenize.NAME:
            names.add(tok.string)
        elif tok.type == tokenize.STRING and tok.start not in docs:
            strings.add(ast.literal_eval(tok.string) if not tok.string.lstrip("rbuRBU").startswith("f") else "")
    return names, strings


def test_nothing_outside_the_methods_branches_on_the_discretization():
    """Which method a problem uses is asked of its method object: outside pyoptc/ocp/methods no code names
    a method (strings "hermite-simpson", "trapezoidal"), a method constant or "midpoints"."""
    offenders = []
    for path in sorted((PACKAGE / "ocp").rglob("*.py")):
        if "methods" in path.relative_to(PACKAGE / "ocp").parts:
            continue
        names, strings = _code_tokens(path)
        found = (names & {"midpoints", "HERMITE_SIMPSON", "TRAPEZOIDAL", "METHODS"}) | (strings & set(METHODS))
        if found:
            offenders.append((path.name, sorted(found)))
    assert not offenders, offenders


def test_the_scan_would_see_a_branch(tmp_path):
    """The scan is able to fail: a comparison with a method's name in code is found, not in a docstring."""
    path = tmp_path / "m.py"
    path.write_text('"""hermite-simpson in prose is fine."""\nif method == "hermite-simpson":\n    pass\n')
    assert "hermite-simpson" in _code_tokens(path)[1]
    path.write_text('"""hermite-simpson in prose is fine."""\n')
    assert "hermite-simpson" not in _code_tokens(path)[1]


def test_every_ocp_module_is_short_and_says_what_it_is_and_must_not_do():
    for path in sorted((PACKAGE / "ocp").rglob("*.py")):
        text = path.read_text()
        doc = ast.get_docstring(ast.parse(text)) or ""
        assert len(text.splitlines()) <= 600, f"{path.name}: {len(text.splitlines())} lines"
        if path.name != "reduction.py":  # (moves to pyoptc/model with its own opening paragraph)
            assert doc and ("must not" in doc or "imports nothing" in doc), path.name


def test_the_walk_would_see_a_cycle(tmp_path):
    """The import walk is able to fail: a function-local import back is found."""
    a, b = tmp_path / "a.py", tmp_path / "b.py"
    a.write_text("from . import b\n")
    b.write_text("def f():\n    from .a import x\n")
    modules = {"pyoptc.x.a", "pyoptc.x.b"}
    graph = {m: _imports(path, m, modules) & modules for m, path in (("pyoptc.x.a", a), ("pyoptc.x.b", b))}
    assert "pyoptc.x.a" in _reachable(graph, "pyoptc.x.a")


def test_solution_is_plain_data():
    sol = rest_to_rest().solve()
    assert sol.success
    held = [v for v in vars(sol).values() if isinstance(v, (Problem, Transcription))]
    assert not held, "the solution keeps a Problem or a Transcription"
    assert sol.collocation == Collocation("hermite-simpson", 10, "inverse")
    assert sol.method == "hermite-simpson" and sol.form == "inverse" and sol.N == 10
    assert sol.verify().rnea_defect < 1e-8


def test_old_dynamics_keyword_still_works_with_a_deprecation_warning():
    prob = rest_to_rest()
    with pytest.warns(DeprecationWarning, match="form="):
        old = prob.solve(dynamics="forward")
    assert old.form == "forward" and old.success
    with pytest.warns(DeprecationWarning):
        assert old.dynamics == "forward"
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        new = prob.solve(form="forward")
    assert new.cost == pytest.approx(old.cost, rel=1e-12)


# --------------------------------------------------------------------------- the spec: checks once, then a value


def test_the_spec_is_a_frozen_picklable_value():
    prob = rest_to_rest()
    spec = prob.spec()
    assert isinstance(spec, ProblemSpec) and spec.nq == 1 and spec.q0.tolist() == [0.0]
    with pytest.raises(ValueError):
        spec.q0[0] = 1.0  # (its arrays are read-only copies)
    with pytest.raises(ValueError):
        spec.bounds.q_max[0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.t_max = 3.0
    again = pickle.loads(pickle.dumps(spec))
    assert again.structure == spec.structure and np.array_equal(again.goal.q, spec.goal.q)
    assert not again.q0.flags.writeable  # (frozen again after unpickling)
    # a spec carries all a solve needs: the unpickled one solves to the same optimum without its Problem
    tr = Transcription(again, HermiteSimpson(10))
    assert tr.solve(again).cost == pytest.approx(prob.solve().cost, rel=1e-12)


def test_a_spec_is_not_changed_by_later_edits_of_its_problem():
    prob = rest_to_rest()
    spec = prob.spec()
    reference = prob.solve().cost
    prob.q0[0] = 0.4  # (in place, too)
    prob.goal([1.0]).minimize_effort(5.0).set_bounds(tau_max=0.5).waypoint(0.5, q=[0.2])
    assert spec.q0.tolist() == [0.0] and spec.goal.q.tolist() == [1.5] and spec.waypoints == ()
    assert dict(spec.cost_weights) == {"effort": 1.0} and np.isinf(spec.bounds.tau_max).all()
    assert Transcription(spec, HermiteSimpson(10)).solve(spec).cost == pytest.approx(reference, rel=1e-12)


def test_the_checks_and_the_diagnosis_run_in_spec_and_nothing_after_asks_the_problem(monkeypatch):
    with pytest.raises(ValueError, match="no start state"):
        Problem(rest_to_rest().model, N=4, T=1.0).minimize_effort().spec()
    prob = Problem(rest_to_rest().model, N=6, T=1.0).start([0.0]).goal([9.0]).minimize_effort()  # beyond q_max = 5
    spec = prob.spec()
    assert any("outside its position bounds" in hint for hint in spec.hints)
    transcription = prob.transcribe()

    def asked(*args, **kwargs):
        raise AssertionError("a downstream stage called the Problem back")

    for name in ("spec", "check_complete", "diagnose", "structure", "discretization"):
        monkeypatch.setattr(Problem, name, asked)
    sol = transcription.solve(spec)
    assert not sol.success and "Hints: " in sol.message and "outside its position bounds" in sol.message


# --------------------------------------------------------------------------- the solver seam


class GuessBack(Solver):
    """A fake backend: hands back the starting point it was given, and records what it was asked."""

    name = "guess-back"

    def __init__(self):
        self.calls = []

    def solve(self, transcription, arguments):
        self.calls.append((transcription, arguments))
        return np.array(arguments.x0), Stats(success=True, status="Fake_Done", message="returned the guess",
                                             iterations=0, solve_time=0.0, solver={"answer": 42})


def test_any_solver_backend_plugs_in_at_the_seam():
    prob = rest_to_rest(N=4)
    fake = GuessBack()
    with pytest.warns(UserWarning, match="collocation error"):  # (the guess is not a motion: verify() says so)
        sol = prob.solve(solver=fake, method="trapezoidal")
    (tr, args), = fake.calls
    assert isinstance(tr, Transcription) and tr.method == Trapezoidal(4)
    assert args.x0.shape == (tr.w_index.size,) and args.lbg.shape == (tr.block.n_g,) and not args.warm_start
    assert len(tr.stages) == 5 and tr.stages[0].states.tolist() == [0, 1]  # (what FATROP needs, see test_transcription)
    # the Solution decodes the backend's answer: the default guess is the line from start to goal at rest bounds;
    # the backend says it converged, but the guess is no motion of the slider: verify() fails it, so the solve
    # does not succeed (success = converged and verified), its status says why and keeps the backend's word
    assert not sol.success and sol.status == "Verification_Failed" and "Fake_Done" in sol.message
    assert "defect of" in sol.message and sol.stats["answer"] == 42 and dict(sol.stats) == {"answer": 42}
    np.testing.assert_allclose(sol.q[:, 0], np.linspace(0.0, 1.5, 5), atol=1e-15)
    assert sol.cost == pytest.approx(sol.cost_terms["effort"]) and np.isfinite(sol.cost)
    with pytest.warns(UserWarning, match="collocation error"):  # (N = 4 is coarse)
        converged = prob.solve(method="trapezoidal")
        warm = prob.solve(solver=fake, method="trapezoidal", guess=converged)
    assert fake.calls[-1][1].warm_start and warm.success
    with pytest.raises(ValueError, match="own options"):
        prob.solve(solver=fake, ipopt_options={"max_iter": 5})
    with pytest.raises(ValueError, match="solver must be"):
        prob.solve(solver="snopt")


def test_ipopt_is_a_backend_like_any_other():
    prob = rest_to_rest()
    spec, tr = prob.spec(), prob.transcribe()
    x, stats = IpoptSolver({"max_iter": 50}).solve(tr, tr.arguments(spec))
    assert stats.success and stats.status == "Solve_Succeeded" and x.shape == (tr.w_index.size,)
    assert tr.trajectory(x).q[-1, 0] == pytest.approx(1.5, abs=1e-9)
    assert prob.solve(solver=IpoptSolver({"max_iter": 50})).cost == pytest.approx(prob.solve().cost, rel=1e-12)
    with pytest.raises(ValueError, match="unknown IPOPT option"):
        IpoptSolver({"max_itr": 5})


# --------------------------------------------------------------------------- renamed: old spellings warn


def test_the_old_spellings_warn_and_still_work():
    prob = rest_to_rest(N=6)
    with pytest.warns(DeprecationWarning, match="floating_base"):
        import importlib

        import pyoptc.ocp.base as base

        importlib.reload(base)
    assert base.Layout(7, 6, True).floating
    with pytest.warns(DeprecationWarning, match="spec"):
        tr = Transcription(prob, Collocation("trapezoidal", 6))
    with pytest.warns(DeprecationWarning, match="spec"):
        assert tr.solve(prob).success
    with pytest.warns(DeprecationWarning, match="nlpsol"):
        assert tr.solver().stats is not None
    with pytest.warns(DeprecationWarning, match="midpoints"):
        assert Collocation("hermite-simpson", 3).midpoints
    dynamics = RobotDynamics.from_model(prob.reduced_model)  # "dynamics" now means the CasADi dynamics
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        assert prob.transcribe(dynamics=dynamics).dynamics is dynamics
    with pytest.raises(ValueError, match="RobotDynamics"):
        prob.solve(dynamics=3)
