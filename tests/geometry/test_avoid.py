"""Collision avoidance in plans: the sphere covers hold every vertex; the closed-form signed distances
of the constraint against coal; a Panda reach that the straight joint-space motion would drive through
a wall, planned with prob.avoid and checked collision-free on the URDF's own meshes with Pinocchio's
GeometryModel and coal (the oracle, independent of pyoptc.geometry); ends in collision refused."""
from __future__ import annotations

import re
import time

import casadi as cs
import numpy as np
import pytest

import pyoptc
from pyoptc.geometry import Box, Capsule, CollisionChecker, Cylinder, HalfSpace, Sphere, load_geometry
from pyoptc.geometry.distance import _distance, _Solid
from pyoptc.geometry.shapes import rpy_matrix
from pyoptc.geometry import spheres as spheres_module
from pyoptc.geometry.spheres import fit_spheres
from pyoptc.ocp import IpoptSolver, Problem
from pyoptc.ocp.ipopt import WARM_START_OPTIONS
from pyoptc.ocp.collision import signed_distance
from robots import ROBOTS_DIR, panda7_xml, urdf_path

coal = pytest.importorskip("coal")
pin = pytest.importorskip("pinocchio")
PACKAGE_DIR = str(ROBOTS_DIR.parent.parent)
START = np.array([-1.2, 0.4, 0.0, -1.9, 0.0, 2.3, 0.8])
GOAL = np.array([1.2, 0.4, 0.0, -1.9, 0.0, 2.3, 0.8])
WALL = Box((0.1, 0.3, 0.5), position=(0.35, 0.0, 0.25))


@pytest.fixture(scope="module")
def panda():
    model = pyoptc.Model.from_urdf(panda7_xml())
    return model, load_geometry(urdf_path("panda"), package_dirs=[PACKAGE_DIR], visual=False)


def test_sphere_cover_holds_every_vertex_and_is_fast(panda):
    _, geometry = panda
    spheres_module._CACHE.clear()  # (timed from scratch)
    t0 = time.perf_counter()
    spheres = {s.link: s for s in fit_spheres(geometry, max_per_link=4)}
    elapsed = time.perf_counter() - t0
    for g in geometry.collision:
        s = spheres[g.link]
        if isinstance(g.shape, Box):  # the fingers' boxes: their corners
            V = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * np.array(g.shape.size) / 2
        else:
            V = g.shape.vertices
        V = V @ g.placement[:3, :3].T + g.placement[:3, 3]
        inside = np.linalg.norm(V[:, None, :] - s.centers[None], axis=2) <= s.radii[None]
        assert inside.any(axis=1).all(), g.name
    assert sum(len(s.radii) for s in spheres.values()) <= 4 * len(geometry.collision)
    print(f"sphere fit of the Panda: {elapsed:.3f} s")


@pytest.mark.parametrize("shape", [
    Sphere(0.2, position=(0.1, 0.2, 0.3)),
    Box((0.3, 0.2, 0.5), position=(0.1, -0.2, 0.0), rotation=rpy_matrix((0.3, -0.5, 1.0))),
    Capsule(0.1, 0.4, position=(0.0, 0.1, 0.2), rotation=rpy_matrix((1.0, 0.2, 0.0))),
    Cylinder(0.15, 0.3, position=(-0.1, 0.0, 0.1), rotation=rpy_matrix((0.0, 0.7, 0.3))),
    HalfSpace((0.2, 0.1, 1.0), 0.05, position=(0.0, 0.0, 0.1)),
])
def test_closed_form_signed_distance_against_coal(shape):
    p = cs.SX.sym("p", 3)
    f = cs.Function("sdf", [p], [signed_distance(shape, p)])
    rng = np.random.default_rng(5)
    for x in rng.uniform(-0.8, 0.8, (40, 3)):
        tiny = Sphere(1e-9, position=x)  # coal's distance to a point
        expected = _distance(_Solid(shape), shape.pose, _Solid(tiny), tiny.pose)[0] + 1e-9
        got = float(f(x))
        assert got <= expected + 1e-9  # never above the exact distance
        tolerance = 1e-5 if expected > 0 or not isinstance(shape, Cylinder) else 1e-3
        assert got == pytest.approx(expected, abs=tolerance)


