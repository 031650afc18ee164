"""The compiled OCP (pyoptc.ocp.compiled): every kind of block is compiled once per robot and reused
by any N, horizon, start, goal or weight; compiled and interpreted NLPs reach the same optimum."""
from __future__ import annotations

import re
import shutil
import warnings
from pathlib import Path

import casadi as cs
import numpy as np
import pytest

from pyoptc.ocp import Problem
from pyoptc.ocp.compiled import block_keys, compiled_blocks
from pyoptc.ocp.nlp import BlockNLP, Composite, piece_derivatives
from small_problems import arm, hopper, rest_to_rest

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
    return transcription.solve(prob.spec()), transcription


def cache_files(cache: Path) -> list[str]:
    """The names in a cache folder but its manifest and the manifest's lock (pyoptc.ocp.library_cache)."""
    return sorted(p.name for p in cache.iterdir() if p.name not in ("manifest.json", ".manifest.lock"))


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
    libraries = cache_files(cache)
    # one first-order and one Hessian library per distinct block: RNEA at a point (inverse form) or
    # ABA at a point (forward form: the defects take it at their points as inputs, see
    # test_the_forward_dynamics_are_one_block_shared_by_the_points), the defects, the effort integrand
    # and the goal's identity (goal_q and goal_v share it)
    assert compiled == len(libraries) == 2 * 4
    assert first.compile_time > 0 and first.compile_time <= sol.build_time

    for prob in (reach(13), reach(8, T=1.4), reach(11, goal=0.6)):
        sol, again = solve(prob, method, form, compile=True, cache_dir=cache)
        assert compiler_log() == compiled and cache_files(cache) == libraries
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


def unit_keys(transcription) -> dict:
    """{unit: the keys of its libraries} of what a compiled NLP compiles (BlockNLP.units)."""
    return {name: block_keys(function) for name, function in transcription.block.units().items()}


@pytest.mark.parametrize("form", ["inverse", "forward"])
@pytest.mark.parametrize("method", ["hermite-simpson", "trapezoidal"])
def test_no_block_depends_on_N_T_goal_or_weights(method, form):
    """The keys of the compiled libraries: one set for every N, horizon, goal and weight (a piece that
    held h = T / N or a weight as a literal would change its key, and compile again)."""
    def keys(prob, **options):
        return unit_keys(prob.transcribe(form=form, **options))

    reference = keys(all_kinds(5, method), enforce_between=2)
    defects = {"defects:outer", "forward_dynamics:inner", "between:outer"} if form == "forward" \
        else {"defects", "between"}
    assert defects | {"waypoint_0_q", "waypoint_1_orientation", "torque_rate", "time", "goal_position",
                      "path_sum"} <= set(reference)
    assert keys(all_kinds(7, method), enforce_between=2) == reference
    assert keys(all_kinds(12, method, T=2.0, goal=0.5, weight=3.0), enforce_between=2) == reference
    between = "between:outer" if form == "forward" else "between"
    assert keys(all_kinds(5, method), enforce_between=3)[between] != reference[between]  # (and it can differ)


def hopping(N: int, T: float = 1.0, weight: float = 1.0) -> Problem:
    """The hopper (floating base, one point contact in two phases) back to its start, with base costs."""
    q0 = np.concatenate([[0.0, 0.0, 0.3], [0, 0, 0, 1], [0.0]])
    prob = Problem(hopper(), N=N, T=T).start(q0).goal(frame="body", position=q0[:3])
    prob.contact("foot", phases=[(0.0, 0.3 * T), (0.6 * T, T)], friction=0.8)
    return prob.minimize_effort(weight).minimize_contact_forces(1e-3 * weight).minimize_base_orientation(weight)


@pytest.mark.parametrize("form", ["inverse", "forward"])
@pytest.mark.parametrize("method", ["trapezoidal", "hermite-simpson"])
def test_no_floating_base_block_depends_on_N_T_or_weights(method, form):
    """The same for a floating base with contacts: the rotation defects, contact, cone and base costs."""
    def keys(N, T=1.0, weight=1.0):
        return unit_keys(hopping(N, T, weight).transcribe(method=method, form=form))

    reference = keys(10)
    defects = {"defects:outer", "forward_dynamics:inner"} if form == "forward" else {"defects"}
    assert defects | {"cone_0", "contact_forces", "base_orientation"} <= set(reference), set(reference)
    assert keys(20) == reference
    assert keys(30, T=1.5, weight=2.0) == reference
    # N = 14: the phases' ends 0.3 and 0.6 s are not knots, so Hermite-Simpson holds them at every point
    # (no rest rows): the blocks it shares are the same still
    other = keys(14)
    assert set(other) <= set(reference) and all(other[name] == reference[name] for name in other)

