"""Exact distances between a robot's collision geometry and obstacles, and between its own links,
through coal (hpp-fcl's successor): :class:`CollisionChecker`.

A distance is signed: > 0 the gap [m] between the closest points, < 0 a penetration depth. Between
primitives coal's GJK/EPA gives both. A mesh is a BVH of its triangles (the exact surface, as
Pinocchio's GeometryModel holds it); where its surface touches or crosses the other solid, or the
other solid lies inside it, the BVH says <= 0 and the penetration is taken on the mesh's convex
hull (so a solid wholly inside a mesh is reported as penetrating, never as touching). Pairs of links
on the same body (merged through fixed joints) or on bodies joined by a joint (adjacent, as an SRDF
lists them) are left out, and so are the ``disable=`` pairs (link names, or an SRDF's
``disable_collisions``). This module computes distances at given configurations; it must not build
CasADi expressions (the OCP's sphere model does) nor import the OCP.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._core import frame_pose
from .shapes import Box, Capsule, Cylinder, HalfSpace, Mesh, Shape, Sphere
from .urdf import RobotGeometry, srdf_disabled_pairs


def _coal():
    try:
        import coal
    except ImportError:  # pragma: no cover - coal is a dependency of the geometry extra
        raise ImportError("pyoptc.geometry's distances need coal: pip install coal") from None
    return coal


class _Solid:
    """A shape as coal objects: the geometry, and for a mesh its convex hull (penetration depths)."""

    def __init__(self, shape: Shape):
        coal = _coal()
        self.shape, self.hull = shape, None
        self.ball = _bounding_ball(shape)  # (see CollisionChecker.min_distance)
        self.pose = shape.pose  # (in its owner's frame: a link's, or the world)
        if isinstance(shape, Sphere):
            self.geometry = coal.Sphere(shape.radius)
        elif isinstance(shape, Box):
            self.geometry = coal.Box(*shape.size)
        elif isinstance(shape, Capsule):
            self.geometry = coal.Capsule(shape.radius, shape.length)
        elif isinstance(shape, Cylinder):
            self.geometry = coal.Cylinder(shape.radius, shape.length)
        elif isinstance(shape, HalfSpace):
            self.geometry = coal.Halfspace(np.array(shape.normal), shape.offset)
        elif isinstance(shape, Mesh):
            bvh = coal.BVHModelOBBRSS()
            bvh.beginModel(len(shape.faces), len(shape.vertices))
            bvh.addVertices(np.ascontiguousarray(shape.vertices))
            bvh.addTriangles(np.ascontiguousarray(shape.faces))
            bvh.endModel()
            bvh.buildConvexHull(False, "")
            self.geometry, self.hull = bvh, bvh.convex
        else:
            raise TypeError(f"not a pyoptc.geometry shape: {type(shape).__name__}")


def _bounding_ball(shape: Shape) -> tuple[np.ndarray, float]:
    """(centre (3,) in the shape's own frame, radius [m]) of a ball holding the solid (inf for a half-space):
    a mesh's ball holds its vertices, so their convex hull too."""
    if isinstance(shape, Mesh):
        V = np.asarray(shape.vertices, dtype=float)
        centre = (V.min(0) + V.max(0)) / 2
        return centre, float(np.linalg.norm(V - centre, axis=1).max())
    radius = {Sphere: lambda s: s.radius, Box: lambda s: np.linalg.norm(s.size) / 2,
              Capsule: lambda s: s.length / 2 + s.radius, Cylinder: lambda s: np.hypot(s.length / 2, s.radius),
              HalfSpace: lambda s: np.inf}[type(shape)](shape)
    return np.zeros(3), float(radius)


def _transform(T: np.ndarray):
    return _coal().Transform3s(np.ascontiguousarray(T[:3, :3]), np.ascontiguousarray(T[:3, 3]))


def winding_number(vertices: np.ndarray, faces: np.ndarray, point: np.ndarray) -> float:
    """Generalized winding number of a closed triangle mesh about ``point`` (1 inside, 0 outside): the
    sum of the triangles' solid angles over 4 pi (Van Oosterom and Strackee, IEEE TBME 1983)."""
    r = vertices[faces] - point  # (m, 3, 3)
    n = np.linalg.norm(r, axis=2)
    a, b, c = r[:, 0], r[:, 1], r[:, 2]
    det = np.einsum("ij,ij->i", a, np.cross(b, c))
    den = (n[:, 0] * n[:, 1] * n[:, 2] + np.einsum("ij,ij->i", a, b) * n[:, 2]
           + np.einsum("ij,ij->i", b, c) * n[:, 0] + np.einsum("ij,ij->i", c, a) * n[:, 1])
    return float(np.sum(np.arctan2(det, den)) / (2 * np.pi))


def _inside(solid, T: np.ndarray, point: np.ndarray) -> bool:
    """Whether the world point lies inside the mesh ``solid`` placed at T."""
    local = T[:3, :3].T @ (point - T[:3, 3])
    return winding_number(solid.shape.vertices, solid.shape.faces, local) > 0.5


def _distance(a, Ta, b, Tb) -> tuple[float, np.ndarray, np.ndarray]:
    """(signed distance, closest point on a, on b), world frame. A mesh against a half-space is
    measured on its hull (the same solid's lowest point: a half-space is convex)."""
    coal = _coal()
    request = coal.DistanceRequest(True)
    request.gjk_tolerance = 1e-9

    def query(ga, gb):
        result = coal.DistanceResult()
        d = coal.distance(ga, _transform(Ta), gb, _transform(Tb), request, result)
        return d, np.array(result.getNearestPoint1()), np.array(result.getNearestPoint2())

    convex = lambda s: s.hull if s.hull is not None else s.geometry  # noqa: E731
    if isinstance(a.shape, HalfSpace) or isinstance(b.shape, HalfSpace):
        return query(convex(a), convex(b))
    found = query(a.geometry, b.geometry)
    if a.hull is None and b.hull is None:
        return found
    hulls = query(convex(a), convex(b))
    if hulls[0] > 0:  # apart: the BVH's distance is the exact one
        return found
    if found[0] <= 0:  # the surfaces touch or cross
        return min(found, hulls, key=lambda f: f[0])
    # The surfaces are apart but the hulls overlap: one solid inside a mesh, or in a concavity of it.
    if (a.hull is not None and _inside(a, Ta, found[2])) or (b.hull is not None and _inside(b, Tb, found[1])):
        return hulls
    return found


@dataclass(frozen=True)
class Distance:
    """Signed distance [m] between solids ``a`` and ``b`` (names: a geometry object's ``name``, or an
    obstacle's), their closest points ``point_a``, ``point_b`` (3,) in the world [m]."""

    distance: float
    a: str
    b: str
    point_a: np.ndarray
    point_b: np.ndarray


def _obstacle_items(obstacles) -> list[tuple[str, Shape]]:
    items = obstacles.items() if isinstance(obstacles, dict) else ((f"obstacle {i}", s) for i, s in enumerate(obstacles))
    out = []
    for name, shape in items:
        if not isinstance(shape, Shape):
            raise TypeError(f"obstacle {name!r}: expected a pyoptc.geometry shape, got {type(shape).__name__}")
        out.append((str(name), shape))
    return out


def adjacent_or_same_body(model, link_a: str, link_b: str) -> bool:
    """Whether two links move together (one body after merging fixed joints) or are joined by a joint."""
    a, b = model.frame_body(link_a), model.frame_body(link_b)
    parents = model.body_parents
    parent = lambda i: parents[i] if i >= 0 else -2  # noqa: E731  (the world's parent: none)
    return a == b or parent(a) == b or parent(b) == a


class CollisionChecker:
    """Distances of ``model``'s collision ``geometry`` (a RobotGeometry) at configurations q.

    obstacles: shapes placed in the world (a list, named "obstacle i", or a dict name -> shape).
    self_collision: also the link pairs (not adjacent, not on one body, not disabled).
    disable: pairs of link names never checked against each other; srdf: an SRDF whose
    ``disable_collisions`` are added to them.
    """

    def __init__(self, model, geometry: RobotGeometry, obstacles=(), *, self_collision: bool = True,
                 disable=(), srdf=None):
        geometry.check_model(model)
        self.model = model
        self.links = [(g, _Solid(g.shape)) for g in geometry.collision]
        self.obstacles = [(name, _Solid(shape)) for name, shape in _obstacle_items(obstacles)]
        disabled = {frozenset(p) for p in disable}
        if srdf is not None:
            disabled |= {frozenset(p) for p in srdf_disabled_pairs(srdf)}
        for pair in disabled:
            for link in pair:
                if not model.has_frame(link):
                    raise ValueError(f"disable: {link!r} is not a link of the model")
        self.disabled = disabled
        self.geometry, self.self_collision = geometry, bool(self_collision)
        self.pairs = []
        if self_collision:
            for i, (gi, _) in enumerate(self.links):
                for j in range(i + 1, len(self.links)):
                    gj = self.links[j][0]
                    if frozenset((gi.link, gj.link)) in disabled or adjacent_or_same_body(model, gi.link, gj.link):
                        continue
                    self.pairs.append((i, j))

    def __getstate__(self) -> dict:  # coal's objects are rebuilt from the shapes
        return {"model": self.model, "geometry": self.geometry, "obstacles": {n: s.shape for n, s in self.obstacles},
                "self_collision": self.self_collision, "disable": [tuple(p) for p in self.disabled]}

    def __setstate__(self, state: dict) -> None:
        self.__init__(state["model"], state["geometry"], state["obstacles"], self_collision=state["self_collision"],
                      disable=state["disable"])

    def placements(self, q) -> list[np.ndarray]:
        """(4, 4) world pose of each collision object at q (nq,)."""
        q = np.asarray(q, dtype=float)
        frames = {}
        out = []
        for g, solid in self.links:
            if g.link not in frames:
                frames[g.link] = frame_pose(self.model, q, g.link)
            out.append(frames[g.link] @ solid.pose)
        return out

    def _checked(self, q, obstacles: bool, self_collision: bool) -> list[tuple]:
        """[((name, solid, pose), (name, solid, pose))] of every checked pair at q: links against obstacles,
        then link pairs."""
        poses = self.placements(q)
        links = [(g.name, solid, T) for (g, solid), T in zip(self.links, poses)]
        out = [(link, (name, o, o.pose)) for link in links for name, o in self.obstacles] if obstacles else []
        return out + ([(links[i], links[j]) for i, j in self.pairs] if self_collision else [])

    @staticmethod
    def _measured(pair) -> Distance:
        (a, sa, Ta), (b, sb, Tb) = pair
        d, pa, pb = _distance(sa, Ta, sb, Tb)
        return Distance(float(d), a, b, pa, pb)

    def distances(self, q, *, obstacles: bool = True, self_collision: bool = True) -> list[Distance]:
        """Every checked pair's signed distance at q: links against obstacles, then link pairs."""
        return [self._measured(pair) for pair in self._checked(q, obstacles, self_collision)]

    def min_distance(self, q, *, obstacles: bool = True, self_collision: bool = True) -> Distance | None:
        """The closest checked pair at q (None when there is no pair; of equal distances the first in the
        order of :meth:`distances`). The same as the smallest of :meth:`distances`, measuring fewer pairs:
        |c_a - c_b| - r_a - r_b, the distance of balls holding the two solids, is a lower bound of theirs,
        so the pairs are measured in the order of that bound until it exceeds the closest distance found
        (by 1e-6 m)."""
        pairs = self._checked(q, obstacles, self_collision)
        bounds = []
        for (_, sa, Ta), (_, sb, Tb) in pairs:
            (ca, ra), (cb, rb) = sa.ball, sb.ball
            bounds.append(np.linalg.norm(Ta[:3, :3] @ ca + Ta[:3, 3] - Tb[:3, :3] @ cb - Tb[:3, 3]) - ra - rb)
        best, best_index = None, -1
        for k in np.argsort(bounds, kind="stable"):
            if best is not None and bounds[k] > best.distance + 1e-6:  # (1 um: beyond coal's tolerance)
                break
            d = self._measured(pairs[k])
            if best is None or (d.distance, k) < (best.distance, best_index):
                best, best_index = d, k
        return best
