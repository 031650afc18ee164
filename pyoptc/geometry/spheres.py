"""Conservative sphere covers of a robot's links, for smooth collision constraints in plans (the
spheres of cuRobo and of TrajOpt's swept volumes): :func:`fit_spheres` gives each link with
collision geometry a few spheres (centres in the link frame, radii) such that every vertex, edge
midpoint and face centroid of its meshes (and of its primitives, the exact sphere kept as it is)
lies inside one of them.

The fit: the link's points in the frame of their principal axes are cut into k slabs of equal
length along the longest axis (k ~ length / width, at most ``max_per_link``); each slab's sphere is
centred at the middle of the slab's bounding box, with the radius reaching its farthest point.
Fits are cached per geometry object. This module fits spheres to points; it must not build CasADi
expressions nor compute distances.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .shapes import Box, Capsule, Cylinder, Mesh, Shape, Sphere
from .urdf import RobotGeometry


@dataclass(frozen=True, eq=False)
class LinkSpheres:
    """Spheres covering one link: ``centers`` (k, 3) [m] in the link frame, ``radii`` (k,) [m]."""

    link: str
    centers: np.ndarray
    radii: np.ndarray


def surface_points(shape: Shape) -> np.ndarray:
    """(n, 3) points of ``shape``'s surface in its owner's frame: a mesh's vertices, edge midpoints and
    face centroids; a primitive's through the same for a fine tessellation circumscribing it."""
    import trimesh

    if isinstance(shape, Mesh):
        V, F = shape.vertices, shape.faces
    else:
        if isinstance(shape, Box):
            m = trimesh.creation.box(shape.size)
        elif isinstance(shape, Cylinder):
            m = _circumscribed(trimesh.creation.cylinder(shape.radius, shape.length, sections=32), 32)
        elif isinstance(shape, Capsule):
            m = _circumscribed(trimesh.creation.capsule(shape.length, shape.radius, count=[32, 32]), 32)
        elif isinstance(shape, Sphere):
            m = trimesh.creation.icosphere(2, shape.radius)
        else:
            raise ValueError(f"no sphere cover for a {type(shape).__name__}")
        V, F = np.asarray(m.vertices), np.asarray(m.faces)
    tri = V[F]
    points = np.vstack([V, tri.mean(1), (tri[:, 0] + tri[:, 1]) / 2, (tri[:, 1] + tri[:, 2]) / 2,
                        (tri[:, 2] + tri[:, 0]) / 2])
    return points @ np.asarray(shape.rotation).T + np.asarray(shape.position)


def _circumscribed(mesh, sections: int):
    """The tessellation scaled radially so its polygons enclose the circles (1 / cos(pi / sections))."""
    V = np.array(mesh.vertices)
    V[:, :2] /= np.cos(np.pi / sections)
    mesh.vertices = V
    return mesh


def cover(points: np.ndarray, max_spheres: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """(centers (k, 3), radii (k,)): k <= max_spheres spheres holding every point (see the module's comment)."""
    points = np.asarray(points, dtype=float)
    mean = points.mean(0)
    _, _, axes = np.linalg.svd(points - mean, full_matrices=False)
    local = (points - mean) @ axes.T  # principal coordinates, longest first
    lo, hi = local.min(0), local.max(0)
    extent = hi - lo
    width = max(extent[1], 1e-9)
    k = int(np.clip(round(extent[0] / width), 1, max_spheres))
    edges = np.linspace(lo[0], hi[0], k + 1)
    slab = np.clip(np.searchsorted(edges, local[:, 0], side="right") - 1, 0, k - 1)
    centers, radii = [], []
    for s in range(k):
        members = slab == s
        if not members.any():
            continue
        c = mean + (local[members].min(0) + local[members].max(0)) / 2 @ axes
        centers.append(c)  # the radius in the original coordinates, a hair larger for round-off
        radii.append(np.linalg.norm(points[members] - c, axis=1).max() * (1 + 1e-12) + 1e-12)
    return np.array(centers), np.array(radii)


_CACHE: dict = {}


def fit_spheres(geometry: RobotGeometry, max_per_link: int = 4) -> list[LinkSpheres]:
    """Spheres covering each link's collision geometry (one LinkSpheres per link, in the order of the
    links' first element); each element is covered by up to ``max_per_link`` spheres; an exact
    sphere element is kept as it is. Cached per geometry object."""
    by_link: dict[str, tuple[list, list]] = {}
    for g in geometry.collision:
        key = (id(g), max_per_link)
        if key not in _CACHE:
            if isinstance(g.shape, Sphere):
                _CACHE[key] = (g, np.array([g.shape.position]), np.array([g.shape.radius]))
            else:
                _CACHE[key] = (g, *cover(surface_points(g.shape), max_per_link))
        _, c, r = _CACHE[key]
        centers, radii = by_link.setdefault(g.link, ([], []))
        centers.extend(c)
        radii.extend(r)
    return [LinkSpheres(link, np.array(c), np.array(r)) for link, (c, r) in by_link.items()]