@needs_compiler
def test_compiled_blocks_of_every_kind_match_the_interpreted_nlp(tmp_path):
    prob = all_kinds(6, "hermite-simpson")
    compiled, transcription = solve(prob, "hermite-simpson", "inverse", compile=True, cache_dir=tmp_path,
                                    enforce_between=1)
    assert transcription.compile_time > 0
    assert_same_optimum(compiled, solve(prob, "hermite-simpson", "inverse", enforce_between=1)[0])


def forward_problem(robot: str, method: str) -> tuple[Problem, dict]:
    """(Problem, transcription options) of the forward-form checks: the arm with every kind of piece
    (the defects and the bounds between the points take ABA at the interval's points; the
    acceleration cost too) or the hopper with a contact (ABA with the contact's wrench; its acceleration rows
    take it too)."""
    if robot == "arm":
        return all_kinds(4, method), {"enforce_between": 1}
    return hopping(6), {}


def derivative_values(functions: dict, block, seed: int = 0) -> dict:
    """{name: DM} of grad_f, jac_g and hess_lag (of BlockNLP.functions) at a random point, with the
    time T in (0.5, 2) and random multipliers."""
    rng = np.random.default_rng(seed)
    x, p, lam_g = rng.uniform(-0.4, 0.4, block.n_x), rng.uniform(0.5, 1.5, block.n_p), rng.normal(size=block.n_g)
    x[-1] = 1.2  # (T: the last decision variable)
    return {"grad_f": functions["grad_f"](x, p)[1], "jac_g": functions["jac_g"](x, p)[1],
            "g": functions["jac_g"](x, p)[0], "hess_lag": functions["hess_lag"](x, p, 0.7, lam_g)}


def assert_same_derivatives(mine: dict, reference: dict, rtol: float = 1e-12):
    for name, value in reference.items():
        assert mine[name].sparsity() == value.sparsity(), name
        scale = np.abs(value.full()).max()
        np.testing.assert_allclose(mine[name].full(), value.full(), rtol=rtol, atol=rtol * scale, err_msg=name)


@pytest.mark.parametrize("robot", ["arm", "hopper"])
@pytest.mark.parametrize("method", ["trapezoidal", "hermite-simpson"])
def test_the_chain_rule_of_the_forward_form_equals_ad_of_the_inlined_pieces(method, robot):
    """The oracle of the composite pieces: the forward NLP's derivatives assembled by the chain rule from
    those of its units (an interval's defects of its point accelerations, ABA at one point) equal
    CasADi's AD of the pieces with ABA inlined, values and sparsity patterns."""
    prob, options = forward_problem(robot, method)
    block = prob.transcribe(method, "forward", **options).block
    composites = {piece.name for piece in block.pieces if piece.composite is not None}
    assert composites == ({"defects", "between", "acceleration"} if robot == "arm" else {"defects", "contact_0"})
    units = {name: piece_derivatives(function) for name, function in block.units().items()}
    assert_same_derivatives(derivative_values(block.functions(blocks=units), block),
                            derivative_values(block.functions(inline=True), block))


