"""Geometry on the model: Model.from_urdf(path, package_dirs=[...]) gives model.collision_geometry and
model.visual_geometry, checked against Pinocchio's GeometryModel (buildGeomFromUrdf with the same
package_dirs) on the Panda: the same objects per link, the same world placements at random q, also
on a model with locked joints; read only when asked; kept by pickling, to_state / from_state,
copy_with, lock_joints and scale_masses; models without a URDF have none (prob.avoid says what to
pass); a state's geometry entry is data (checked, and a package:// name may not leave its package)."""
from __future__ import annotations

import pickle
from collections import Counter

import numpy as np
import pytest

import pyoptc
from pyoptc.geometry import Box, Mesh, Sphere
from pyoptc.geometry import shapes as shapes_module
from pyoptc.ocp import Problem
from robots import ROBOTS_DIR, urdf_path

pin = pytest.importorskip("pinocchio")
pytest.importorskip("trimesh")
PACKAGE_DIR = str(ROBOTS_DIR.parent.parent)
FINGERS = {"panda_finger_joint1": 0.03, "panda_finger_joint2": 0.01}


@pytest.fixture(scope="module")
def panda():
    return pyoptc.Model.from_urdf(urdf_path("panda"), package_dirs=[PACKAGE_DIR])


def pinocchio_placements(kind, q):
    path = urdf_path("panda")
    pmodel = pin.buildModelFromUrdf(path)
    pgeom = pin.buildGeomFromUrdf(pmodel, path, kind, package_dirs=[PACKAGE_DIR])
    pdata, gdata = pmodel.createData(), pgeom.createData()
    pin.forwardKinematics(pmodel, pdata, q)
    pin.updateGeometryPlacements(pmodel, pdata, pgeom, gdata)
    return [(pmodel.frames[o.parentFrame].name, o, M.homogeneous) for o, M in zip(pgeom.geometryObjects, gdata.oMg)]


@pytest.mark.parametrize("kind", ["collision", "visual"])
@pytest.mark.parametrize("locked", [False, True])
def test_model_geometry_matches_pinocchio(panda, kind, locked):
    geometry = getattr(panda, f"{kind}_geometry")
    objects = getattr(geometry, kind)
    assert not geometry.warnings and not getattr(geometry, "visual" if kind == "collision" else "collision")
    model = pyoptc.lock_joints(panda, FINGERS) if locked else panda
    assert getattr(model, f"{kind}_geometry") is geometry  # (carried over: the same links, as frames)
    rng = np.random.default_rng(11)
    for _ in range(3):
        q = rng.uniform(panda.lower_position_limit, panda.upper_position_limit)
        if locked:
            q[7:] = [FINGERS[j] for j in panda.joint_names[7:]]
        ours = q[:model.nq]
        reference = pinocchio_placements(pin.GeometryType.COLLISION if kind == "collision" else pin.GeometryType.VISUAL, q)
        assert len(objects) == len(reference) > 0
        assert Counter(g.link for g in objects) == Counter(link for link, _, _ in reference)
        for g, (link, po, oMg) in zip(objects, reference):
            assert g.link == link
            if isinstance(g.shape, Mesh):
                assert g.file == po.meshPath and np.allclose(g.scale, po.meshScale)
            else:
                assert isinstance(g.shape, Box) and np.allclose(np.array(g.shape.size) / 2, po.geometry.halfSide)
            world = pyoptc.frame_pose(model, ours, g.link) @ g.placement
            assert np.allclose(world, oMg, atol=1e-12), g.name


def test_geometry_is_read_only_when_asked(monkeypatch):
    def refuse(path):
        raise AssertionError(f"a mesh was read at load: {path}")

    monkeypatch.setattr(shapes_module, "read_mesh", refuse)
    model = pyoptc.Model.from_urdf(urdf_path("panda"), package_dirs=[PACKAGE_DIR])  # reads no mesh
    assert model.nq == 9
    monkeypatch.undo()
    assert len(model.collision_geometry.collision) > 0


