"""What a user sees of a Model, Problem, Solution and Verification: repr and Jupyter's _repr_html_ (each
naming the thing it shows: joints, goal, status, verdict), Problem.describe() with the start, goal and
waypoints, and to_json() / to_yaml() returning the text that the file would hold when given no path."""
from __future__ import annotations

import json

import numpy as np
import pytest

import pyoptc
from pyoptc.ocp import Problem

from small_problems import planar_arm


def problem():
    prob = Problem(planar_arm(), N=8, T=1.0).start([0.1, -0.2]).goal([0.5, 0.25])
    prob.waypoint(0.5, q=[0.3, 0.0])
    return prob.minimize_effort()


def test_describe_repr_and_html_of_a_problem_name_start_goal_and_waypoints():
    prob = problem()
    text = prob.describe()
    assert "start: q = shoulder=0.1, elbow=-0.2; at rest" in text
    assert "goal: q = shoulder=0.5, elbow=0.25; at rest" in text
    assert "waypoint at 0.5 T: q = shoulder=0.3, elbow=0" in text
    assert "goal: q = shoulder=0.5, elbow=0.25" in repr(prob) and repr(prob).startswith("Problem(2 dof")
    assert prob._repr_html_() == "<pre>" + text.replace("<", "&lt;").replace(">", "&gt;") + "</pre>"
    reach = Problem(planar_arm(), N=8, T=1.0).start([0.0, 0.0]).goal(frame="tip", position=[0.5, 0.6, 0.0])
    assert "goal: frame tip at [0.5, 0.6, 0] m; at rest" in reach.describe()


def test_to_json_and_to_yaml_without_a_path_return_the_text_of_the_file(tmp_path):
    prob = problem()
    text = prob.to_json()
    assert isinstance(text, str) and prob.to_json(tmp_path / "p.json") is None
    assert (tmp_path / "p.json").read_text() == text
    again = Problem.from_json(tmp_path / "p.json")
    assert json.loads(again.to_json()) == json.loads(text)
    pytest.importorskip("yaml")
    yaml_text = prob.to_yaml()
    assert prob.to_yaml(tmp_path / "p.yaml") is None and (tmp_path / "p.yaml").read_text() == yaml_text
    np.testing.assert_array_equal(Problem.from_yaml(tmp_path / "p.yaml").goal_spec.q, prob.goal_spec.q)


def test_repr_and_html_of_a_solution_and_its_verification():
    sol = problem().solve()
    assert sol.success, sol.message
    assert "success=True" in repr(sol) and "Solve_Succeeded" in sol._repr_html_()
    check = sol.verify()
    assert check.passed and repr(check).startswith("Verification(passed=True, failures=0") and "passed" in check._repr_html_()
    bad = problem().solve(ipopt_options={"max_iter": 1})
    assert "success=False" in repr(bad) and "Maximum_Iterations_Exceeded" in bad._repr_html_()


def test_repr_and_html_of_a_model_show_its_joints_limits_and_warnings():
    model = planar_arm()
    page = model._repr_html_()
    assert page.startswith("<pre>") and "nq = 2, nv = 2" in page
    assert "shoulder (revolute, axis [0 0 1])  [-4, 4] rad, |v| &lt;= 10 rad/s" in page
    assert "elbow" in page and "warnings: none" in page
    assert repr(model).startswith("Model(nq=2, nv=2")
    b = pyoptc.ModelBuilder()
    b.add_link("ghost", parent="base", joint="revolute", axis=[0, 0, 1], mass=0.0, joint_name="ghost")
    b.add_link("arm", parent="base", joint="revolute", axis=[0, 1, 0], mass=1.0, com=[0.1, 0, 0])
    with pytest.warns(UserWarning, match="joint 'ghost' moves only massless links"):
        odd = b.build()
    assert "joint 'ghost' moves only massless links" in odd._repr_html_()
