"""Collision avoidance in plans: ``prob.avoid(obstacles, margin)`` and
``prob.avoid_self_collision(margin, disable=...)`` as path constraints (so at every collocation point,
and between them with ``enforce_between``), on the model's collision geometry
(``model.collision_geometry``, from ``Model.from_urdf(path, package_dirs=...)``) or a RobotGeometry
given as ``geometry=``.

Each link's collision geometry is covered by a few spheres (:func:`pyoptc.geometry.spheres.fit_spheres`,
conservative: every vertex inside); a sphere of centre c(q) = p(q) + R(q) c_link and radius r must
keep ``sdf(c) - r >= margin`` from each obstacle, where sdf is the obstacle's closed-form signed
distance (sphere, box, capsule, cylinder, half-space; written so that its gradient is continuous
outside the solid, and never larger than the exact distance), and ``|c_a - c_b| - r_a - r_b >=
margin`` between the spheres of two links that may collide (not adjacent, not on one body, not
disabled). A sphere-obstacle pair that can never break the margin (a bound from the chain's reach,
:func:`_reachable`) has no row. A start or goal configuration in collision (exact distance on the meshes, through coal)
or whose spheres break the margin is a ValueError naming the link and the obstacle. This module
builds the constraint functions and checks the ends; it must not transcribe or solve.
"""
from __future__ import annotations

from dataclasses import dataclass, fields

import casadi as cs
import numpy as np

from ..geometry.distance import CollisionChecker, _obstacle_items, adjacent_or_same_body
from ..geometry.shapes import Box, Capsule, Cylinder, HalfSpace, Sphere
from ..geometry.spheres import fit_spheres
from ..geometry.urdf import RobotGeometry
from .spec import PathConstraint

_EPS = 1e-6  # [m]: sqrt(x^2 + eps^2) - eps <= |x|, smooth at 0, never above the exact distance


def _norm(x):
    return cs.sqrt(cs.sumsqr(x) + _EPS**2) - _EPS


def signed_distance(shape, p):
    """Closed-form signed distance [m] from the world point p (3,) (CasADi) to the solid ``shape``."""
    R, t = np.asarray(shape.rotation), np.asarray(shape.position)
    x = cs.mtimes(R.T, p - t)  # the point in the shape's frame
    if isinstance(shape, Sphere):
        return _norm(x) - shape.radius
    if isinstance(shape, HalfSpace):
        return cs.dot(np.array(shape.normal), x) - shape.offset
    if isinstance(shape, Capsule):
        z = cs.fmin(cs.fmax(x[2], -shape.length / 2), shape.length / 2)
        return _norm(x - cs.vertcat(0, 0, z)) - shape.radius
    if isinstance(shape, Box):
        d = cs.fabs(x) - np.asarray(shape.size) / 2
    elif isinstance(shape, Cylinder):
        d = cs.vertcat(_norm(x[:2]) - shape.radius, cs.fabs(x[2]) - shape.length / 2)
    else:
        raise ValueError(f"obstacles in a plan are primitives (Sphere, Box, Capsule, Cylinder, HalfSpace); "
                         f"got a {type(shape).__name__}: cover a mesh by boxes, or use its bounding box")
    return _norm(cs.fmax(d, 0)) + cs.fmin(cs.mmax(d), 0)


@dataclass(frozen=True)
class CollisionConstraint(PathConstraint):
    """A path constraint of avoid / avoid_self_collision: ``checker``, the exact distances of the same
    pairs (coal, for the ends and verify); ``labels``, the (link, obstacle or link) of each row;
    ``arguments``, the call that made it ({"kind": "avoid" | "self_collision", "name", "margin",
    "max_spheres", "obstacles": {name: Shape} | "disable": [(link, link)], "own_geometry": whether the
    geometry was the model's}) ."""

    checker: object = None
    labels: tuple = ()
    arguments: dict = None


def collision_constraints(path_constraints) -> list[CollisionConstraint]:
    return [c for c in path_constraints if isinstance(c, CollisionConstraint)]