def pin_min_distance(qs, obstacle: Box) -> float:
    """Smallest distance between the Panda's collision meshes (Pinocchio's GeometryModel of the
    URDF with example-robot-data's meshes) and the box, by pinocchio.computeDistances (coal)."""
    path = urdf_path("panda")
    model = pin.buildModelFromUrdf(path)
    geom = pin.buildGeomFromUrdf(model, path, pin.GeometryType.COLLISION, package_dirs=[PACKAGE_DIR])
    box = geom.addGeometryObject(pin.GeometryObject("wall", 0, 0, pin.SE3(np.eye(3), np.array(obstacle.position)),
                                                    coal.Box(*obstacle.size)))
    for k in range(box):
        geom.addCollisionPair(pin.CollisionPair(k, box))
    data, gdata = model.createData(), geom.createData()
    best = np.inf
    for q in qs:
        pin.computeDistances(model, data, geom, gdata, np.concatenate([q, [0.0, 0.0]]))
        best = min(best, min(r.min_distance for r in gdata.distanceResults))
        pin.computeCollisions(model, data, geom, gdata, np.concatenate([q, [0.0, 0.0]]), False)
        if any(r.isCollision() for r in gdata.collisionResults):
            best = min(best, -1.0)
    return best


def test_panda_reach_around_a_wall(panda):
    model, geometry = panda
    straight = np.linspace(START, GOAL, 101)
    assert pin_min_distance(straight, WALL) < 0  # the straight motion runs through the wall
    assert pin_min_distance([START, GOAL], WALL) > 0.05
    prob = Problem(model, 20, 3.0).start(START).goal(GOAL).minimize_effort()
    prob.avoid([WALL], margin=0.02, geometry=geometry)
    sol = prob.solve(enforce_between=1)
    assert sol.success, sol.stats
    t = np.linspace(0.0, sol.T, 20 * 20 + 1)
    assert pin_min_distance(sol.full_q(sol.sample(t).q), WALL) > 0
    v = sol.verify()
    assert 0 < v.min_distance < 0.1 and v.closest[1] == "obstacle 0"


def test_collision_rows_start_ipopt_with_a_higher_barrier(panda):
    """A cold start of a plan with collision rows gets COLLISION_OPTIONS (mu_init = 1) under the user's
    options; a plan without them, and a warm start, keep theirs."""
    model, geometry = panda
    prob = Problem(model, 4, 1.0).start(START).goal(GOAL)
    free = prob.transcribe()
    walled = prob.avoid([WALL], geometry=geometry).transcribe()
    assert walled.avoids_collisions and not free.avoids_collisions
    assert IpoptSolver().options(walled)["mu_init"] == 1.0 and "mu_init" not in IpoptSolver().options(free)
    assert IpoptSolver({"mu_init": 0.1}).options(walled)["mu_init"] == 0.1
    assert IpoptSolver().options(walled, warm_start=True)["mu_init"] == WARM_START_OPTIONS["mu_init"]


def test_start_in_collision_names_link_and_obstacle(panda):
    model, geometry = panda
    hand = pyoptc.frame_pose(model, START, "panda_hand")[:3, 3]
    prob = Problem(model, 10, 1.0).start(START).goal(GOAL)
    with pytest.raises(ValueError, match=r"start configuration is in collision: panda_\w+/collision/\d and ball"):
        prob.avoid({"ball": Sphere(0.05, position=hand)}, geometry=geometry)
    near = HalfSpace((0, 0, 1), -0.1)  # 0.1 m below the base: clear of the meshes, not of their spheres + margin
    with pytest.raises(ValueError, match="spheres covering 'panda_link0' come within .* lower the margin"):
        Problem(model, 10, 1.0).start(START).avoid([near], margin=0.2, geometry=geometry)
    goal_prob = Problem(model, 10, 1.0).start(GOAL).goal(START)
    with pytest.raises(ValueError, match="goal configuration is in collision"):
        goal_prob.avoid({"ball": Sphere(0.05, position=hand)}, geometry=geometry)
    with pytest.raises(ValueError, match="primitives"):
        Problem(model, 10, 1.0).avoid({"m": geometry.collision[0].shape}, geometry=geometry)


