"""Models pickle: every readable property and the dynamics survive pickle.loads(pickle.dumps(m)).

The property list is taken from the class itself, so a field added later, exposed as a property
and forgotten in the pickle state makes these tests fail.
"""
from __future__ import annotations

import copy
import math
import pickle

import numpy as np
import pytest

import pyoptc

from robots import urdf_path

PROPERTIES = sorted(name for name, value in vars(pyoptc.Model).items() if isinstance(value, property))


def builder_model():
    """Two revolute joints and a prismatic one, friction and armature switched on, odd gravity."""
    b = pyoptc.ModelBuilder("base", mass=0.3, com=[0, 0, 0.01], inertia=np.diag([1e-3, 1e-3, 2e-3]))
    b.add_link("l1", "base", joint="revolute", axis=[0, 0, 1], xyz=[0, 0, 0.1], mass=1.2, com=[0.1, 0, 0],
               inertia=np.diag([0.01, 0.02, 0.02]), lower=-2, upper=2, velocity=3, effort=40, damping=0.1,
               friction=0.3)
    b.add_link("l2", "l1", joint="revolute", axis=[0, 0.6, 0.8], xyz=[0.2, 0, 0], rpy=[0.1, -0.2, 0.3],
               mass=0.8, com=[0.1, 0.01, 0], inertia=np.diag([0.004, 0.01, 0.01]), damping=0.05, friction=0.2)
    b.add_link("slider", "l2", joint="prismatic", axis=[1, 0, 0], xyz=[0.2, 0, 0], mass=0.2, lower=0, upper=0.1)
    b.add_link("tool", "slider", xyz=[0.05, 0, 0], mass=0.05)
    m = b.build(gravity=[0.1, 0, -9.7])
    return m.copy_with(armature=[0.01, 0.02, 0.03], joint_friction=True, coulomb_smoothing=0.05)


MODELS = {
    "ur5": lambda: pyoptc.Model.from_urdf(urdf_path("ur5")),
    "solo12_floating": lambda: pyoptc.Model.from_urdf(urdf_path("solo12"), floating_base=True).copy_with(
        armature=0.01, damping=0.02, joint_friction=True),
    "builder_friction_armature": builder_model,
    "panda_reduced": lambda: pyoptc.lock_joints(pyoptc.Model.from_urdf(urdf_path("panda")),
                                          {"panda_finger_joint1": 0.01, "panda_finger_joint2": 0.02}),
    "added_frame": lambda: pyoptc.Model.from_urdf(urdf_path("ur5")).add_frame(
        "probe", "tool0", xyz=[0.01, 0.02, 0.15], rpy=[0.1, 0.2, 0.3]),
    "dh": lambda: pyoptc.model_from_dh([pyoptc.DHJoint(0, 0, 0.3, 0, mass=1.0, com=[0, 0, 0.1]),
                                        pyoptc.DHJoint(math.pi / 2, 0.1, 0, 0, mass=0.5, com=[0.2, 0, 0])]),
}


@pytest.fixture(params=sorted(MODELS), scope="module")
def model(request):
    return MODELS[request.param]()


def same(a, b) -> bool:
    """Exact equality of nested tuples / lists / arrays / numbers (inf == inf)."""
    if isinstance(a, (list, tuple)) or isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return np.shape(a) == np.shape(b) and np.array_equal(a, b)
    return a == b


def test_the_property_list_covers_the_model():
    for name in ("body_inertias", "body_tree_transforms", "motion_subspace", "armature", "joint_friction",
                 "coulomb_smoothing", "warnings", "root_inertia", "effort_limit", "gravity"):
        assert name in PROPERTIES


