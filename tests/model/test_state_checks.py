"""Model.from_state (pickles, and problem/study files' ``robot: {model: ...}``) runs the checks every
model passes (validate.hpp, the builder's): a state that from_urdf could not have produced is a
ValueError naming the field, never a model that runs with negative kinetic energy, nor pybind11's
RuntimeError/OverflowError. from_state_unvalidated.py and overflow_and_cast_errors.py, rewritten.
"""
from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

import pyoptc
from pyoptc.models import path as shipped_path
from pyoptc.ocp import Problem

DATA = Path(__file__).resolve().parents[1] / "data"


@pytest.fixture(scope="module")
def arm7():
    return pyoptc.Model.from_urdf(shipped_path("arm7"))


def edited(state, edit):
    s = copy.deepcopy(state)
    edit(s)
    return s


def set_in(path, value):
    def edit(s):
        node = s
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return edit


EDITS = [  # (what is changed, the fragment of the message)
    (set_in(("I", 3, 0), -50.0), "I of body 3 ('link4'): negative mass"),
    (set_in(("Xtree", 1, 0), [[2.0, 0, 0], [0, 1, 0], [0, 0, 1]]), "Xtree of body 1 ('link2') rotation is not orthonormal"),
    (set_in(("Xtree", 2, 1), [0.0, "nan", 0.0]), "Xtree of body 2"),
    (set_in(("I", 2, 0), 1e-300), "below 1e-50"),
    (set_in(("I", 2, 0), float("inf")), "I of body 2"),
    (set_in(("I", 1, 2), [[-1.0, 0, 0], [0, 1, 0], [0, 0, 1]]), "I of body 1"),
    (set_in(("parent", 3), 2**31), "parent[3] = 2147483648 is out of range"),
    (set_in(("parent", 3), -2**63 - 1), "is out of range"),
    (set_in(("parent", 3), 5), "parent of body 3 is not an earlier body"),
    (set_in(("parent", 3), True), "parent[3] is not an integer"),
    (set_in(("idx_q", 2), 2**40), "out of range"),
    (set_in(("nq",), 2**31), "nq = 2147483648 is out of range"),
    (set_in(("nv",), -1), "nq / nv must be >= 0"),
    (set_in(("frames", 0, "body"), 10**30), "out of range"),
    (set_in(("gravity",), [0, 0, 1e60]), "gravity"),
    (set_in(("gravity",), [0, 0, True]), "not a number"),
    (set_in(("damping", 0), -1.0), "damping"),
    (set_in(("lower_position_limit", 0), 5.0), "position limits [0]"),
    (set_in(("axis", 0), [0, 0, 2.0]), "axis"),
    (set_in(("coulomb_smoothing",), "nan"), "coulomb_smoothing"),
    (set_in(("limits_source",), 3), "limits_source is not a string"),
]


@pytest.mark.parametrize("edit, fragment", EDITS, ids=[f for _, f in EDITS])
def test_a_non_physical_or_inconsistent_state_is_refused_naming_the_field(arm7, edit, fragment):
    state = edited(arm7.to_state(), edit)
    with pytest.raises(ValueError, match="invalid Model state") as info:
        pyoptc.Model.from_state(state)
    assert fragment in str(info.value)
    assert type(info.value) is ValueError  # (not RuntimeError / OverflowError / TypeError)


def test_the_same_refusal_through_a_problem_file(arm7, tmp_path):
    q = np.array([0.0, 0.5, 0.0, 1.3, 0.0, 0.9, 0.0])
    d = Problem(arm7, N=4, T=1.0).start(q).goal(q).to_dict()
    d["robot"] = {"model": json.loads(json.dumps(edited(arm7.to_state(), set_in(("I", 3, 0), -50.0))))}
    (tmp_path / "p.json").write_text(json.dumps(d))
    with pytest.raises(ValueError, match="negative mass"):
        Problem.from_json(tmp_path / "p.json")