def test_the_chain_rule_with_every_second_derivative_block():
    """A composite whose outer function is nonlinear in the inner outputs and in z (D_yy, D_zy, D_zz all
    nonzero), its points shared by consecutive instances (as knots are), as a constraint and as an
    objective term: the chain rule against AD of the inlined function."""
    w = cs.SX.sym("w", 2)
    inner = cs.Function("A", [w, cs.SX.sym("p", 0), cs.SX.sym("c", 0)],
                        [cs.vertcat(cs.sin(w[0]) * w[1], w[0] ** 2, cs.exp(w[1]))])
    zy, p, c = cs.SX.sym("zy", 5 + 6), cs.SX.sym("p"), cs.SX.sym("c")
    z, yk, yk1 = zy[:5], zy[5:8], zy[8:]
    outer = cs.Function("D", [zy, p, c], [cs.vertcat(yk[0] * yk1[1] + z[4] * z[0] ** 2, cs.sin(yk[2]) * z[4] * c,
                                                     p * yk1[0] ** 2 + z[3] * yk[1])])
    cost = cs.Function("L", [zy, p, c], [cs.dot(yk, yk1) * z[4] + p * c * yk1[2] ** 2])
    intervals = 4
    x_index = [[2 * k, 2 * k + 1, 2 * k + 2, 2 * k + 3, 2 * intervals + 2] for k in range(intervals)]
    block = BlockNLP(2 * intervals + 3, 1)
    block.add_constraint("d", Composite(outer, inner, [[0, 1], [2, 3]]), x_index, [0], np.arange(intervals) + 1.0)
    block.add_objective("cost", Composite(cost, inner, [[0, 1], [2, 3]]), x_index, [0], np.full(intervals, 0.5))
    units = {name: piece_derivatives(function) for name, function in block.units().items()}
    assert set(units) == {"d:outer", "A:inner", "cost:outer"}  # (one inner unit: d and cost share A)
    rows, cols = piece_derivatives(outer).hessian_sparsity.get_triplet()  # (upper triangle: row <= column)
    assert {(r >= 5, c >= 5) for r, c in zip(rows, cols)} == {(False, False), (False, True), (True, True)}
    assert_same_derivatives(derivative_values(block.functions(blocks=units), block),
                            derivative_values(block.functions(inline=True), block))
    assert_same_derivatives(derivative_values(block.functions(blocks=units, use_map=False), block),
                            derivative_values(block.functions(inline=True), block))


def points_evaluated(function: cs.Function, called: cs.Function) -> int:
    """At how many points the MX Function ``function`` evaluates ``called``: its calls of it, mapped or not
    (a mapped call's input holds one of called's inputs per point)."""
    pattern = re.compile(rf"(map\d+_)?{re.escape(called.name())}")
    return sum(function.instruction_MX(k).which_function().numel_in(0) // called.numel_in(0)
               for k in range(function.n_instructions()) if function.instruction_id(k) == cs.OP_CALL
               and pattern.fullmatch(function.instruction_MX(k).which_function().name()))


def assert_aba_once_per_point(functions: dict, aba, points: int, in_objective: bool = False):
    """ABA (the Derivatives of the inner unit) evaluated once at each collocation point in the NLP's
    derivative functions: its value and Jacobian in jac_g (and grad_f when an objective term takes it),
    and with its Hessian in hess_lag."""
    jac_g, grad_f, hess_lag = functions["jac_g"], functions.get("grad_f"), functions["hess_lag"]
    assert [points_evaluated(jac_g, f) for f in (aba.function, aba.jacobian)] == [points, points]
    if grad_f is not None:
        assert [points_evaluated(grad_f, f) for f in (aba.function, aba.jacobian)] == [points * in_objective] * 2
    assert [points_evaluated(hess_lag, f) for f in (aba.function, aba.jacobian, aba.hessian)] == [points] * 3


@pytest.mark.parametrize("robot, blocks", [("arm", "built"), ("arm", "given"), ("hopper", "built")])
def test_the_pieces_that_take_the_accelerations_share_aba(robot, blocks):
    """Forward form, Hermite-Simpson: the defects of an interval, its bounds between the points (the arm),
    the acceleration cost (the arm) and the contact's acceleration rows (the hopper) all take ABA at the
    collocation points; ABA is one unit, evaluated once at each of the 2 N + 1 points for all of them (not
    once per piece, nor once per interval and point), uncompiled (derivatives built here) or from given
    Derivatives (as compiled ones are), and the derivatives are those of the pieces with ABA inlined in
    each (CasADi's AD, unshared)."""
    prob, options = forward_problem(robot, "hermite-simpson")
    block = prob.transcribe("hermite-simpson", "forward", **options).block
    units = block.units()
    assert [name for name in units if name.endswith(":inner")] == ["forward_dynamics:inner"]
    given = {name: piece_derivatives(function) for name, function in units.items()} if blocks == "given" else None
    functions = block.functions(blocks=given)
    aba = given["forward_dynamics:inner"] if given else piece_derivatives(units["forward_dynamics:inner"])
    assert_aba_once_per_point(functions, aba, 2 * prob.collocation.N + 1, in_objective=robot == "arm")
    assert_same_derivatives(derivative_values(functions, block), derivative_values(block.functions(inline=True), block))


@pytest.fixture(scope="module")
def shared_cache(tmp_path_factory):
    """One cache for the module's forward-form solves (the arm's blocks compile once for both methods)."""
    return tmp_path_factory.mktemp("cache")


