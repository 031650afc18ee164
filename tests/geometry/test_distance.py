"""Signed distances against closed forms (sphere-sphere, sphere-box, box-half-space, a sphere inside
a mesh) and against Pinocchio's computeDistances on the Panda's own collision meshes; the pairs
left out (one body, adjacent bodies, disable=, an SRDF's disable_collisions)."""
from __future__ import annotations

import numpy as np
import pytest

import pyoptc
from pyoptc.geometry import Box, CollisionChecker, HalfSpace, Mesh, RobotGeometry, Sphere, load_geometry
from pyoptc.geometry.distance import _distance, _Solid, winding_number
from pyoptc.geometry.shapes import rpy_matrix
from robots import ROBOTS_DIR, urdf_path

coal = pytest.importorskip("coal")
trimesh = pytest.importorskip("trimesh")
PACKAGE_DIR = str(ROBOTS_DIR.parent.parent)


def signed(a, b):
    return _distance(_Solid(a), a.pose, _Solid(b), b.pose)[0]


def box_distance(center, half, p):
    """Closed form: signed distance from p to an axis-aligned box (outside: |max(|d| - h, 0)|; inside:
    max(|d| - h) < 0)."""
    d = np.abs(np.asarray(p) - center) - half
    return np.linalg.norm(np.maximum(d, 0)) + min(d.max(), 0.0)


def test_sphere_sphere_closed_form():
    rng = np.random.default_rng(0)
    for _ in range(20):
        c1, c2 = rng.normal(size=3), rng.normal(size=3)
        r1, r2 = rng.uniform(0.1, 1, 2)
        expected = np.linalg.norm(c1 - c2) - r1 - r2
        assert signed(Sphere(r1, position=c1), Sphere(r2, position=c2)) == pytest.approx(expected, abs=1e-6)


def test_sphere_box_closed_form_rotated():
    rng = np.random.default_rng(1)
    half = np.array([0.3, 0.2, 0.5])
    for _ in range(30):
        R = rpy_matrix(rng.uniform(-3, 3, 3))
        t = rng.normal(size=3)
        p_local = rng.uniform(-1.5, 1.5, 3)
        r = 0.1
        expected = box_distance(np.zeros(3), half, p_local) - r
        got = signed(Box(2 * half, position=t, rotation=R), Sphere(r, position=t + R @ p_local))
        assert got == pytest.approx(expected, abs=1e-6)


def test_box_halfspace_lowest_corner():
    rng = np.random.default_rng(2)
    size = np.array([0.4, 0.2, 0.6])
    for _ in range(20):
        R = rpy_matrix(rng.uniform(-3, 3, 3))
        t = rng.normal(size=3) * 0.3
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * size / 2
        lowest = min(t[2] + (R @ c)[2] for c in corners)
        assert signed(Box(size, position=t, rotation=R), HalfSpace((0, 0, 1), 0.0)) == pytest.approx(lowest, abs=1e-6)


def test_sphere_inside_a_mesh_penetrates():
    box = trimesh.creation.box((1.0, 1.0, 1.0))
    mesh = Mesh(vertices=box.vertices, faces=box.faces)
    assert signed(mesh, Sphere(0.2, position=(0.8, 0, 0))) == pytest.approx(0.1, abs=1e-9)  # outside: exact
    assert signed(mesh, Sphere(0.1, position=(0.1, 0, 0))) == pytest.approx(-0.5, abs=1e-6)  # wholly inside
    assert signed(mesh, HalfSpace((0, 0, 1), -0.7)) == pytest.approx(0.2, abs=1e-9)
    ring = trimesh.creation.annulus(0.3, 0.5, 0.2, sections=32)  # a sphere in the ring's hole: apart, the exact
    gap = 0.3 * np.cos(np.pi / 32) - 0.1  # gap to the inner polygon's flats
    assert signed(Mesh(vertices=ring.vertices, faces=ring.faces), Sphere(0.1)) == pytest.approx(gap, abs=1e-9)
    assert winding_number(box.vertices, box.faces, np.array([0.2, 0.1, 0.0])) == pytest.approx(1.0)
    assert winding_number(box.vertices, box.faces, np.array([0.7, 0.1, 0.0])) == pytest.approx(0.0, abs=1e-12)