def test_geometry_survives_pickle_state_and_derived_models(panda, tmp_path):
    reference = [(g.name, g.file, g.placement.tolist()) for g in panda.collision_geometry.collision]

    def same(model):
        return [(g.name, g.file, g.placement.tolist()) for g in model.collision_geometry.collision] == reference

    assert same(pickle.loads(pickle.dumps(panda)))
    state = panda.to_state()
    assert state["geometry"]["package_dirs"] == [PACKAGE_DIR] and "<robot" in state["geometry"]["urdf"]
    assert same(pyoptc.Model.from_state(state))
    assert same(panda.copy_with(gravity=[0, 0, -1.62]))
    assert same(pyoptc.scale_masses(panda, 1.1))
    assert same(pyoptc.lock_joints(panda, FINGERS))
    locked = pickle.loads(pickle.dumps(pyoptc.lock_joints(panda, FINGERS)))
    assert locked.nq == 7 and same(locked)
    # the dynamics are untouched: the state without its geometry entry is the C++ model's
    del state["geometry"]
    bare = pyoptc.Model.from_state(state)
    assert bare.collision_geometry is None and bare.visual_geometry is None
    assert "geometry" not in bare.to_state()
    q = np.linspace(-0.5, 0.5, 9)
    assert np.array_equal(pyoptc.rnea(bare, q, q, q), pyoptc.rnea(panda, q, q, q))


def test_relative_meshes_and_ros_package_path(tmp_path, monkeypatch):
    import trimesh

    (tmp_path / "meshes").mkdir()
    trimesh.creation.box((0.1, 0.2, 0.3)).export(tmp_path / "meshes" / "b.stl")
    urdf = tmp_path / "r.urdf"
    urdf.write_text('<robot name="r"><link name="a"><collision><geometry><mesh filename="meshes/b.stl"/>'
                    '</geometry></collision></link></robot>')
    model = pyoptc.Model.from_urdf(str(urdf))
    (g,) = model.collision_geometry.collision
    assert g.file == str(tmp_path / "meshes" / "b.stl") and np.allclose(g.shape.vertices.max(0), [0.05, 0.1, 0.15])
    from pyoptc.cli.common import load_model  # (pyoptc plan reads the text itself: the folder is kept)

    assert load_model(str(urdf))[0].collision_geometry.collision[0].file == g.file
    monkeypatch.setenv("ROS_PACKAGE_PATH", PACKAGE_DIR)
    by_env = pyoptc.Model.from_urdf(urdf_path("panda"))
    assert [o.file for o in by_env.collision_geometry.collision] == \
        [o.file for o in pyoptc.Model.from_urdf(urdf_path("panda"), package_dirs=[PACKAGE_DIR]).collision_geometry.collision]


def test_models_without_a_urdf_have_no_geometry_and_avoid_says_what_to_pass():
    builder = pyoptc.ModelBuilder("base")
    builder.add_link("arm", "base", joint="revolute", axis=[0, 0, 1], mass=1.0, lower=-1, upper=1, effort=10, velocity=5)
    model = builder.build()
    assert model.collision_geometry is None and model.visual_geometry is None
    prob = Problem(model, 4, 1.0).start([0.0])
    with pytest.raises(ValueError, match=r"no collision geometry .*Model.from_urdf\(path, package_dirs=\[\.\.\.\]\).*geometry="):
        prob.avoid([Sphere(0.1, position=(1, 1, 1))])
    with pytest.raises(ValueError, match="avoid_self_collision: the model has no collision geometry"):
        prob.avoid_self_collision()


def test_a_state_geometry_entry_is_checked(panda):
    state = panda.to_state()
    for bad, match in [({"urdf": 3}, "URDF text"), ({"urdf": "x", "folder": None}, "URDF text"),
                       ({**state["geometry"], "package_dirs": "/etc"}, "package_dirs"),
                       ({**state["geometry"], "folder": 1}, "folder"), ({**state["geometry"], "code": "x"}, "a dict"),
                       ("<robot/>", "a dict")]:
        with pytest.raises(ValueError, match=match):
            pyoptc.Model.from_state({**state, "geometry": bad})
    other = pyoptc.Model.from_state({**state, "geometry": {"urdf": open(urdf_path("ur5")).read(), "package_dirs": [PACKAGE_DIR]}})
    with pytest.raises(ValueError, match="not frames of the model"):
        other.collision_geometry


def test_package_names_may_not_leave_their_package(tmp_path):
    (tmp_path / "pkg").mkdir()
    secret = tmp_path / "secret.stl"
    import trimesh

    trimesh.creation.box((1, 1, 1)).export(secret)
    text = ('<robot name="r"><link name="a"><collision><geometry><mesh filename="package://pkg/../secret.stl"/>'
            '</geometry></collision><collision><geometry><sphere radius="0.1"/></geometry></collision></link></robot>')
    model = pyoptc.Model.from_urdf(text, package_dirs=[str(tmp_path)])
    with pytest.warns(UserWarning, match=r"link 'a'.*may not leave its package"):
        geometry = model.collision_geometry
    assert [type(g.shape) for g in geometry.collision] == [Sphere]