PANDA_SRDF = str(ROBOTS_DIR / "panda_description" / "srdf" / "panda.srdf")


def test_self_collision_on_the_srdf_pairs(panda):
    model, geometry = panda
    exact = CollisionChecker(model, geometry, srdf=PANDA_SRDF)
    rng = np.random.default_rng(7)
    folded = next(q for q in (rng.uniform(model.lower_position_limit, model.upper_position_limit) for _ in range(2000))
                  if exact.min_distance(q).distance < 0)
    d = exact.min_distance(folded)
    with pytest.raises(ValueError, match="start configuration is in collision: " + d.a + " and " + d.b):
        Problem(model, 10, 1.0).start(folded).avoid_self_collision(geometry=geometry, srdf=PANDA_SRDF)
    prob = Problem(model, 10, 1.0).start(START)
    prob.avoid_self_collision(margin=0.0, geometry=geometry, srdf=PANDA_SRDF)
    c = prob.path_constraints[-1]
    assert c.name == "self_collision" and c.function.numel_out(0) >= len({
        frozenset((exact.links[i][0].link, exact.links[j][0].link)) for i, j in exact.pairs})
    values = np.asarray(c.function(START, np.zeros(7), np.zeros(7))).ravel()
    assert values.min() >= 0 and exact.min_distance(START).distance >= values.min()  # spheres are conservative


def test_verify_reports_a_penetration(panda):
    model, geometry = panda
    prob = Problem(model, 20, 3.0).start(START).goal(GOAL).minimize_effort()
    prob.avoid({"wall": WALL}, margin=-1.0, geometry=geometry)  # a margin that lets the links through the wall
    sol = prob.solve()
    assert not sol.success and sol.status == "Verification_Failed"  # (IPOPT converged; the verdict fails it)
    v = sol.verify()
    assert not v.passed
    assert any(re.match(r"collision: panda_\w+/collision/\d and wall penetrate", f) for f in v.failures)
    assert v.min_distance < 0 and v.closest[1] == "wall" and 0 < v.closest[2] < 3.0
    t = np.linspace(0.0, sol.T, 20 * 10 + 1)
    assert pin_min_distance(sol.full_q(sol.sample(t).q), WALL) < 0  # the oracle agrees



def test_rows_left_out_can_never_break_the_margin(panda):
    """avoid leaves out the sphere-obstacle pairs that the reach bound clears (collision._reachable): at
    random configurations within the limits, every sphere of a link without rows keeps the margin, on
    the world positions from the C++ kinematics (frame_pose), not on the CasADi rows it left out."""
    model, geometry = panda
    prob = Problem(model, 4, 1.0).start(START).avoid([WALL], margin=0.02, geometry=geometry)
    kept = {link for link, _ in prob.path_constraints[-1].labels}
    spheres = fit_spheres(geometry)
    left_out = [s for s in spheres if s.link not in kept]
    assert left_out and kept  # (the base links are far from the wall; the forearm and hand are not)
    p = cs.SX.sym("p", 3)
    sdf = cs.Function("sdf", [p], [signed_distance(WALL, p)])
    rng = np.random.default_rng(8)
    closest = np.inf
    for q in rng.uniform(model.lower_position_limit, model.upper_position_limit, (300, model.nq)):
        for s in left_out:
            T = pyoptc.frame_pose(model, q, s.link)
            for c, r in zip(s.centers, s.radii):
                closest = min(closest, float(sdf(T[:3, :3] @ c + T[:3, 3])) - r)
    assert closest >= 0.02
    cleared = Problem(model, 4, 1.0).start(START).avoid([WALL], margin=-10.0, geometry=geometry)
    assert 1 <= len(cleared.path_constraints[-1].labels) < len(prob.path_constraints[-1].labels)  # (the nearest kept)
