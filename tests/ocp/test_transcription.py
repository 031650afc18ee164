"""The transcription: named index maps, variables and rows stage by stage, reuse when only data change,
its options (map, expand, limited-memory Hessian, compile), build timing, odd names."""
from __future__ import annotations

import shutil

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem

from small_problems import pendulum_solution, pendulum, planar_arm, rest_to_rest


def test_transcription_is_reused_when_only_data_change():
    prob = Problem(pendulum(), N=10, T=1.0).start([0.0]).goal([2.0]).minimize_effort()
    first = prob.transcribe()
    sol = prob.solve()
    prob.start([0.2]).goal([1.0]).minimize_effort(2.0).set_bounds(tau_max=20.0)
    assert prob.transcribe() is first
    moved = prob.solve()
    assert moved.success and moved.q[0, 0] == pytest.approx(0.2) and moved.q[-1, 0] == pytest.approx(1.0)
    assert moved.cost_terms["effort"] * 2.0 == pytest.approx(moved.cost)
    assert moved.cost != pytest.approx(sol.cost)
    prob.minimize_torque_rate(1e-3)  # a new term changes the structure
    assert prob.transcribe() is not first


def test_named_index_maps_describe_the_decision_vector():
    prob = Problem(pendulum(), N=4, T=1.0).start([0.0]).goal([1.0]).minimize_effort()
    tr = prob.transcribe("hermite-simpson", "inverse")
    w = tr.w_index
    assert w["q"].shape == (5, 1) and w["q_mid"].shape == (4, 1) and w["a"].shape == (5, 1)
    all_indices = np.concatenate([w[name].ravel() for name in w.names()])
    assert sorted(all_indices) == list(range(w.size))  # a partition of the decision vector
    assert w["q"][1, 0] > w["tau_mid"][0, 0]  # time order: knot 0, midpoint 0, knot 1, ...
    assert tr.g_index["rnea"].shape == (5, 1) and tr.g_index["defect_v_mid"].shape == (4, 1)


@pytest.mark.parametrize("options", [dict(use_map=False), dict(expand=True), dict(hessian="limited-memory")],
                         ids=["no-map", "expand", "limited-memory"])
def test_transcription_options_reach_the_same_optimum(options):
    reference = pendulum_solution(10, "hermite-simpson", "inverse")
    prob = Problem(pendulum(), N=10, T=1.0).start([0.0]).goal([2.0]).minimize_effort()
    sol = prob.solve(method="hermite-simpson", form="inverse", **options)
    assert sol.success, sol.message
    assert sol.cost == pytest.approx(reference.cost, rel=1e-6)
    np.testing.assert_allclose(sol.q, reference.q, atol=1e-5)


@pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None, reason="no C compiler")
def test_compiled_nlp_matches_and_is_cached_on_disk(tmp_path):
    reference = pendulum_solution(6, "trapezoidal", "inverse")
    prob = Problem(pendulum(), N=6, T=1.0).start([0.0]).goal([2.0]).minimize_effort()
    first = prob.transcribe("trapezoidal", "inverse", compile=True, cache_dir=tmp_path)
    sol = first.solve(prob.spec())
    assert sol.success and sol.cost == pytest.approx(reference.cost, rel=1e-10)
    assert first.compile_time > 0 and len(list(tmp_path.glob("pyoptc_block_*.so"))) > 0
    again = Problem(pendulum(), N=6, T=1.0).start([0.0]).goal([1.0]).minimize_effort()  # same structure
    second = again.transcribe("trapezoidal", "inverse", compile=True, cache_dir=tmp_path)
    assert second.solve(again.spec()).success and second.compile_time == 0.0  # loaded from the cache


def test_limited_memory_hessian_converges():
    prob = Problem(planar_arm(), N=20, T=1.5).start([-np.pi / 2, 0]).goal([0.3, 0.2]).minimize_effort()
    exact = prob.solve()
    approx = prob.solve(hessian="limited-memory")
    assert approx.success and approx.iterations < 1000
    assert approx.cost == pytest.approx(exact.cost, rel=1e-3)
    assert approx.verify().rnea_defect < 1e-6


def test_build_time_is_spent_once():
    prob = rest_to_rest()
    first = prob.solve()
    second = prob.solve()
    assert first.build_time > 0 and second.build_time == 0.0  # reused NLP and solver: nothing built
    third = prob.solve(ipopt_options={"tol": 1e-9})  # a new solver (not a new NLP)
    assert third.build_time > 0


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


# --------------------------------------------------------------------------- stage by stage (for a banded solver)


def stage_problems():
    """A fixed-base reach with a path constraint, an interpolated waypoint and bounds between the points;
    a hopper with a contact held at the knots (velocity slacks) and one held at every point."""
    from small_problems import hopper, reach

    prob = reach(N=6)
    prob.path_constraint(lambda q, v, tau: v[0], upper=5.0, name="speed").waypoint(0.4, q=[0.3, -0.1])
    yield "reach", prob, {"enforce_between": 1}
    q0 = np.array([0, 0, 0.3, 0, 0, 0, 1, 0.0])
    legged = Problem(hopper(), N=6, T=1.0).start(q0).goal(frame="body", position=[0, 0, 0.3])
    legged.contact("foot", phases=[(0.0, 1 / 3), (2 / 3, 1.0)]).minimize_effort(1e-2)
    for method in ("hermite-simpson", "trapezoidal"):
        for scheme in ("knots", "points"):
            yield f"hopper-{method}-{scheme}", legged, {"method": method, "contact_constraints": scheme}


