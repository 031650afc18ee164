"""Geometry from URDF files: shapes, placements, scales and mesh paths against Pinocchio's
GeometryModel of the same file (package:// through package_dirs and $ROS_PACKAGE_PATH), primitives
and relative mesh paths (STL, OBJ, DAE written by trimesh) against what was written, missing or
malformed elements as warnings naming the link and the file."""
from __future__ import annotations

import pickle
import warnings

import numpy as np
import pytest

import pyoptc
from pyoptc.geometry import Box, Capsule, Cylinder, Mesh, Sphere, load_geometry
from robots import ROBOTS_DIR, panda7_xml, urdf_path

trimesh = pytest.importorskip("trimesh")
pin = pytest.importorskip("pinocchio")

PACKAGE_DIR = str(ROBOTS_DIR.parent.parent)  # package://example-robot-data/robots/... -> share/


def pin_geometry(path, kind):
    model = pin.buildModelFromUrdf(path)
    geom = pin.buildGeomFromUrdf(model, path, kind, package_dirs=[PACKAGE_DIR])
    return model, geom


@pytest.mark.parametrize("kind", ["collision", "visual"])
def test_panda_geometry_matches_pinocchio(kind):
    path = urdf_path("panda")
    geometry = load_geometry(path, package_dirs=[PACKAGE_DIR])
    ours = getattr(geometry, kind)
    pmodel, pgeom = pin_geometry(path, pin.GeometryType.COLLISION if kind == "collision" else pin.GeometryType.VISUAL)
    assert len(ours) == pgeom.ngeoms > 0 and not geometry.warnings
    model = pyoptc.Model.from_urdf(path)
    q = np.random.default_rng(3).uniform(-1, 1, model.nq) * 0.5
    q[7:] = 0.02
    pdata, gdata = pmodel.createData(), pgeom.createData()
    pin.forwardKinematics(pmodel, pdata, q)
    pin.updateGeometryPlacements(pmodel, pdata, pgeom, gdata)
    for g, (po, oMg) in zip(ours, zip(pgeom.geometryObjects, gdata.oMg)):
        assert pmodel.frames[po.parentFrame].name == g.link
        if isinstance(g.shape, Mesh):
            assert g.file == po.meshPath and np.allclose(g.scale, po.meshScale)
            assert len(g.shape.vertices) > 0
        else:  # the fingers' boxes
            assert isinstance(g.shape, Box) and np.allclose(np.array(g.shape.size) / 2, po.geometry.halfSide)
        world = pyoptc.frame_pose(model, q, g.link) @ g.placement
        assert np.allclose(world, oMg.homogeneous, atol=1e-12)


def test_ros_package_path_resolves_like_package_dirs(monkeypatch):
    monkeypatch.setenv("ROS_PACKAGE_PATH", "/nonexistent" + ":" + PACKAGE_DIR)
    a = load_geometry(urdf_path("panda"), visual=False)
    b = load_geometry(urdf_path("panda"), package_dirs=[PACKAGE_DIR], visual=False)
    assert [g.file for g in a.collision] == [g.file for g in b.collision] and a.collision


