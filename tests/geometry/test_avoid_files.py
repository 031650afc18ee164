"""Problems with avoid / avoid_self_collision as data: a JSON and a YAML round trip give the same
description, the same NLP bounds and the same solution, bit for bit; the geometry comes with the
model (its state's URDF, or robot: {urdf:, package_dirs:}); hostile entries (huge counts,
non-finite sizes, a mesh obstacle naming a path outside the folder, unknown keys, a geometry that
the file cannot hold) are refused with a ValueError naming them."""
from __future__ import annotations

import copy
import json

import numpy as np
import pytest

import pyoptc
from pyoptc.geometry import Box, HalfSpace, Sphere, load_geometry
from pyoptc.ocp import Problem
from robots import ROBOTS_DIR, panda7_xml, urdf_path

pytest.importorskip("coal")
pytest.importorskip("trimesh")
PACKAGE_DIR = str(ROBOTS_DIR.parent.parent)
START = np.array([-1.2, 0.4, 0.0, -1.9, 0.0, 2.3, 0.8])
GOAL = np.array([-0.6, 0.4, 0.0, -1.9, 0.0, 2.3, 0.8])
PANDA_SRDF = str(ROBOTS_DIR / "panda_description" / "srdf" / "panda.srdf")
LOCKED = {"panda_finger_joint1": 0.02, "panda_finger_joint2": 0.02}


@pytest.fixture(scope="module")
def model():
    return pyoptc.Model.from_urdf(urdf_path("panda"), package_dirs=[PACKAGE_DIR])


def problem(model):
    prob = Problem(model, 6, 1.5, locked_joints=LOCKED).start(START).goal(GOAL).minimize_effort()
    prob.avoid({"ball": Sphere(0.08, position=(0.35, -0.45, 0.72)),
                "table": Box((0.6, 0.6, 0.1), position=(0.45, -0.45, 0.0))}, margin=0.01, max_spheres=3)
    prob.avoid([HalfSpace((0, 0, 1), -0.2)], margin=0.0, name="floor")
    prob.avoid_self_collision(margin=0.0, disable=[("panda_link0", "panda_link4")], srdf=PANDA_SRDF)
    prob.solver_options = {"enforce_between": 1}
    return prob


@pytest.mark.parametrize("fmt", ["json", "yaml"])
def test_round_trip_gives_the_same_nlp_and_solution(model, tmp_path, fmt):
    prob = problem(model)
    path = tmp_path / f"p.{fmt}"
    getattr(prob, f"to_{fmt}")(path)
    back = getattr(Problem, f"from_{fmt}")(path)
    assert back.to_dict() == prob.to_dict()
    d = prob.to_dict()["collision"]
    assert [c["kind"] for c in d] == ["avoid", "avoid", "self_collision"]
    assert d[0]["obstacles"]["ball"] == {"type": "sphere", "radius": 0.08, "position": [0.35, -0.45, 0.72],
                                         "rotation": [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]}
    assert ["panda_link0", "panda_link4"] in d[2]["disable"] and len(d[2]["disable"]) > 1  # (the SRDF's pairs too)
    assert d[0]["max_spheres"] == 3
    a, b = prob.transcribe(enforce_between=1), back.transcribe(enforce_between=1)
    qa, qb = np.random.default_rng(2).uniform(-1, 1, (2, 7))
    for ca, cb in zip(prob.path_constraints, back.path_constraints):
        assert (ca.name, ca.labels) == (cb.name, cb.labels) and np.array_equal(ca.lower, cb.lower)
        for q in (qa, qb):
            assert np.array_equal(np.asarray(ca.function(q, q, q)), np.asarray(cb.function(q, q, q)))
    xa, xb = a.arguments(prob.spec()), b.arguments(back.spec())
    for field in ("x0", "lbx", "ubx", "lbg", "ubg", "p"):
        assert np.array_equal(getattr(xa, field), getattr(xb, field)), field
    sa, sb = prob.solve(), back.solve()
    assert sa.success and sa.stats.iterations == sb.stats.iterations
    assert np.array_equal(sa.q, sb.q) and np.array_equal(sa.tau, sb.tau)
    assert sa.verify().min_distance == sb.verify().min_distance > 0


def test_a_urdf_source_with_package_dirs_carries_the_geometry(tmp_path):
    d = problem(pyoptc.Model.from_urdf(urdf_path("panda"), package_dirs=[PACKAGE_DIR])).to_dict()
    d["robot"] = {"urdf": urdf_path("panda"), "package_dirs": [PACKAGE_DIR]}
    prob = Problem.from_dict(d)
    assert len(prob.path_constraints) == 3 and prob.model.collision_geometry.collision


def test_what_the_file_cannot_hold_is_refused(model):
    prob = Problem(pyoptc.Model.from_urdf(panda7_xml()), 4, 1.0).start(START)
    geometry = load_geometry(urdf_path("panda"), package_dirs=[PACKAGE_DIR], visual=False)
    prob.avoid([Sphere(0.05, position=(1, 1, 1))], geometry=geometry)
    with pytest.raises(ValueError, match="given geometry=, which a description cannot hold.*package_dirs"):
        prob.to_dict()
    with pytest.raises(ValueError, match="max_spheres"):
        Problem(model, 4, 1.0).start(np.r_[START, 0.0, 0.0]).avoid([Sphere(0.05, position=(1, 1, 1))],
                                                                  max_spheres=10**6)


def hostile(base: dict, change) -> dict:
    d = copy.deepcopy(base)
    change(d)
    return d


@pytest.mark.parametrize("change, match", [
    (lambda d: d["collision"][0].update(obstacles={f"o{i}": {"type": "sphere", "radius": 0.01,
                                                               "position": [5.0 + i, 5, 5]} for i in range(1001)}),
     "1001 obstacles, more than the 1000"),
    (lambda d: d["collision"][0]["obstacles"]["ball"].update(radius="inf"), "Sphere radius"),
    (lambda d: d["collision"][0]["obstacles"]["table"].update(size=[0.1, "nan", 0.1]), "Box size"),
    (lambda d: d["collision"][0]["obstacles"]["table"].update(position=[0.1, 1e400, 0.1]), "Box position"),
    (lambda d: d["collision"][0]["obstacles"].update(m={"type": "mesh", "file": "../../../etc/passwd"}),
     "obstacle 'm': a mesh .* not accepted"),
    (lambda d: d["collision"][0]["obstacles"].update(c={"type": "cone"}), "obstacle 'c': a shape"),
    (lambda d: d["collision"][0].update(max_spheres=10**9), "max_spheres"),
    (lambda d: d["collision"][0].update(margin="nan"), "margin"),
    (lambda d: d["collision"][0].update(code="import os"), r"unknown key\(s\) \['code'\]"),
    (lambda d: d["collision"][1].update(kind="mesh_avoid"), "kind must be one of"),
    (lambda d: d["collision"][2].update(disable=[["panda_link0", "nolink"]]), "'nolink' is not a link"),
    (lambda d: d["collision"][2].update(disable="panda_link0"), "list of \\[link, link\\] pairs"),
    (lambda d: d.update(collision={"kind": "avoid"}), "collision: expected a list"),
    (lambda d: d["robot"]["model"]["geometry"].update(package_dirs=[1]), "package_dirs"),
    (lambda d: d["robot"]["model"].pop("geometry"), "no collision geometry"),
])
def test_hostile_collision_entries_are_refused(model, change, match):
    base = json.loads(problem(model).to_json())
    with pytest.raises(ValueError, match=match):
        Problem.from_dict(hostile(base, change))