@pytest.fixture(scope="module")
def panda():
    path = urdf_path("panda")
    return path, pyoptc.Model.from_urdf(path), load_geometry(path, package_dirs=[PACKAGE_DIR], visual=False)


def test_pairs_left_out(panda):
    _, model, geometry = panda
    checker = CollisionChecker(model, geometry)
    names = {frozenset((checker.links[i][0].link, checker.links[j][0].link)) for i, j in checker.pairs}
    assert frozenset(("panda_link1", "panda_link2")) not in names  # adjacent
    assert frozenset(("panda_link7", "panda_hand")) not in names  # one body (fixed joint link7-link8-hand)
    assert frozenset(("panda_link1", "panda_link3")) in names
    fewer = CollisionChecker(model, geometry, disable=[("panda_link1", "panda_link3")])
    assert len(fewer.pairs) == len(checker.pairs) - 1
    srdf = '<robot name="panda"><disable_collisions link1="panda_link1" link2="panda_link3" reason="Never"/></robot>'
    assert CollisionChecker(model, geometry, srdf=srdf).pairs == fewer.pairs
    with pytest.raises(ValueError, match="'nolink'"):
        CollisionChecker(model, geometry, disable=[("nolink", "panda_link1")])


def test_panda_distances_match_pinocchio(panda):
    pin = pytest.importorskip("pinocchio")
    path, model, geometry = panda
    wall = Box((0.05, 1.0, 1.0), position=(0.5, 0.0, 0.5))
    checker = CollisionChecker(model, geometry, obstacles={"wall": wall})
    pmodel = pin.buildModelFromUrdf(path)
    pgeom = pin.buildGeomFromUrdf(pmodel, path, pin.GeometryType.COLLISION, package_dirs=[PACKAGE_DIR])
    wall_id = pgeom.addGeometryObject(pin.GeometryObject("wall", 0, 0, pin.SE3(np.eye(3), np.array(wall.position)),
                                                         coal.Box(*wall.size)))
    by_name = {}
    for k, (g, _) in enumerate(checker.links):
        by_name[g.name] = k
    for i, j in checker.pairs:
        pgeom.addCollisionPair(pin.CollisionPair(i, j))
    for k in range(len(checker.links)):
        pgeom.addCollisionPair(pin.CollisionPair(k, wall_id))
    pdata, gdata = pmodel.createData(), pgeom.createData()
    rng = np.random.default_rng(4)
    compared = 0
    for _ in range(5):
        q = rng.uniform(model.lower_position_limit, model.upper_position_limit)
        pin.computeDistances(pmodel, pdata, pgeom, gdata, q)
        expected = {}
        for cp, res in zip(pgeom.collisionPairs, gdata.distanceResults):
            expected[(cp.first, cp.second)] = res.min_distance
        for d in checker.distances(q):
            i = by_name[d.a]
            j = wall_id if d.b == "wall" else by_name[d.b]
            ref = expected[(min(i, j), max(i, j))]
            if ref > 1e-6:  # outside: both are the distance between the meshes (Pinocchio's GJK tolerance 1e-6)
                assert d.distance == pytest.approx(ref, abs=1e-6)
                compared += 1
            else:  # touching or crossing: both see contact (ours the hull's penetration depth)
                assert d.distance <= 1e-9
    assert compared > 100


def test_min_distance_names_the_pair(panda):
    _, model, geometry = panda
    floor = HalfSpace((0, 0, 1), -0.5)
    checker = CollisionChecker(model, geometry, obstacles=[floor], self_collision=False)
    q = np.zeros(model.nq)
    d = checker.min_distance(q)
    assert d.b == "obstacle 0" and d.distance == pytest.approx(0.5 + min(
        (checker.placements(q)[k][:3, :3] @ g.shape.vertices.T + checker.placements(q)[k][:3, 3:]).T[:, 2].min()
        for k, (g, _) in enumerate(checker.links) if isinstance(g.shape, Mesh)), abs=1e-9)
    assert CollisionChecker(model, RobotGeometry(), self_collision=False).min_distance(q) is None


