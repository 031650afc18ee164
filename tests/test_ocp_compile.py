"""The compiled OCP (pyoptc.ocp.compiled): every kind of block is compiled once per robot and reused
by any N, horizon, start, goal or weight; compiled and interpreted NLPs reach the same optimum."""
from __future__ import annotations

import shutil

import numpy as np
import pytest

from pyoptc.ocp import Problem
from pyoptc.ocp.compiled import block_keys
from small_problems import arm, hopper

COMPILER = shutil.which("cc") or shutil.which("gcc")
needs_compiler = pytest.mark.skipif(COMPILER is None, reason="no C compiler")


@pytest.fixture
def compiler_log(tmp_path, monkeypatch):
    """$CC set to a wrapper that appends a line to a log per invocation, then runs the real compiler;
    returns a function counting the invocations so far."""
    log = tmp_path / "cc.log"
    wrapper = tmp_path / "cc-wrapper"
    wrapper.write_text(f'#!/bin/sh\necho "$@" >> "{log}"\nexec "{COMPILER}" "$@"\n')
    wrapper.chmod(0o755)
    monkeypatch.setenv("CC", str(wrapper))
    return lambda: len(log.read_text().splitlines()) if log.exists() else 0


def reach(N: int, T: float = 1.0, goal: float = 1.0) -> Problem:
    """The two-joint arm from rest at 0 to rest at (goal, -goal / 2) [rad], minimum effort."""
    return Problem(arm(), N=N, T=T).start([0.0, 0.0]).goal([goal, -0.5 * goal]).minimize_effort()


def solve(prob: Problem, method: str, form: str, **options):
    """(Solution, Transcription) of one solve."""
    transcription = prob.transcribe(method, form, **options)
    return transcription.solve(prob), transcription


def assert_same_optimum(compiled, interpreted):
    assert compiled.success and interpreted.success, (compiled.message, interpreted.message)
    assert compiled.cost == pytest.approx(interpreted.cost, rel=1e-8)
    for name in ("q", "v", "tau"):
        np.testing.assert_allclose(getattr(compiled, name), getattr(interpreted, name), rtol=1e-6, atol=1e-7)


@needs_compiler
@pytest.mark.parametrize("method, form", [("hermite-simpson", "inverse"), ("trapezoidal", "forward")])
def test_a_second_solve_with_another_N_T_or_goal_runs_no_compiler(tmp_path, compiler_log, method, form):
    cache = tmp_path / "cache"
    sol, first = solve(reach(8), method, form, compile=True, cache_dir=cache)
    assert_same_optimum(sol, solve(reach(8), method, form)[0])
    compiled = compiler_log()
    libraries = sorted(p.name for p in cache.iterdir())
    # one first-order and one Hessian library per distinct block: dynamics (inverse form), defects,
    # the effort integrand and the goal's identity (goal_q and goal_v share it)
    assert compiled == len(libraries) == 2 * (4 if form == "inverse" else 3)
    assert first.compile_time > 0 and first.compile_time <= sol.build_time

    for prob in (reach(13), reach(8, T=1.4), reach(11, goal=0.6)):
        sol, again = solve(prob, method, form, compile=True, cache_dir=cache)
        assert compiler_log() == compiled and sorted(p.name for p in cache.iterdir()) == libraries
        assert again.compile_time == 0.0
        assert_same_optimum(sol, solve(prob, method, form)[0])
    # the limited-memory Hessian maps the same first-order libraries
    sol, lbfgs = solve(reach(9), method, form, compile=True, cache_dir=cache, hessian="limited-memory")
    assert sol.success and lbfgs.compile_time == 0.0 and compiler_log() == compiled


def all_kinds(N: int, method: str, T: float = 1.0, goal: float = 1.0, weight: float = 1.0) -> Problem:
    """Every kind of piece: waypoints between knots (q and a frame target with a rotation), a goal frame
    target, effort, acceleration, torque-rate and time costs, a path constraint; free horizon."""
    prob = Problem(arm(), N=N, T=(0.5 * T, 2 * T), method=method)
    prob.start([0.0, 0.0]).goal(frame="tip", position=[0.3 * goal, 0.0, 0.4])
    prob.waypoint(0.35, q=[0.2, 0.1]).waypoint(0.65, frame="tip", orientation=np.eye(3))
    prob.minimize_effort(weight).minimize_acceleration(0.1 * weight).minimize_torque_rate(0.01).minimize_time(0.5)
    prob.path_constraint(lambda q, v, tau: q[0] + q[1], lower=-2.0, upper=2.0, name="sum")
    return prob


@pytest.mark.parametrize("method", ["hermite-simpson", "trapezoidal"])
def test_no_block_depends_on_N_T_goal_or_weights(method):
    """The keys of the compiled libraries: one set for every N, horizon, goal and weight (a piece that
    held h = T / N or a weight as a literal would change its key, and compile again)."""
    def keys(prob, **options):
        transcription = prob.transcribe(**options)
        return {piece.name: block_keys(piece.function) for piece in transcription.block.pieces}

    reference = keys(all_kinds(5, method), enforce_between=2)
    assert {"defects", "between", "waypoint_0_q", "waypoint_1_orientation", "torque_rate", "time",
            "goal_position", "path_sum"} <= set(reference)
    assert keys(all_kinds(7, method), enforce_between=2) == reference
    assert keys(all_kinds(12, method, T=2.0, goal=0.5, weight=3.0), enforce_between=2) == reference
    assert keys(all_kinds(5, method), enforce_between=3)["between"] != reference["between"]  # (and it can differ)



