"""The solution as data: saved and loaded (also after a failure), verified after loading as at solve time,
sampled inside and outside its horizon, plotted."""
from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from pyoptc.ocp import Problem, Solution

from small_problems import pendulum_solution, planar_arm, rest_to_rest, slider


def test_save_and_plot(tmp_path):
    sol = pendulum_solution(8, "hermite-simpson")
    sol.to_csv(tmp_path / "sol.csv")
    rows = (tmp_path / "sol.csv").read_text().splitlines()
    assert rows[0] == "t,midpoint,q_base_to_rod,v_base_to_rod,a_base_to_rod,tau_base_to_rod"
    assert len(rows) == 1 + 9 + 8
    sol.to_json(tmp_path / "sol.json")
    assert json.loads((tmp_path / "sol.json").read_text())["status"] == "Solve_Succeeded"
    loaded = Solution.from_json(tmp_path / "sol.json")
    t = np.linspace(0.0, sol.T, 13)
    np.testing.assert_allclose(loaded.sample(t).q, sol.sample(t).q, atol=1e-14)
    assert loaded.cost == sol.cost and loaded.method == sol.method
    fig = sol.plot(tmp_path / "sol.png")
    assert (tmp_path / "sol.png").stat().st_size > 1000
    assert len(fig.axes) == 3


def test_sample_outside_the_horizon_raises_or_clamps():
    sol = Problem(planar_arm(), N=5, T=1.0).start([0.0, 0.0]).goal([0.5, 0.0]).minimize_effort().solve()
    with pytest.raises(ValueError, match="outside the trajectory"):
        sol.sample(1.5)
    with pytest.raises(ValueError, match="outside the trajectory"):
        sol.sample([-0.1, 0.5])
    end = sol.sample(1.5, extrapolate="clamp")
    assert np.array_equal(end.q, sol.q[-1]) and np.array_equal(sol.sample(1.0).q, sol.q[-1])
    with pytest.raises(ValueError, match="extrapolate"):
        sol.sample(0.5, extrapolate="linear")


def test_failed_solve_saves_and_loads(tmp_path):
    """A failed solve (NaN everywhere after a CasADi error, written as "nan") reads back as NaN."""
    prob = Problem(slider(effort=0.01), N=5, T=1.0).start([0.0]).goal([4.0]).minimize_effort()
    sol = prob.solve(ipopt_options={"max_iter": 3})
    assert not sol.success
    nan = replace(sol.trajectory, T=float("nan"), q=np.full_like(sol.q, np.nan))  # (as after a CasADi error)
    sol = Solution(sol.spec, nan, sol.stats)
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