@pytest.mark.parametrize("case", list(stage_problems()), ids=lambda case: case[0])
def test_variables_and_rows_come_stage_by_stage(case):
    """Stage k holds knot k's variables, then interval k's (interior points, slacks), then its rows; the
    stages partition the decision vector (but T) and the constraint rows, in increasing order, and every
    row depends on the variables of its stage, the next knot's and T only (the band a Riccati-like solver
    such as FATROP exploits); a stage's dynamics rows are its interval's defects."""
    import casadi as cs

    _, prob, options = case
    tr = prob.transcribe(**options)
    stages, T = tr.stages, tr.w_index["T"].ravel()
    assert [s.k for s in stages] == list(range(tr.N + 1))
    variables = [np.sort(np.concatenate([s.states, s.controls])) for s in stages]
    assert np.array_equal(np.sort(np.concatenate(variables + [T])), np.arange(tr.w_index.size))
    assert all(a.max() < b.min() for a, b in zip(variables, variables[1:]))  # in the decision vector's order
    rows = [s.constraints for s in stages]
    assert np.array_equal(np.concatenate(rows), np.arange(tr.block.n_g))  # every row once, stage after stage
    for s in stages:
        q, v = tr.w_index["q"][s.k], tr.w_index["v"][s.k]
        assert np.array_equal(s.states, np.concatenate([q, v]))
        assert set(s.dynamics) <= set(s.constraints)
        names = [n for n in tr.g_index.names() if n.startswith("defect_")]
        expected = np.sort(np.concatenate([tr.g_index[n][s.k] for n in names])) if s.k < tr.N else np.zeros(0)
        assert np.array_equal(s.dynamics, expected)
    sparsity = cs.jacobian_sparsity(tr.nlp["g"], tr.nlp["x"])
    rows_of, cols_of = (np.asarray(x) for x in sparsity.get_triplet())
    stage_of_row = np.concatenate([np.full(len(r), k) for k, r in enumerate(rows)])
    stage_of_variable = np.full(tr.w_index.size, -1)
    for k, x in enumerate(variables):
        stage_of_variable[x] = k
    gap = stage_of_variable[cols_of] - stage_of_row[rows_of]
    touches_T = stage_of_variable[cols_of] < 0
    assert np.all((gap == 0) | (gap == 1) | touches_T), "a row reaches beyond its stage and the next knot"
    ahead = (gap == 1) & ~touches_T  # rows reaching into stage k + 1 take only its knot's variables
    knots = {k: set(tr.point(k)) for k in range(tr.N + 1)}
    assert all(c in knots[stage_of_row[r] + 1] for r, c in zip(rows_of[ahead], cols_of[ahead]))
    assert ahead.any()  # (the defects do)


def test_the_stage_order_would_be_seen_broken():
    """The stage check is able to fail: rows numbered piece by piece (the order without order_rows) are
    not stage by stage."""
    import casadi as cs

    from pyoptc.ocp.nlp import BlockNLP, sx_piece

    z = cs.SX.sym("z", 1)
    block = BlockNLP(3, 0)
    f = sx_piece("f", z, z)
    block.add_constraint("a", f, [[0], [1], [2]], stage=[0, 1, 2])
    block.add_constraint("b", f, [[0], [1], [2]], stage=[0, 1, 2])
    assert block.constraints[1].rows.ravel().tolist() == [3, 4, 5]  # piece by piece
    block.order_rows()
    assert block.constraints[0].rows.ravel().tolist() == [0, 2, 4]  # stage by stage: a0 b0 a1 b1 a2 b2
    assert block.constraints[1].rows.ravel().tolist() == [1, 3, 5] and block.row_keys.tolist() == [0, 0, 1, 1, 2, 2]
    nlp = block.functions(derivatives=False)["nlp"]  # g and its Jacobian follow the rows
    g = cs.Function("g", [nlp["x"], nlp["p"]], [nlp["g"]])
    assert np.asarray(g([10.0, 20.0, 30.0], [])).ravel().tolist() == [10, 10, 20, 20, 30, 30]
    J = np.asarray(cs.DM(block.functions(hessian=False)["jac_g"]([10.0, 20.0, 30.0], [])[1]))
    np.testing.assert_array_equal(J, np.repeat(np.eye(3), 2, axis=0))


def test_mumps_blas_runs_one_thread_unless_the_user_chose():
    """IPOPT's MUMPS calls the OpenBLAS CasADi bundles: after an IPOPT solve it runs one thread (faster on the
    contact plans' small fronts, and the round-off no longer depends on the core count); with the user's
    OPENBLAS_NUM_THREADS set it is left as it was."""
    from pyoptc.ocp import ipopt

    prob = Problem(pendulum(), N=4, T=1.0).start([0.0]).goal([1.0]).minimize_effort()
    prob.solve()  # (IPOPT's plugin loaded: the library too)
    blas = ipopt.casadi_blas()
    if blas is None:
        pytest.skip("this CasADi bundles no OpenBLAS")
    mp = pytest.MonkeyPatch()
    try:
        for chosen, threads in ((True, 2), (False, 1)):
            for name in ipopt.BLAS_THREAD_VARIABLES:
                mp.delenv(name, raising=False)
            if chosen:
                mp.setenv("OPENBLAS_NUM_THREADS", "2")
            mp.setattr(ipopt, "_BLAS_SET", False)
            blas.openblas_set_num_threads(2)
            assert prob.solve().success
            assert blas.openblas_get_num_threads() == threads
    finally:
        mp.undo()
        blas.openblas_set_num_threads(1)
