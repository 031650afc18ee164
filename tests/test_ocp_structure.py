"""pyoptc.ocp's structure: data flows one way (problem -> transcription -> solution), the solution is
plain data, the discretization is one choice given at one place, and the OCP leftovers of the
hardening work (failed solves saved and loaded, the compiled-NLP cache, build timing, bad bounds)."""
from __future__ import annotations

import ast
import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Collocation, Problem, Solution, Transcription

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
    # the leaf of value types imports nothing else of ocp; the solution knows no problem or transcription
    assert not {t for t in graph["pyoptc.ocp.spec"] if t.startswith("pyoptc.ocp")}
    assert not _reachable(graph, "pyoptc.ocp.solution") & {"pyoptc.ocp.problem", "pyoptc.ocp.transcription"}
    assert "pyoptc.ocp.problem" not in _reachable(graph, "pyoptc.ocp.transcription")


def test_the_walk_would_see_a_cycle(tmp_path):
    """The import walk is able to fail: a function-local import back is found."""
    a, b = tmp_path / "a.py", tmp_path / "b.py"
    a.write_text("from . import b\n")
    b.write_text("def f():\n    from .a import x\n")
    modules = {"pyoptc.x.a", "pyoptc.x.b"}
    graph = {m: _imports(path, m, modules) & modules for m, path in (("pyoptc.x.a", a), ("pyoptc.x.b", b))}
    assert "pyoptc.x.a" in _reachable(graph, "pyoptc.x.a")


def slider(effort=np.inf):
    b = pyoptc.ModelBuilder()
    b.add_link("slider", parent="base", joint="prismatic", axis=[1.0, 0, 0], mass=2.0, lower=-5, upper=5,
               effort=effort, velocity=10.0)
    return b.build()


def rest_to_rest(N=10, **kw):
    return Problem(slider(**kw), N=N, T=2.0).start([0.0]).goal([1.5]).minimize_effort()


def test_solution_is_plain_data():
    sol = rest_to_rest().solve()
    assert sol.success
    held = [v for v in vars(sol).values() if isinstance(v, (Problem, Transcription))]
    assert not held, "the solution keeps a Problem or a Transcription"
    assert sol.collocation == Collocation("hermite-simpson", 10, "inverse")
    assert sol.method == "hermite-simpson" and sol.form == "inverse" and sol.N == 10
    assert sol.verify().rnea_defect < 1e-8


def test_discretization_changes_per_solve_without_a_new_problem():
    prob = rest_to_rest(N=10)
    exact = 12 * 2.0**2 * 1.5**2 / 2.0**3  # 12 m^2 d^2 / T^3, minimum effort of a double integrator
    coarse = prob.solve(method="trapezoidal", N=4)
    fine = prob.solve(method="trapezoidal", N=40, form="forward")
    assert coarse.N == 4 and fine.N == 40 and fine.form == "forward"
    assert abs(fine.cost - exact) < abs(coarse.cost - exact)
    assert prob.collocation.N == 10  # the problem's default is unchanged
    again = prob.solve(collocation=Collocation("trapezoidal", 40, "forward"))
    assert again.cost == pytest.approx(fine.cost, rel=1e-12)


def test_collocation_is_validated_where_given():
    with pytest.raises(ValueError, match="collocation method"):
        Collocation("euler", 10)
    with pytest.raises(ValueError, match="dynamics form"):
        Collocation(form="implicit")
    with pytest.raises(ValueError, match="N"):
        Collocation(N=0)
    with pytest.raises(ValueError, match="N"):
        Problem(slider(), N=2.5, T=1.0)
    with pytest.raises(ValueError, match="collocation method"):
        rest_to_rest().solve(method="rk4")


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


def test_failed_solve_saves_and_loads(tmp_path):
    """A failed solve (NaN everywhere after a CasADi error, written as "nan") reads back as NaN."""
    prob = Problem(slider(effort=0.01), N=5, T=1.0).start([0.0]).goal([4.0]).minimize_effort()
    sol = prob.solve(ipopt_options={"max_iter": 3})
    assert not sol.success
    sol.T = float("nan")
    sol.q[:] = np.nan
    sol.to_json(tmp_path / "failed.json")
    loaded = Solution.from_json(tmp_path / "failed.json")
    assert np.isnan(loaded.T) and np.all(np.isnan(loaded.q)) and not loaded.success
    assert loaded.collocation == sol.collocation and loaded.status == sol.status


def test_saved_solution_verifies_with_its_model(tmp_path):
    sol = rest_to_rest().solve()
    sol.to_json(tmp_path / "sol.json")
    loaded = Solution.from_json(tmp_path / "sol.json", model=sol.model)
    assert loaded.verify().rnea_defect < 1e-8
    assert np.array_equal(loaded.full_q(), sol.full_q())