def test_min_distance_is_the_smallest_of_all_pairs(panda, monkeypatch):
    """min_distance measures the pairs in the order of their bounding balls' distance and stops when that
    lower bound passes the closest found: the same pair and number as the smallest of distances(), at
    random configurations with obstacles of every kind and self-collision, with fewer coal queries."""
    from pyoptc.geometry import Capsule, Cylinder, distance as distance_module

    _, model, geometry = panda
    obstacles = {"wall": Box((0.1, 0.6, 0.8), position=(0.55, 0.0, 0.4), rotation=rpy_matrix((0.0, 0.0, 0.4))),
                 "ball": Sphere(0.1, position=(0.0, 0.45, 0.5)), "post": Cylinder(0.04, 1.0, position=(-0.4, 0, 0.5)),
                 "bar": Capsule(0.05, 0.6, position=(0.3, -0.4, 0.7), rotation=rpy_matrix((1.2, 0.0, 0.0))),
                 "floor": HalfSpace((0, 0, 1), -0.3), "link": geometry.collision[3].shape}
    a = np.linspace(0, 2 * np.pi, 13)
    farthest = {  # (the solids' farthest points from their centre, in their frame)
        "wall": np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * np.array([0.05, 0.3, 0.4]),
        "ball": np.array([[0.1, 0, 0], [0, 0, -0.1]]), "post": np.c_[0.04 * np.cos(a), 0.04 * np.sin(a), 0.5 + 0 * a],
        "bar": np.array([[0, 0, 0.35], [0, 0, -0.35], [0.05, 0, 0.3]])}
    for name, points in farthest.items():
        centre, radius = distance_module._bounding_ball(obstacles[name])
        assert np.linalg.norm(points - centre, axis=1).max() == pytest.approx(radius, abs=1e-12)
    for g in (g for g in geometry.collision if isinstance(g.shape, Mesh)):
        centre, radius = distance_module._bounding_ball(g.shape)
        assert np.linalg.norm(g.shape.vertices - centre, axis=1).max() <= radius
    checker = CollisionChecker(model, geometry, obstacles=obstacles)
    measured = []
    original = distance_module._distance
    monkeypatch.setattr(distance_module, "_distance", lambda *a: measured.append(1) or original(*a))
    rng = np.random.default_rng(9)
    fewer = 0
    for q in rng.uniform(model.lower_position_limit, model.upper_position_limit, (40, model.nq)):
        for which in ({}, {"self_collision": False}, {"obstacles": False}):
            everything = checker.distances(q, **which)
            expected = min(everything, key=lambda d: d.distance)
            measured.clear()
            got = checker.min_distance(q, **which)
            assert (got.a, got.b, got.distance) == (expected.a, expected.b, expected.distance)
            fewer += len(measured) < len(everything)
    assert fewer > 60  # (most calls measure only some of the pairs)


def test_shapes_as_data_and_the_checker_pickle(panda, tmp_path):
    import pickle

    from pyoptc.geometry import Capsule, Cylinder, shape_from_dict

    box = trimesh.creation.box((0.2, 0.2, 0.2))
    box.export(tmp_path / "box.stl")
    shapes = [Sphere(0.1, position=(1, 2, 3)), Box((1, 2, 3), rotation=rpy_matrix((0.1, 0.2, 0.3))),
              Capsule(0.1, 0.5), Cylinder(0.2, 0.3), HalfSpace((0, 0, 2), 0.5),
              Mesh.from_file(tmp_path / "box.stl", scale=(2, 1, 1))]
    for shape in shapes:
        back = shape_from_dict(shape.to_dict(), base_dir=tmp_path)
        assert back.to_dict() == shape.to_dict()
    assert np.array_equal(shape_from_dict(shapes[-1].to_dict()).vertices, shapes[-1].vertices)
    with pytest.raises(ValueError, match="type one of"):
        shape_from_dict({"type": "cone"})
    with pytest.raises(ValueError, match="Sphere"):
        shape_from_dict({"type": "sphere", "radius": 1, "colour": 2})
    _, model, geometry = panda
    checker = CollisionChecker(model, geometry, {"floor": HalfSpace((0, 0, 1), -0.3)}, disable=[("panda_link1", "panda_link3")])
    copy = pickle.loads(pickle.dumps(checker))
    q = np.array([0.1, -0.3, 0.2, -2.0, 0.1, 1.8, 0.8, 0.01, 0.01])
    assert [d.distance for d in copy.distances(q)] == [d.distance for d in checker.distances(q)]
    assert copy.pairs == checker.pairs
