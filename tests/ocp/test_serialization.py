"""Problems as data: to_dict / from_dict, JSON, YAML and pickle round-trips (pyoptc.ocp.serialization)."""
from __future__ import annotations

import json
import pickle

import casadi as cs
import numpy as np
import pytest

import pyoptc
from pyoptc.models import path as shipped_model
from pyoptc.ocp import Problem

from small_problems import arm, reach


def full_problem() -> Problem:
    """Every part a description holds: locked joint, friction options, free T, start velocity, goal
    with frame target and final velocity, waypoints (q and frame), bounds, three cost terms, solver options."""
    model = arm(joints=3, friction=True).copy_with(gravity=[0.2, 0, -9.7])
    prob = Problem(model, N=8, T=(0.5, 2.0), locked_joints={"link0_to_link1": 0.2}, method="trapezoidal",
                   form="forward")
    prob.set_bounds(q_min=[-2.5, -1.0], q_max=[np.inf, 2.5], tau_max=[40, 30], v_max=15)
    prob.start([0.1, -0.2], v0=[0.05, 0.0])
    pose = pyoptc.frame_pose(prob.reduced_model, np.array([0.4, 0.3]), "tip")  # (reachable targets)
    prob.goal(frame="tip", position=pose[:3, 3], orientation=pose[:3, :3], final_velocity=[0.0, 0.1])
    prob.waypoint(0.5, q=[0.3, 0.1])
    prob.waypoint(0.25, frame="link2", position=pyoptc.frame_pose(prob.reduced_model, np.array([0.2, 0.0]), "link2")[:3, 3])
    prob.minimize_effort(0.5).minimize_time(2.0).minimize_acceleration(1e-3)
    prob.solver_options = {"ipopt": {"max_iter": 300, "tol": 1e-9}, "hessian": "exact"}
    return prob


def test_description_holds_what_was_given():
    prob = full_problem()
    d = prob.to_dict()
    assert d["N"] == 8 and d["method"] == "trapezoidal" and d["form"] == "forward"
    assert d["T"] == [0.5, 2.0] and d["locked_joints"] == {"link0_to_link1": 0.2}
    assert d["start"] == {"q": [0.1, -0.2], "v": [0.05, 0.0]}
    assert d["goal"]["frame"] == "tip" and len(d["goal"]["position"]) == 3 and len(d["goal"]["orientation"]) == 3
    assert d["goal"]["final_velocity"] == [0.0, 0.1] and d["goal"]["q"] is None
    assert [w["fraction"] for w in d["waypoints"]] == [0.5, 0.25]
    assert d["bounds"]["tau_max"] == [40.0, 30.0] and d["bounds"]["q_min"] == [-2.5, -1.0]
    assert d["costs"] == {"effort": 0.5, "time": 2.0, "acceleration": 1e-3}
    assert d["solver_options"] == {"ipopt": {"max_iter": 300, "tol": 1e-9}, "hessian": "exact"}
    robot = pyoptc.Model.from_state(d["robot"]["model"])  # the full model, friction switches included
    assert robot.nq == 3 and robot.joint_friction and robot.coulomb_smoothing == 0.05
    q, v, a = np.array([0.1, 0.2, 0.3]), np.array([0.3, -0.2, 0.1]), np.array([1.0, 2.0, 3.0])
    np.testing.assert_array_equal(pyoptc.rnea(robot, q, v, a), pyoptc.rnea(prob.model, q, v, a))


@pytest.mark.parametrize("fmt", ["json", "yaml"])
def test_file_round_trip_is_unchanged(tmp_path, fmt):
    prob = full_problem()
    path = tmp_path / f"problem.{fmt}"
    getattr(prob, f"to_{fmt}")(path)
    loaded = getattr(Problem, f"from_{fmt}")(path)
    assert loaded.to_dict() == prob.to_dict()
    getattr(loaded, f"to_{fmt}")(tmp_path / f"again.{fmt}")
    assert (tmp_path / f"again.{fmt}").read_text() == path.read_text()
    if fmt == "json":  # strict JSON (no Infinity): inf is the string "inf"
        json.loads(path.read_text(), parse_constant=lambda c: pytest.fail(f"non-standard JSON constant {c}"))
        assert '"inf"' in path.read_text()
    a, b = prob.solve(), loaded.solve()
    assert a.success and b.success
    assert b.cost == pytest.approx(a.cost, rel=1e-12)
    np.testing.assert_allclose(b.q, a.q, rtol=0, atol=1e-12)


def test_pickle_keeps_the_problem_and_drops_the_caches():
    prob = reach(goal=0.8)
    first = prob.solve()
    assert prob._transcriptions and prob._dynamics is not None
    clone = pickle.loads(pickle.dumps(prob))
    assert clone._transcriptions == {} and clone._dynamics is None
    assert clone.to_dict() == prob.to_dict()
    assert clone.solve().cost == pytest.approx(first.cost, rel=1e-12)


def test_custom_terms_pickle_but_are_not_data():
    prob = reach(goal=0.8)
    prob.minimize(lambda q, v, tau: cs.sumsqr(q), 0.1, name="posture")
    prob.path_constraint(lambda q, v, tau: q[0] - q[1], lower=-2.0, name="elbow")
    with pytest.raises(ValueError, match="custom cost 'posture'.*also: path constraint 'elbow'.*pickle"):
        prob.to_dict()
    clone = pickle.loads(pickle.dumps(prob))
    assert [c.name for c in clone.custom_costs] == ["posture"]
    assert clone.solve().cost == pytest.approx(prob.solve().cost, rel=1e-12)