class CollisionAvoidance:
    """Problem's collision methods (a mixin of :class:`pyoptc.ocp.problem.Problem`)."""

    def _sphere_centers(self, q, spheres):
        """[(link, world centres (3, k) expression, radii (k,))] at the reduced configuration q."""
        out = []
        for s in spheres:
            p, R = self.frame_position(s.link)(q), self.frame_rotation(s.link)(q)
            out.append((s.link, cs.repmat(p, 1, len(s.radii)) + cs.mtimes(R, s.centers.T), s.radii))
        return out

    def _collision_geometry(self, geometry, what: str) -> RobotGeometry:
        """``geometry``, or the model's (Model.from_urdf's); ValueError naming what to pass when there is none."""
        if geometry is None:
            geometry = getattr(self.model, "collision_geometry", None)
            if geometry is None:
                raise ValueError(f"{what}: the model has no collision geometry (it was not loaded by Model.from_urdf: "
                                 "a ModelBuilder, DH or MJCF model, or a state without its URDF); load it with "
                                 "pyoptc.Model.from_urdf(path, package_dirs=[...]) or pass "
                                 "geometry=pyoptc.geometry.load_geometry(urdf, package_dirs=[...])")
        if not isinstance(geometry, RobotGeometry):
            raise ValueError(f"{what}: geometry must be a pyoptc.geometry.RobotGeometry, got {type(geometry).__name__}")
        geometry.check_model(self.model)
        return geometry

    def _add_collision_rows(self, name, rows_of, margin, checker, arguments):
        q, v, tau = cs.SX.sym("q", self.nq), cs.SX.sym("v", self.nv), cs.SX.sym("tau", self.nv)
        rows, labels = rows_of(q)
        if not rows:
            raise ValueError(f"{name}: no pair to keep apart (no collision geometry, or every pair disabled)")
        # (cse: the links' kinematics, built once per link, share their common chain: a graph ~half as large)
        function = cs.Function(name, [q, v, tau], [cs.vertcat(*rows)], ["q", "v", "tau"], ["out"], {"cse": True})
        self.path_constraint(function, lower=margin, name=name)
        plain = self.path_constraints[-1]
        self.path_constraints[-1] = CollisionConstraint(**{f.name: getattr(plain, f.name) for f in fields(plain)},
                                                        checker=checker, labels=tuple(labels), arguments=arguments)
        self.check_clearance()

    def avoid(self, obstacles, margin: float = 0.02, *, geometry: RobotGeometry | None = None, max_spheres: int = 4,
              name: str | None = None):
        """Keep the links' collision geometry at least ``margin`` [m] from each of ``obstacles``
        (primitive shapes placed in the world: a list, or a dict name -> shape) at every collocation
        point. The geometry is the model's (``model.collision_geometry``: Model.from_urdf(path,
        package_dirs=[...])) unless ``geometry`` (a RobotGeometry of this robot, e.g.
        ``pyoptc.geometry.load_geometry(urdf, package_dirs=...)``) is given. Each link is covered by up to
        ``max_spheres`` (1 to 32) spheres per element. Returns self."""
        margin = _margin(margin)
        own = geometry is None
        geometry = self._collision_geometry(geometry, "avoid")
        max_spheres = _sphere_count(max_spheres)
        items = _obstacle_items(obstacles)
        for obstacle_name, shape in items:
            signed_distance(shape, cs.SX.zeros(3))  # a mesh obstacle: ValueError now
        spheres = fit_spheres(geometry, max_spheres)
        keep = _reachable(self.reduced_model, spheres, items, margin)

        def rows_of(q):
            rows, labels = [], []
            for s, (link, centers, radii) in zip(spheres, self._sphere_centers(q, spheres)):
                for obstacle_name, shape in items:
                    for k, r in enumerate(radii):
                        if keep(s, k, obstacle_name):
                            rows.append(signed_distance(shape, centers[:, k]) - r)
                            labels.append((link, obstacle_name))
            return rows, labels

        checker = CollisionChecker(self.model, geometry, dict(items), self_collision=False)
        name = name or f"avoid_{len(collision_constraints(self.path_constraints))}"
        self._add_collision_rows(name, rows_of, margin, checker, {
            "kind": "avoid", "name": name, "margin": margin, "max_spheres": max_spheres, "obstacles": dict(items),
            "own_geometry": own})
        return self

    def avoid_self_collision(self, margin: float = 0.01, *, geometry: RobotGeometry | None = None, disable=(),
                             srdf=None, max_spheres: int = 4, name: str = "self_collision"):
        """Keep every two links that may touch (not adjacent, not on one body, not in ``disable`` (pairs
        of link names) nor in the ``srdf``'s disable_collisions) ``margin`` [m] apart, on their sphere
        covers; the geometry as in :meth:`avoid`. Returns self."""
        margin = _margin(margin)
        own = geometry is None
        geometry = self._collision_geometry(geometry, "avoid_self_collision")
        max_spheres = _sphere_count(max_spheres)
        checker = CollisionChecker(self.model, geometry, (), disable=disable, srdf=srdf)
        spheres = fit_spheres(geometry, max_spheres)

        def rows_of(q):
            placed = self._sphere_centers(q, spheres)
            rows, labels = [], []
            for i, (link_a, ca, ra) in enumerate(placed):
                for link_b, cb, rb in placed[i + 1:]:
                    if frozenset((link_a, link_b)) in checker.disabled or adjacent_or_same_body(self.model, link_a, link_b):
                        continue
                    for k, r in enumerate(ra):
                        for m, s in enumerate(rb):
                            rows.append(_norm(ca[:, k] - cb[:, m]) - r - s)
                            labels.append((link_a, link_b))
            return rows, labels

        self._add_collision_rows(name, rows_of, margin, checker, {
            "kind": "self_collision", "name": name, "margin": margin, "max_spheres": max_spheres,
            "disable": sorted(tuple(sorted(p)) for p in checker.disabled), "own_geometry": own})
        return self

    def check_clearance(self) -> None:
        """ValueError if the start (or a goal configuration) collides, or its spheres break a margin."""
        for c in collision_constraints(self.path_constraints):
            name, function, labels, margin, checker = c.name, c.function, c.labels, float(c.lower[0]), c.checker
            ends = [("start", self.q0)]
            if self.goal_spec is not None and self.goal_spec.q is not None:
                ends.append(("goal", self.goal_spec.q))
            for what, q in ends:
                if q is None:
                    continue
                exact = checker.min_distance(self.full_configuration(q))
                if exact is not None and exact.distance < 0:
                    raise ValueError(f"{name}: the {what} configuration is in collision: {exact.a} and {exact.b} "
                                     f"penetrate by {-exact.distance:.4g} m")
                values = np.asarray(function(q, np.zeros(self.nv), np.zeros(self.nv))).ravel()
                k = int(np.argmin(values))
                if values[k] < margin - 1e-9:
                    a, b = labels[k]
                    raise ValueError(f"{name}: at the {what} configuration the spheres covering {a!r} come within "
                                     f"{values[k]:.4g} m of {b!r}, less than the margin {margin} m (exact distance of "
                                     f"the closest pair {exact.distance:.4g} m): move the {what} or lower the margin")