@needs_compiler
@pytest.mark.parametrize("robot", ["arm", "hopper"])
@pytest.mark.parametrize("method", ["trapezoidal", "hermite-simpson"])
def test_the_compiled_forward_form_reaches_the_uncompiled_optimum(shared_cache, method, robot):
    prob, options = forward_problem(robot, method)
    compiled, transcription = solve(prob, method, "forward", compile=True, cache_dir=shared_cache, **options)
    assert_same_optimum(compiled, solve(prob, method, "forward", **options)[0])
    block = transcription.block
    blocks, seconds = compiled_blocks(block.units(), shared_cache)
    assert seconds == 0.0
    assert_same_derivatives(derivative_values(block.functions(blocks=blocks), block),
                            derivative_values(block.functions(inline=True), block))


@needs_compiler
def test_the_forward_dynamics_are_one_block_shared_by_the_points(tmp_path, compiler_log):
    """Forward form, Hermite-Simpson, bounds between the points: the defects and the "between" rows of an
    interval take ABA at its three points, and ABA is compiled once, as a block of its own: the
    libraries are exactly those of the units, none of a piece with ABA inlined, the compiled ABA is
    evaluated once per collocation point, and the Hessian code of ABA and of the two outer functions
    is less than half of the two inlined pieces'."""
    prob, cache = reach(6), tmp_path / "cache"
    transcription = prob.transcribe("hermite-simpson", "forward", compile=True, cache_dir=cache, enforce_between=1)
    assert transcription.solve(prob.spec()).success
    units = transcription.block.units()
    keys = unit_keys(transcription)
    expected = {f"pyoptc_block_{key}.so" for parts in keys.values() for key in parts.values()}
    # (defects and between: outer and ABA shared; effort; goal_q and goal_v share the identity)
    assert set(cache_files(cache)) == expected and compiler_log() == len(expected) == 2 * 5
    compiled = transcription.functions()  # (the solver's, from the cache)
    assert_aba_once_per_point({"jac_g": compiled["nlp_jac_g"], "hess_lag": compiled["nlp_hess_l"]},
                              compiled_blocks(units, cache)[0]["forward_dynamics:inner"], 2 * 6 + 1)
    pieces = {piece.name: piece for piece in transcription.block.pieces}
    for name in ("defects", "between"):
        assert not {f"pyoptc_block_{key}.so" for key in block_keys(pieces[name].function).values()} & expected

    def size(function):
        return piece_derivatives(function).hessian.n_instructions()

    compiled = size(units["forward_dynamics:inner"]) + size(units["defects:outer"]) + size(units["between:outer"])
    assert compiled < 0.5 * (size(pieces["defects"].function) + size(pieces["between"].function))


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

    cache = tmp_path / "cache"
    runs = [subprocess.Popen([sys.executable, "-c", RACE, str(cache)], stdout=subprocess.PIPE, text=True)
            for _ in range(2)]
    outputs = [run.communicate(timeout=120)[0] for run in runs]
    assert [run.returncode for run in runs] == [0, 0]
    expected = 0.7 ** 3 / 4.0 + 0.5 * 0.3 * 0.7
    assert [float(out) for out in outputs] == pytest.approx([expected, expected], rel=1e-15)
    assert sorted(Path(p).suffix for p in cache_files(cache)) == [".so", ".so"]  # no build folder left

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


@needs_compiler
def test_compiled_library_is_built_inside_the_cache_folder(tmp_path, monkeypatch):
    """The libraries are written next to their final names and renamed (atomic on one file system)."""
    import pyoptc.ocp.compiled as tr

    seen = []
    real_replace = tr.os.replace

    def replace(src, dst, **options):
        if Path(dst).suffix == ".so":  # (the libraries; the manifest is replaced in place too)
            seen.append((Path(src).resolve().parent.parent, Path(dst).resolve().parent))
        return real_replace(src, dst, **options)

    monkeypatch.setattr(tr.os, "replace", replace)
    sol = rest_to_rest(N=3).solve(method="trapezoidal", compile=True, cache_dir=tmp_path)
    assert sol.success and len(seen) == len(list(tmp_path.glob("*.so"))) > 0
    assert all(built == final == tmp_path.resolve() for built, final in seen)
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".build-")] == []


# --------------------------------------------------------------------------- libraries it can vouch for

EVIL = ('#include <stdio.h>\n__attribute__((constructor)) static void planted(void) {{ FILE *f = fopen("{marker}", "w");'
        ' if (f) {{ fputs("code ran\\n", f); fclose(f); }} }}\n')