def test_a_saved_solution_verifies_as_the_solve_did(tmp_path):
    """Bounds (with inf entries), start, a frame goal, waypoints, contacts, passive joints and warnings
    survive to_json / from_json: verify() on the loaded plan checks what it checked at solve time (before,
    a loaded plan had no bounds, goal or contacts, so it reported no contact or limit checks at all)."""
    from small_problems import hopper

    model = hopper()
    q0 = np.concatenate([[0.0, 0.0, 0.3], [0, 0, 0, 1], [0.0]])
    prob = Problem(model, N=8, T=1.0).start(q0).goal(frame="body", position=q0[:3])
    prob.contact("foot", phases=[(0.0, 0.3), (0.6, 1.0)], friction=0.8)
    prob.waypoint(0.125, frame="body", position=q0[:3])
    prob.minimize_effort(1.0).minimize_contact_forces(1e-3)
    sol = prob.solve()
    assert sol.success, sol.message
    sol.warnings.append("a note")
    sol.to_json(tmp_path / "sol.json")
    loaded = Solution.from_json(tmp_path / "sol.json", model=sol.model)
    assert loaded.contacts == sol.contacts and loaded.passive_joints == sol.passive_joints
    assert loaded.warnings == sol.warnings and loaded.goal.target.frame == "body"
    assert np.isinf(loaded.bounds.q_max).any()
    for name in ("q_min", "q_max", "v_max", "tau_max"):
        assert np.array_equal(getattr(loaded.bounds, name), getattr(sol.bounds, name))
    before, after = sol.verify(), loaded.verify()
    assert after.contact == before.contact and set(after.contact) == {"foot"}
    assert after.bound_violation == before.bound_violation and after.boundary_error == before.boundary_error
    assert {"goal_position", "waypoint_0_position"} <= set(after.boundary_error)
    assert after.between == before.between and after.rnea_defect == before.rnea_defect


def test_build_time_is_spent_once():
    prob = rest_to_rest()
    first = prob.solve()
    second = prob.solve()
    assert first.build_time > 0 and second.build_time == 0.0  # reused NLP and solver: nothing built
    third = prob.solve(ipopt_options={"tol": 1e-9})  # a new solver (not a new NLP)
    assert third.build_time > 0


def test_impossible_path_constraint_bounds_are_refused():
    prob = rest_to_rest()
    with pytest.raises(ValueError, match=r"\+inf"):
        prob.path_constraint(lambda q, v, tau: q, lower=np.inf)
    with pytest.raises(ValueError, match="-inf"):
        prob.path_constraint(lambda q, v, tau: q, upper=-np.inf)
    with pytest.raises(ValueError, match="q_min: expected a number"):
        prob.set_bounds(q_min={})


@pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None, reason="no C compiler")
def test_compiled_library_is_built_inside_the_cache_folder(tmp_path, monkeypatch):
    """The libraries are written next to their final names and renamed (atomic on one file system)."""
    import pyoptc.ocp.compiled as tr

    seen = []
    real_replace = tr.os.replace

    def replace(src, dst):
        seen.append((Path(src).resolve().parent.parent, Path(dst).resolve().parent))
        return real_replace(src, dst)

    monkeypatch.setattr(tr.os, "replace", replace)
    sol = rest_to_rest(N=3).solve(method="trapezoidal", compile=True, cache_dir=tmp_path)
    assert sol.success and len(seen) == len(list(tmp_path.glob("*.so"))) > 0
    assert all(built == final == tmp_path.resolve() for built, final in seen)
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".build-")] == []


@pytest.mark.parametrize("name", ["link_1.0", "arm__ee", "arm::ee", "2nd link"])
def test_odd_frame_names_and_constant_constraints(name):
    """bug1: a frame goal on a link whose name CasADi would refuse, and whose origin sits on the joint
    axis (its position does not depend on q: a constraint with an empty Jacobian), plus a tip goal."""
    b = pyoptc.ModelBuilder()
    b.add_link(name, parent="base", joint="revolute", axis=[0, 0, 1], mass=1.0, com=[0.5, 0, 0],
               inertia=np.diag([0.01, 0.1, 0.1]), lower=-3, upper=3, effort=50, velocity=5)
    b.add_link("tip", parent=name, joint="fixed", xyz=[1, 0, 0])
    m = b.build()
    sol = Problem(m, N=10, T=1.0).start([0.0]).goal(frame=name, position=[0, 0, 0]).minimize_effort().solve()
    assert sol.success
    target = [np.cos(0.5), np.sin(0.5), 0.0]
    sol = Problem(m, N=10, T=1.0).start([0.0]).goal(frame="tip", position=target).minimize_effort().solve()
    assert sol.success and abs(sol.q[-1, 0] - 0.5) < 1e-8
    assert np.allclose(pyoptc.frame_pose(m, sol.q[-1], "tip")[:3, 3], target, atol=1e-8)


def test_bounds_of_the_wrong_shape_and_too_many_steps_are_refused():
    prob = rest_to_rest()
    with pytest.raises(ValueError, match=r"q_min: expected a scalar or size 1, got shape \(1, 1, 2\)"):
        prob.set_bounds(q_min=-np.ones((1, 1, 2)))
    assert prob.set_bounds(q_min=[[-4.0]]).bounds.q_min.tolist() == [-4.0]
    with pytest.raises(ValueError, match="too many for one call"):
        pyoptc.simulate(slider(), [0.0], dt=1e-300, t_final=1.0)