def test_solver_options_reach_the_solver(tmp_path):
    prob = reach(goal=0.8)
    prob.solver_options = {"ipopt": {"max_iter": 2}, "cache_dir": tmp_path}
    sol = prob.solve()
    assert sol.status == "Maximum_Iterations_Exceeded" and sol.iterations == 2
    assert prob.solve(ipopt_options={"max_iter": 500}).success  # (an argument overrides the default)
    loaded = Problem.from_dict(json.loads(json.dumps(prob.to_dict())))
    # (cache_dir reaches the file system: it stays with the Problem, a description does not hold it)
    assert loaded.solver_options == {"ipopt": {"max_iter": 2}} and prob.solver_options["cache_dir"] == tmp_path


def test_hand_written_description_with_a_urdf_source(tmp_path):
    (tmp_path / "arm.urdf").write_text(open(shipped_model("two_link_arm")).read())
    (tmp_path / "p.yaml").write_text(
        "robot: {urdf: arm.urdf, joint_friction: true, coulomb_smoothing: 0.1}\n"
        "N: 10\nT: 1.0\nstart: {q: [0, 0]}\ngoal: {q: [0.5, 0.2]}\ncosts: {effort: 1}\n")
    prob = Problem.from_yaml(tmp_path / "p.yaml")
    assert prob.model.joint_friction and prob.model.coulomb_smoothing == 0.1 and prob.N == 10
    direct = Problem(pyoptc.Model.from_urdf(str(tmp_path / "arm.urdf")).copy_with(  # (the same file: its geometry too)
        joint_friction=True, coulomb_smoothing=0.1), N=10, T=1.0).start([0, 0]).goal([0.5, 0.2]).minimize_effort()
    assert prob.to_dict() == direct.to_dict()


@pytest.mark.parametrize("edit, fragment", [
    (lambda d: d.update(horizon=1.0), "unknown key(s) ['horizon']"),
    (lambda d: d["costs"].update(jerk=1.0), "costs: unknown key(s) ['jerk']"),
    (lambda d: d.update(solver_options={"ipopt_options": {}}), "unknown solver option(s) ['ipopt_options']"),
    (lambda d: d["goal"].update(position=[0, 0, 1]), "position/orientation given without frame"),
    (lambda d: d["start"].update(q=[0.0, "a"]), "start q: not a list of numbers"),
    (lambda d: d.update(version=7), "version 7"),
    (lambda d: d["robot"]["model"].pop("I"), "missing field 'I'"),
    (lambda d: d.pop("T"), "missing 'T'"),
])
def test_bad_description_is_a_clear_error(edit, fragment):
    d = reach().to_dict()
    edit(d)
    with pytest.raises(ValueError) as info:
        Problem.from_dict(d)
    assert fragment in str(info.value)


def standing_body(N=4, T=0.5) -> Problem:
    """A rigid body (floating base) standing still on one point contact for the whole horizon."""
    b = pyoptc.ModelBuilder("body", mass=2.0, com=[0.0, 0.0, 0.0], inertia=np.diag([0.02, 0.03, 0.04]))
    b.add_link("foot", "body", joint="fixed", xyz=[0.0, 0.0, -0.1])
    model = b.build(floating_base=True, gravity=[0.0, 0.0, -9.81])
    prob = Problem(model, N=N, T=T).start([0.0, 0.0, 0.1, 0, 0, 0, 1])
    prob.contact("foot", phases=[(0.0, T)], friction=0.5)
    prob.goal(frame="body", position=[0.0, 0.0, 0.1])
    return prob.minimize_contact_forces(1e-3).minimize_effort(1e-2)


@pytest.mark.parametrize("scheme", ["knots", "points"])
def test_contact_constraints_is_a_solver_option_kept_by_problem_and_solution(tmp_path, scheme):
    """solver_options["contact_constraints"] reaches the transcription (DIRCON's velocity slack exists with
    "knots" only), is written with the problem and with its solution, and a solution read back says which
    scheme held its contacts and verifies as the original."""
    prob = standing_body()
    prob.solver_options = {"contact_constraints": scheme}
    prob.to_json(tmp_path / "p.json")
    loaded = Problem.from_json(tmp_path / "p.json")
    assert loaded.solver_options == {"contact_constraints": scheme}
    assert f"contact_constraints={scheme!r}" in loaded.describe()
    sol = loaded.solve()
    assert sol.success, sol.message
    assert sol.contact_constraints == scheme
    assert (sol.velocity_slack_mid is not None) == (scheme == "knots")
    assert sol.cost == pytest.approx(prob.solve().cost, rel=1e-9)
    sol.to_json(tmp_path / "s.json")
    again = type(sol).from_json(tmp_path / "s.json", model=sol.model)
    assert again.contact_constraints == scheme
    said = "at the knots" if scheme == "knots" else "at every collocation point"
    assert said in sol.summary() and said in again.summary()
    mine, theirs = sol.verify(), again.verify()
    assert theirs.contact == mine.contact
    assert theirs.rnea_defect == mine.rnea_defect and theirs.boundary_error == mine.boundary_error
    assert np.array_equal(theirs.collocation_error, mine.collocation_error)


@pytest.mark.parametrize("value", ["point", "KNOTS", None, 1])
def test_a_bad_contact_constraints_option_is_refused_naming_the_choices(value):
    prob = standing_body()
    for attempt in (lambda: Problem.from_dict({**prob.to_dict(), "solver_options": {"contact_constraints": value}}),
                    lambda: prob.solve(contact_constraints=value)):
        with pytest.raises(ValueError) as info:
            attempt()
        assert "contact_constraints must be one of 'knots', 'points'" in str(info.value)
    prob.solver_options = {"contact_constraints": value}
    with pytest.raises(ValueError, match="contact_constraints must be one of 'knots', 'points'"):
        prob.to_dict()