def piece():
    exec(PIECE, namespace := {})
    return namespace["F"]


def plant(library: Path, marker: Path, workdir: Path) -> None:
    """Replace ``library`` by one whose constructor writes ``marker`` (what dlopen would run)."""
    import subprocess

    source = workdir / "planted.c"
    source.write_text(EVIL.format(marker=marker))
    library.unlink(missing_ok=True)
    subprocess.run([COMPILER, "-shared", "-fPIC", "-o", str(library), str(source)], check=True)


def check_piece(blocks):
    assert float(blocks["piece"].function([0.3, -1.2, 0.7], [2.0, 0.5], [4.0])[1]) == pytest.approx(
        0.7 ** 3 / 4.0 + 0.5 * 0.3 * 0.7, rel=1e-15)


@pytest.fixture
def own_key(tmp_path, monkeypatch):
    monkeypatch.setenv("PYOPTC_CACHE_KEY", str(tmp_path / "keys" / "mine.key"))
    return tmp_path / "keys" / "mine.key"


@needs_compiler
@pytest.mark.parametrize("how", ["changed after compiling", "planted in a fresh folder",
                                 "copied with its manifest", "a symbolic link"])
def test_a_library_the_cache_cannot_vouch_for_is_compiled_again_never_loaded(tmp_path, own_key, how, monkeypatch):
    """study_yaml_cache_dir_dlopen.py: a planted pyoptc_block_<hash>.so (predictable name) was dlopen'ed."""
    cache, marker = tmp_path / "cache", tmp_path / "MARKER"
    check_piece(compiled_blocks({"piece": piece()}, cache)[0])
    libraries = [cache / name for name in cache_files(cache)]
    assert len(libraries) == 2 and own_key.exists() and oct(own_key.stat().st_mode & 0o777) == "0o600"
    if how == "changed after compiling":
        target = cache
        plant(libraries[0], marker, tmp_path)
    elif how == "planted in a fresh folder":
        target = tmp_path / "fresh"
        target.mkdir(mode=0o700)
        for library in libraries:
            plant(target / library.name, marker, tmp_path)
    elif how == "copied with its manifest":  # (someone else's cache: their key, not this user's)
        target = tmp_path / "copy"
        shutil.copytree(cache, target)
        for library in libraries:
            plant(target / library.name, marker, tmp_path)
        (target / "manifest.json").write_text((cache / "manifest.json").read_text())
        monkeypatch.setenv("PYOPTC_CACHE_KEY", str(tmp_path / "keys" / "another.key"))
    else:
        target = cache
        plant(tmp_path / "elsewhere.so", marker, tmp_path)
        libraries[1].unlink()
        libraries[1].symlink_to(tmp_path / "elsewhere.so")
    with pytest.warns(UserWarning, match="compiling it again into a fresh file") as record:
        blocks, seconds = compiled_blocks({"piece": piece()}, target)
    assert seconds > 0 and not marker.exists()
    check_piece(blocks)
    reasons = " ".join(str(w.message) for w in record)
    assert {"changed after compiling": "differs from what you compiled",
            "planted in a fresh folder": "not in the manifest", "copied with its manifest": "differs",
            "a symbolic link": "symbolic link"}[how] in reasons
    assert not any((target / library.name).is_symlink() for library in libraries)
    with warnings.catch_warnings():  # (now vouched for: loaded without a warning, nothing compiled)
        warnings.simplefilter("error")
        assert compiled_blocks({"piece": piece()}, target)[1] == 0.0
    assert not marker.exists()


@needs_compiler
def test_a_cache_folder_others_could_write_to_or_a_link_is_refused(tmp_path, own_key):
    shared = tmp_path / "shared"
    shared.mkdir()
    shared.chmod(0o777)
    with pytest.raises(ValueError, match="writable by others .*chmod go-w"):
        compiled_blocks({"piece": piece()}, shared)
    real = tmp_path / "real"
    real.mkdir()
    (tmp_path / "link").symlink_to(real)
    with pytest.raises(ValueError, match="is a symbolic link"):
        compiled_blocks({"piece": piece()}, tmp_path / "link")
    assert list(real.iterdir()) == [] and list(shared.iterdir()) == []
    made = tmp_path / "new" / "cache"
    check_piece(compiled_blocks({"piece": piece()}, made)[0])
    assert made.stat().st_mode & 0o077 == 0  # (created private)