def test_every_property_round_trips(model):
    copy_ = pickle.loads(pickle.dumps(model))
    assert copy_ is not model
    for name in PROPERTIES:
        assert same(getattr(copy_, name), getattr(model, name)), name
    for frame in model.frame_names:
        assert copy_.frame_mass(frame) == model.frame_mass(frame)
        assert copy_.frame_body(frame) == model.frame_body(frame)
        assert same(copy_.frame_transform(frame), model.frame_transform(frame))
    assert copy_.to_state() == model.to_state()
    assert same(copy.deepcopy(model).to_state(), model.to_state())


def test_dynamics_are_identical(model):
    copy_ = pickle.loads(pickle.dumps(model, protocol=pickle.HIGHEST_PROTOCOL))
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = pyoptc.random_configuration(model, rng)
        v, x = rng.standard_normal(model.nv), rng.standard_normal(model.nv)
        np.testing.assert_array_equal(pyoptc.rnea(copy_, q, v, x), pyoptc.rnea(model, q, v, x))
        np.testing.assert_array_equal(pyoptc.aba(copy_, q, v, x), pyoptc.aba(model, q, v, x))
        np.testing.assert_array_equal(pyoptc.crba(copy_, q), pyoptc.crba(model, q))
        for frame in model.frame_names:
            np.testing.assert_array_equal(pyoptc.frame_pose(copy_, q, frame), pyoptc.frame_pose(model, q, frame))


def test_the_comparison_can_fail():
    """A state with one inertia changed gives another model: the checks above would see it."""
    m = builder_model()
    state = m.to_state()
    state["I"][1][0] *= 1.01
    other = pyoptc.Model.from_state(state)
    assert not same(other.body_inertias, m.body_inertias)
    q, v, a = np.full(3, 0.3), np.full(3, 0.2), np.full(3, 0.1)
    assert not np.array_equal(pyoptc.rnea(other, q, v, a), pyoptc.rnea(m, q, v, a))


def test_state_is_plain_data():
    import json

    state = builder_model().to_state()
    text = json.dumps(state)  # (limits may be inf: Python's json writes Infinity)
    assert pyoptc.Model.from_state(json.loads(text)).to_state() == state


def test_version_1_state_is_read():
    """Version 1 wrote axis_index -1 for a -e_k axis; such a state loads as the model it came from."""
    b = pyoptc.ModelBuilder("base", mass=0.3, inertia=np.diag([1e-3, 1e-3, 2e-3]))
    b.add_link("l1", "base", joint="revolute", axis=[0, -1, 0], xyz=[0, 0, 0.1], mass=1.2, com=[0.1, 0, 0],
               inertia=np.diag([0.01, 0.02, 0.02]))
    state = b.build().to_state()
    assert state["version"] == 2 and state["axis_index"] == [1]
    old = dict(state, version=1, axis_index=[-1])
    assert pyoptc.Model.from_state(old).to_state() == state


@pytest.mark.parametrize("edit, fragment", [
    (lambda s: s.pop("I"), "missing field 'I'"),
    (lambda s: s.update(extra=1), "unknown field 'extra'"),
    (lambda s: s.update(version=99), "version 99"),
    (lambda s: s["parent"].__setitem__(1, 2), "parent of body 1"),
    (lambda s: s["damping"].pop(), "damping has 2 entries, expected 3"),
    (lambda s: s.update(nv=4), "S has 3 entries, expected 4"),
    (lambda s: s["axis_index"].__setitem__(0, 1), "axis_index of body 0"),
    (lambda s: s["frames"][2].update(body=7), "attached to a body that does not exist"),
    (lambda s: s["joint_type"].__setitem__(0, "planar"), "unknown joint type 'planar'"),
    (lambda s: s["Xtree"][0][0][0].__setitem__(0, "x"), "Xtree[0] E is not a number"),
    (lambda s: s.update(subtree_nv=[1, 1, 1]), "subtree_nv"),
])
def test_bad_state_is_a_clear_error(edit, fragment):
    state = builder_model().to_state()
    edit(state)
    with pytest.raises(ValueError, match="invalid Model state") as info:
        pyoptc.Model.from_state(state)
    assert fragment in str(info.value)