def _reachable(model, spheres, obstacles, margin: float):
    """keep(link spheres, k, obstacle name): whether sphere k may come within ``margin`` of the obstacle.

    On a fixed base, a sphere's centre c stays within rho of o, the origin of the first joint of its
    chain (fixed in the world; a revolute joint turns about its origin): rho = |c in its body| + the
    lengths of the joint offsets between that body and o (triangle inequality). The signed distance is
    1-Lipschitz, so sdf(c) - r >= sdf(o) - rho - r: a pair with sdf(o) - rho - r > margin can never break
    it (a sphere on the root link: rho = 0, a constant row) and has no row. Floating bases and chains
    with a prismatic joint keep every row. One row is kept at least (the nearest)."""
    if model.floating_base:
        return lambda s, k, name: True
    point = cs.SX.sym("p", 3)
    sdf = {name: cs.Function("sdf", [point], [signed_distance(shape, point)]) for name, shape in obstacles}
    slack = {}
    parents, tree = model.body_parents, model.body_tree_transforms
    for s in spheres:
        E, r = model.frame_transform(s.link)
        body, length = model.frame_body(s.link), 0.0
        while body >= 0 and parents[body] >= 0:
            if model.body_joint_types[body] != "revolute":
                break
            length += float(np.linalg.norm(tree[body][1]))
            body = parents[body]
        if body >= 0 and model.body_joint_types[body] != "revolute":
            continue  # (a prismatic or ball joint on the way: no bound here)
        o = np.asarray(tree[body][1]) if body >= 0 else None
        for k, c in enumerate(s.centers):
            c_body = np.asarray(r) + np.asarray(E).T @ c
            center, rho = (c_body, 0.0) if o is None else (o, length + float(np.linalg.norm(c_body)))
            for name in sdf:
                slack[(id(s), k, name)] = float(sdf[name](center)) - rho - s.radii[k] - margin
    nearest = min(slack.values(), default=0.0)
    return lambda s, k, name: slack.get((id(s), k, name), -1.0) <= max(nearest, 0.0)


def _sphere_count(max_spheres) -> int:
    if isinstance(max_spheres, bool) or not isinstance(max_spheres, (int, np.integer)) or not 1 <= max_spheres <= 32:
        raise ValueError(f"max_spheres: spheres per collision element, an integer from 1 to 32, got {max_spheres!r}")
    return int(max_spheres)


def _margin(margin) -> float:
    m = float(margin)
    if not np.isfinite(m):
        raise ValueError(f"margin: must be finite [m], got {margin!r}")
    return m


def min_distance_along(sol, points: int = 10) -> tuple[float, tuple | None]:
    """(smallest signed distance [m], (a, b, t [s]) where it occurs) over the solution's dense
    interpolation (``points`` samples per interval, ends included), on the exact geometry (coal) of
    the problem's ``avoid`` / ``avoid_self_collision``; (inf, None) without them."""
    checkers = [c.checker for c in collision_constraints(sol.spec.path_constraints)]
    if not checkers or not np.isfinite(sol.T):
        return np.inf, None
    t = np.linspace(0.0, sol.T, sol.N * int(points) + 1)
    q = sol.full_q(sol.sample(t).q)
    best, where = np.inf, None
    for checker in checkers:
        for ti, qi in zip(t, q):
            d = checker.min_distance(qi)
            if d is not None and d.distance < best:
                best, where = d.distance, (d.a, d.b, float(ti))
    return float(best), where