def ball_model():
    b = pyoptc.ModelBuilder("base", mass=1.0, com=[0, 0, 0], inertia=np.eye(3) * 0.01)
    b.add_link("ball", "base", joint="spherical", xyz=[0, 0, 0.1], mass=0.5, com=[0, 0, 0.1], inertia=np.eye(3) * 1e-3)
    b.add_link("slider", "ball", joint="prismatic", axis=[1, 0, 0], xyz=[0.2, 0, 0], mass=0.2, lower=0, upper=0.1)
    return b.build()


@pytest.mark.parametrize("make", [
    lambda: pyoptc.Model.from_urdf(shipped_path("arm7")),
    lambda: pyoptc.Model.from_urdf(shipped_path("two_link_arm"), floating_base=True),
    lambda: pyoptc.models.human_arm(),
    lambda: ball_model(),
    lambda: pyoptc.Model.from_urdf(str(DATA / "mimic_gripper.urdf"), mimic=True),
])
def test_every_valid_state_round_trips_through_json(make):
    model = make()
    state = json.loads(json.dumps(model.to_state(), default=str))  # (inf written as the string "inf")
    back = pyoptc.Model.from_state(state)
    assert back.to_state() == model.to_state()
    q = np.zeros(model.nq)
    q[[k + 3 for k in model.quaternion_indices]] = 1.0  # (unit quaternions [0 0 0 1])
    v = np.linspace(-1, 1, model.nv)
    assert np.array_equal(pyoptc.rnea(back, q, v, v), pyoptc.rnea(model, q, v, v))


def test_a_ball_joint_state_is_checked_as_a_ball_joint():
    state = ball_model().to_state()
    for edit, fragment in ((set_in(("S", 1, 0), [0.0, 0.0, 1.0]), "spherical joint's (e_k, 0) columns"),
                           (set_in(("axis_index", 0), 2), "spherical joint's (e_k, 0) columns"),
                           (set_in(("idx_v", 1), 1), "idx_q / idx_v / nv_joint of body 1")):
        with pytest.raises(ValueError, match=fragment.replace("(", r"\(").replace(")", r"\)")):
            pyoptc.Model.from_state(edited(state, edit))


def test_a_tiny_leaf_mass_is_refused_at_load():
    """tiny_mass_leaf.urdf (found by fuzzing): a leaf of 1e-300 kg with moments of 1e-320 kg m^2 loaded
    and made aba return inf."""
    with pytest.raises(pyoptc.URDFError, match="below 1e-50"):
        pyoptc.Model.from_urdf(str(DATA / "tiny_mass_leaf.urdf"))


def test_huge_but_finite_inputs_are_a_value_error_naming_the_input(arm7):
    """overflow_and_cast_errors.py (a): v = 1e200 gave NaN with no error."""
    q = np.array([0.0, 0.5, 0.0, 1.3, 0.0, 0.9, 0.0])
    huge, zero = np.full(7, 1e200), np.zeros(7)
    calls = {
        "rnea": lambda: pyoptc.rnea(arm7, q, huge, zero),
        "aba": lambda: pyoptc.aba(arm7, q, huge, zero),
        "rnea batch": lambda: pyoptc.rnea(arm7, np.tile(q, (3, 1)), np.stack([zero, huge, zero]), np.zeros((3, 7))),
        "kinetic_energy": lambda: pyoptc.kinetic_energy(arm7, q, huge),
        "aba_derivatives": lambda: pyoptc.aba_derivatives(arm7, q, huge, zero),
        "rnea_derivatives": lambda: pyoptc.rnea_derivatives(arm7, q, huge, zero),
    }
    for name, call in calls.items():
        with pytest.raises(ValueError, match=r"not finite although every input is.*v\[\d\] = 1e\+200") as info:
            call()
        assert ("row 1" in str(info.value)) == (name == "rnea batch"), name
    assert np.all(np.isfinite(pyoptc.rnea(arm7, q, np.full(7, 1e3), zero)))  # (large but physical: fine)