@pytest.mark.parametrize("method", ["trapezoidal", "hermite-simpson"])
def test_no_floating_base_block_depends_on_N_T_or_weights(method):
    """The same for a floating base with contacts: the rotation defects, contact, cone and base costs."""
    def keys(N, T=1.0, weight=1.0):
        q0 = np.concatenate([[0.0, 0.0, 0.3], [0, 0, 0, 1], [0.0]])
        prob = Problem(hopper(), N=N, T=T).start(q0).goal(frame="body", position=q0[:3])
        prob.contact("foot", phases=[(0.0, 0.3 * T), (0.6 * T, T)], friction=0.8)
        prob.minimize_effort(weight).minimize_contact_forces(1e-3 * weight).minimize_base_orientation(weight)
        transcription = prob.transcribe(method=method)
        return {piece.name: block_keys(piece.function) for piece in transcription.block.pieces}

    reference = keys(10)
    assert {"defects", "cone_0", "contact_forces", "base_orientation"} <= set(reference), set(reference)
    assert keys(14) == reference
    assert keys(12, T=1.5, weight=2.0) == reference

@needs_compiler
def test_compiled_blocks_of_every_kind_match_the_interpreted_nlp(tmp_path):
    prob = all_kinds(6, "hermite-simpson")
    compiled, transcription = solve(prob, "hermite-simpson", "inverse", compile=True, cache_dir=tmp_path,
                                    enforce_between=1)
    assert transcription.compile_time > 0
    assert_same_optimum(compiled, solve(prob, "hermite-simpson", "inverse", enforce_between=1)[0])


@needs_compiler
def test_a_broken_compiler_is_named(tmp_path, monkeypatch):
    monkeypatch.setenv("CC", str(tmp_path / "no-such-compiler"))
    with pytest.raises(RuntimeError, match="cannot run the C compiler .*no-such-compiler"):
        reach(4).solve(compile=True, cache_dir=tmp_path / "a")
    monkeypatch.setenv("CC", shutil.which("false") or "false")
    with pytest.raises(RuntimeError, match="compiling the NLP block .* failed"):
        reach(4).solve(compile=True, cache_dir=tmp_path / "b")
    assert [p.name for p in (tmp_path / "b").iterdir()] == []  # (no partial library, no build folder)


PIECE = """
import casadi as cs
z, p, c = cs.SX.sym("z", 3), cs.SX.sym("p", 2), cs.SX.sym("c", 1)
F = cs.Function("F", [z, p, c], [cs.vertcat(cs.sin(z[0]) * z[1] * p[0], z[2] ** 3 / c[0] + p[1] * z[0] * z[2])])
"""
RACE = PIECE + """
import sys
from pyoptc.ocp.compiled import compiled_blocks
blocks, seconds = compiled_blocks({"piece": F}, sys.argv[1])
print(float(blocks["piece"].function([0.3, -1.2, 0.7], [2.0, 0.5], [4.0])[1]))
"""


@needs_compiler
def test_two_processes_compiling_the_same_blocks_at_once(tmp_path):
    """Both succeed and load whole libraries (each is renamed into place when complete); the compiled
    Derivatives equal the SX ones."""
    import subprocess
    import sys

    from pyoptc.ocp.compiled import compiled_blocks
    from pyoptc.ocp.nlp import piece_derivatives

    cache = tmp_path / "cache"
    runs = [subprocess.Popen([sys.executable, "-c", RACE, str(cache)], stdout=subprocess.PIPE, text=True)
            for _ in range(2)]
    outputs = [run.communicate(timeout=120)[0] for run in runs]
    assert [run.returncode for run in runs] == [0, 0]
    expected = 0.7 ** 3 / 4.0 + 0.5 * 0.3 * 0.7
    assert [float(out) for out in outputs] == pytest.approx([expected, expected], rel=1e-15)
    assert sorted(p.suffix for p in cache.iterdir()) == [".so", ".so"]  # no build folder left

    exec(PIECE, namespace := {})
    F = namespace["F"]
    blocks, seconds = compiled_blocks({"piece": F}, cache)
    assert seconds == 0.0
    compiled, reference = blocks["piece"], piece_derivatives(F)
    assert compiled.jacobian_sparsity == reference.jacobian_sparsity
    assert compiled.hessian_sparsity == reference.hessian_sparsity
    args = ([0.3, -1.2, 0.7], [2.0, 0.5], [4.0])
    for mine, theirs, extra in ((compiled.function, reference.function, ()),
                                (compiled.jacobian, reference.jacobian, ()),
                                (compiled.hessian, reference.hessian, ([0.9, -1.7],))):
        np.testing.assert_allclose(np.asarray(mine(*args, *extra)), np.asarray(theirs(*args, *extra)),
                                   rtol=1e-14, atol=0)