def test_package_not_found_warns_per_mesh(monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    with pytest.warns(UserWarning, match=r"link 'panda_link3'.*link3\.stl"):
        g = load_geometry(urdf_path("panda"), visual=False)
    meshes = open(urdf_path("panda")).read().count("meshes/collision/")
    assert len(g.warnings) == meshes > 0
    assert g.collision and all(isinstance(o.shape, Box) and "finger" in o.link for o in g.collision)  # kept


def written_meshes(folder):
    box = trimesh.creation.box((0.2, 0.4, 0.6))
    (folder / "meshes").mkdir()
    box.export(folder / "meshes" / "box.stl")
    box.export(folder / "meshes" / "box.obj")
    trimesh.creation.icosphere(radius=0.1).export(folder / "meshes" / "ball.dae")
    return box


URDF = """<robot name="r">
  <material name="red"><color rgba="1 0 0 1"/></material>
  <link name="base">
    <collision><origin xyz="0 0 0.1" rpy="0 0 1.5707963267948966"/><geometry><box size="0.1 0.2 0.3"/></geometry></collision>
    <collision><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><geometry><cylinder radius="0.04" length="0.5"/></geometry></collision>
    <collision><geometry><capsule radius="0.03" length="0.2"/></geometry></collision>
    <visual><geometry><mesh filename="meshes/box.stl" scale="2 1 1"/></geometry><material name="red"/></visual>
    <visual><geometry><mesh filename="meshes/box.obj"/></geometry></visual>
    <visual><geometry><mesh filename="file://{folder}/meshes/ball.dae"/></geometry><material name="x"><color rgba="0 0 1 0.5"/></material></visual>
  </link>
  <link name="tip">
    <collision><geometry><mesh filename="meshes/missing.stl"/></geometry></collision>
    <collision><geometry><box size="0.01 0.01 0.01"/></geometry></collision>
    <collision><geometry><cone radius="1"/></geometry></collision>
  </link>
  <joint name="j" type="revolute"><parent link="base"/><child link="tip"/><origin xyz="0 0 0.5"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""


def test_primitives_relative_meshes_and_missing_files(tmp_path):
    box = written_meshes(tmp_path)
    path = tmp_path / "r.urdf"
    path.write_text(URDF.format(folder=tmp_path))
    with pytest.warns(UserWarning) as record:
        g = load_geometry(path)
    messages = [str(w.message) for w in record]
    assert any("'tip'" in m and "missing.stl" in m for m in messages)
    assert any("'tip'" in m and "cone" in m for m in messages)
    base = [o for o in g.collision if o.link == "base"]
    assert [type(o.shape) for o in base] == [Box, Sphere, Cylinder, Capsule]
    assert base[0].shape.size == (0.1, 0.2, 0.3)
    assert np.allclose(base[0].placement[:3, 3], [0, 0, 0.1])
    assert np.allclose(base[0].placement[:3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-12)
    assert (base[2].shape.radius, base[2].shape.length, base[3].shape.length) == (0.04, 0.5, 0.2)
    tip = [o for o in g.collision if o.link == "tip"]
    assert len(tip) == 1 and isinstance(tip[0].shape, Box)  # the missing mesh left out, the box kept
    stl, obj, dae = g.visual
    assert np.allclose(stl.shape.vertices.min(0), box.bounds[0] * [2, 1, 1])
    assert np.allclose(stl.shape.vertices.max(0), box.bounds[1] * [2, 1, 1])
    assert np.allclose(obj.shape.vertices.max(0), box.bounds[1])
    assert np.allclose(np.linalg.norm(dae.shape.vertices, axis=1), 0.1)
    assert stl.color == (1.0, 0.0, 0.0, 1.0) and dae.color == (0.0, 0.0, 1.0, 0.5) and obj.color is None
    assert stl.file == str(tmp_path / "meshes" / "box.stl")
    g2 = pickle.loads(pickle.dumps(g))
    assert np.array_equal(g2.visual[0].shape.vertices, stl.shape.vertices) and g2.warnings == g.warnings
    g.check_model(pyoptc.Model.from_urdf(str(path)))


@pytest.mark.parametrize("text, match", [
    ("<robot><link name='a'/>", "well-formed"),
    ("<!DOCTYPE r [<!ENTITY a 'b'>]><robot name='r'/>", "entity"),
    ("<notrobot><robot/></notrobot>", "root element"),
])
def test_bad_urdf_text_is_a_value_error(text, match):
    with pytest.raises(ValueError, match=match):
        load_geometry(text)


def test_not_a_file(tmp_path):
    with pytest.raises(ValueError, match="not a regular file"):
        load_geometry(str(tmp_path))


def test_shape_values_are_checked():
    with pytest.raises(ValueError, match="Sphere radius"):
        Sphere(-1.0)
    with pytest.raises(ValueError, match="Box size"):
        Box((1.0, 0.0, 1.0))
    with pytest.raises(ValueError, match="rotation"):
        Sphere(1.0, rotation=np.ones((3, 3)))
    with pytest.raises(ValueError, match="position"):
        Cylinder(1.0, 1.0, position=(0, np.nan, 0))


def test_another_robots_geometry_is_refused():
    g = load_geometry(urdf_path("panda"), package_dirs=[PACKAGE_DIR], visual=False)
    with pytest.raises(ValueError, match="not frames of the model"):
        g.check_model(pyoptc.Model.from_urdf(urdf_path("ur5")))
    model = pyoptc.Model.from_urdf(panda7_xml())
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        g.check_model(model)


def test_blank_lines_before_the_xml_declaration_are_read_as_urdfdom_reads_them(tmp_path):
    """pybullet_data's differential/diff_ring.urdf starts with a newline before <?xml ...?>: urdfdom loads it,
    so its geometry must load too (the same box as without the newline), not fail as "not well-formed"."""
    body = ("<?xml version='1.0'?>\n<robot name='r'><link name='base'><collision><origin xyz='0 0 0.1'/>"
            "<geometry><box size='0.1 0.2 0.3'/></geometry></collision></link></robot>\n")
    plain, padded = tmp_path / "plain.urdf", tmp_path / "padded.urdf"
    plain.write_text(body)
    padded.write_text("\n \n" + body)
    model = pyoptc.Model.from_urdf(str(padded))
    box, = model.collision_geometry.collision
    assert box.link == "base" and box.shape.size == (0.1, 0.2, 0.3) and np.allclose(box.placement[:3, 3], [0, 0, 0.1])
    assert box.shape == load_geometry(plain).collision[0].shape
