"""The transcription: named index maps, reuse when only data change, its options (map, expand, limited-memory, compile), build timing, odd names."""
from __future__ import annotations

import shutil

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem

from ocp_problems import pendulum_solution, pendulum, planar_arm, rest_to_rest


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

