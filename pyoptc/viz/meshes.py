"""The robot's visual geometry and the obstacles as triangles to draw (:class:`Part`): each element's
triangles once, in its own frame, and its world pose at the motion's K times (pyoptc.frame_pose of
its link times the element's placement, so no kinematics is left to the drawing), decimated to a
budget of triangles when drawn (:func:`decimated`: quadric error decimation through
fast-simplification when installed, else vertex clustering on a grid). The GIF
(:mod:`pyoptc.viz.animation`) and the page (:mod:`pyoptc.viz.html_viewer`) draw them from the
Skeleton. This module turns geometry into triangles and poses; it must not read files (the geometry
has read its meshes), simulate or solve.
"""
from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass

import numpy as np

from .._core import frame_pose
from ..geometry.shapes import Box, Capsule, Cylinder, HalfSpace, Mesh, Sphere

#: The colour of a visual without a URDF material, of the obstacles and of a half-space's plane (RGBA).
DEFAULT_COLOR = (0.7, 0.7, 0.7, 1.0)
OBSTACLE_COLOR = (0.85, 0.35, 0.3, 0.55)
PLANE_COLOR = (0.85, 0.35, 0.3, 0.2)
#: Segments around a round primitive's axis.
ROUND_SEGMENTS = 24


@dataclass(frozen=True, eq=False)
class Part:
    """One solid to draw: ``vertices`` (V, 3) [m] and ``faces`` (F, 3) in its own frame, ``color`` RGBA,
    ``poses`` (K, 4, 4) its world pose at the motion's K times, or (1, 4, 4) for a fixed obstacle;
    ``name`` (a visual's ``link/visual/i``, an obstacle's name), ``link`` (None for an obstacle),
    ``bounded`` (False for a half-space's plane, which is sized by the view and not counted in it)."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    color: tuple
    poses: np.ndarray
    link: str | None = None
    bounded: bool = True

    def corners(self) -> np.ndarray:
        """(K, 8, 3) world positions of the corners of the vertices' bounding box at every pose [m]."""
        lo, hi = self.vertices.min(axis=0), self.vertices.max(axis=0)
        box = np.array([[(hi if (i >> k) & 1 else lo)[k] for k in range(3)] for i in range(8)])
        return np.einsum("kij,cj->kci", self.poses[:, :3, :3], box) + self.poses[:, None, :3, 3]


def merged(vertices, faces) -> tuple[np.ndarray, np.ndarray]:
    """The same triangles with coincident vertices merged (an STL repeats each corner per triangle) and
    the degenerate and repeated triangles left out."""
    V, inverse = np.unique(np.asarray(vertices, dtype=float), axis=0, return_inverse=True)
    F = inverse.reshape(-1)[np.asarray(faces, dtype=np.int64)]
    return V, _proper(F)


def _proper(F: np.ndarray) -> np.ndarray:
    """The faces with three distinct corners, each set of corners once (the first one's orientation)."""
    F = F[(F[:, 0] != F[:, 1]) & (F[:, 1] != F[:, 2]) & (F[:, 0] != F[:, 2])]
    _, first = np.unique(np.sort(F, axis=1), axis=0, return_index=True)
    return F[np.sort(first)]


def _lathe(profile, segments: int = ROUND_SEGMENTS) -> tuple[np.ndarray, np.ndarray]:
    """The surface swept by the (r, z) profile (from the axis, r = 0, back to it) turning about z."""
    r, z = np.asarray(profile, dtype=float).T
    angle = 2 * np.pi * np.arange(segments) / segments
    V = np.stack([np.outer(r, np.cos(angle)), np.outer(r, np.sin(angle)), np.repeat(z[:, None], segments, 1)], -1)
    i, j = np.meshgrid(np.arange(len(r) - 1), np.arange(segments), indexing="ij")
    a, b = i * segments + j, i * segments + (j + 1) % segments
    c, d = a + segments, b + segments
    F = np.concatenate([np.stack([a, b, d], -1).reshape(-1, 3), np.stack([a, d, c], -1).reshape(-1, 3)])
    return merged(V.reshape(-1, 3), F)


def _arc(radius: float, z0: float, start: float, stop: float, n: int = 8):
    """n + 1 points (r, z) of the circle of ``radius`` about (0, z0), from polar angle start to stop."""
    phi = np.linspace(start, stop, n + 1)
    r = radius * np.sin(phi)
    return np.stack([np.where(r < 1e-12 * radius, 0.0, r), z0 - radius * np.cos(phi)], -1)  # (the axis: exactly 0)


def triangles(shape) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (V, 3) [m], faces (F, 3)) of a bounded shape in its own frame (its placement not applied)."""
    if isinstance(shape, Mesh):
        return merged(shape.vertices, shape.faces)
    if isinstance(shape, Box):
        corners = np.array([[(i >> k) & 1 for k in range(3)] for i in range(8)], dtype=float) - 0.5
        quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
        F = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))])
        return corners * np.asarray(shape.size), F
    if isinstance(shape, Sphere):
        return _lathe(_arc(shape.radius, 0.0, 0.0, np.pi, 12))
    if isinstance(shape, Cylinder):
        r, h = shape.radius, shape.length / 2
        return _lathe([(0.0, -h), (r, -h), (r, h), (0.0, h)])
    if isinstance(shape, Capsule):
        r, h = shape.radius, shape.length / 2
        return _lathe(np.concatenate([_arc(r, -h, 0.0, np.pi / 2), _arc(r, h, np.pi / 2, np.pi)]))
    raise ValueError(f"cannot draw a {type(shape).__name__} as triangles")


def plane(shape: HalfSpace, centre, half: float) -> tuple[np.ndarray, np.ndarray]:
    """A half-space's boundary as a square of side 4 * half [m] about the point of the plane nearest to
    ``centre`` (the view's centre, in the shape's frame): two triangles."""
    n = np.asarray(shape.normal)
    p = np.asarray(centre, dtype=float) - (n @ np.asarray(centre, dtype=float) - shape.offset) * n
    u = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    w = np.cross(n, u)
    s = 2.0 * half
    V = np.array([p - s * u - s * w, p + s * u - s * w, p + s * u + s * w, p - s * u + s * w])
    return V, np.array([[0, 1, 2], [0, 2, 3]])


def _placed(pose, placement) -> np.ndarray:
    return np.asarray(pose, dtype=float) @ np.asarray(placement, dtype=float)


def robot_parts(model, geometry, q) -> list[Part]:
    """The visual elements of ``geometry`` (a pyoptc.geometry RobotGeometry; its collision elements when it
    has no visual ones) at the configurations q (K, nq) of ``model``. A link that is not a frame of the
    model is left out with a warning naming it."""
    if not (hasattr(geometry, "visual") and hasattr(geometry, "collision")):
        raise TypeError(f"geometry: expected a pyoptc.geometry RobotGeometry (load_geometry(urdf, package_dirs=...)), "
                        f"got {type(geometry).__name__}")
    q = np.atleast_2d(np.asarray(q, dtype=float))
    objects = geometry.visual or geometry.collision
    missing = sorted({g.link for g in objects if not model.has_frame(g.link)})
    if missing:
        warnings.warn(f"viewer: the geometry's links {missing} are not frames of the model; they are not drawn",
                      UserWarning, stacklevel=3)
    poses, meshes = {}, {}
    parts = []
    for g in objects:
        if g.link in missing:
            continue
        if g.link not in poses:
            poses[g.link] = frame_pose(model, q, g.link).reshape(len(q), 4, 4)
        key = (g.file, tuple(g.scale)) if g.file is not None else id(g)
        if key not in meshes:  # a file used twice is drawn from one copy
            meshes[key] = triangles(g.shape)
        V, F = meshes[key]
        parts.append(Part(g.name, V, F, tuple(g.color) if g.color is not None else DEFAULT_COLOR,
                          _placed(poses[g.link], g.placement), g.link))
    return parts


def obstacle_items(obstacles) -> list:
    """(name, shape) of ``obstacles``: a list of pyoptc.geometry shapes or of (name, shape) pairs, or a dict
    name -> shape (TypeError naming anything else)."""
    from ..geometry.distance import _obstacle_items

    if isinstance(obstacles, (list, tuple)) and all(isinstance(o, tuple) and len(o) == 2 for o in obstacles):
        return [item for name, shape in obstacles for item in _obstacle_items({name: shape})]  # (names may repeat)
    return _obstacle_items(obstacles or ())


def obstacle_parts(obstacles, centre=None, half: float | None = None) -> list[Part]:
    """The obstacles ((name, shape) pairs placed in the world) as fixed parts; a HalfSpace as :func:`plane`
    about the view (``centre`` (3,) [m], ``half``-width [m]: needed then)."""
    parts = []
    for name, shape in obstacles:
        if isinstance(shape, HalfSpace):
            if centre is None or half is None:
                raise ValueError(f"obstacle {name!r}: a half-space is drawn about the view: give centre and half")
            inverse = np.linalg.inv(shape.pose)
            V, F = plane(shape, inverse[:3, :3] @ centre + inverse[:3, 3], half)
        else:
            V, F = triangles(shape)
        flat = isinstance(shape, HalfSpace)
        parts.append(Part(name, V, F, PLANE_COLOR if flat else OBSTACLE_COLOR, shape.pose[None], bounded=not flat))
    return parts


def obstacles_of(sol) -> list:
    """(name, shape) of the obstacles a Solution's plan avoids (its ``avoid`` constraints), in order."""
    from ..ocp.collision import collision_constraints

    found = []
    for c in collision_constraints(sol.path_constraints):
        for name, solid in getattr(c.checker, "obstacles", ()):
            found.append((name, solid.shape))
    return found


def geometry_of(sol):
    """The robot geometry of a Solution: its model's ``visual_geometry`` when it has elements, else the
    geometry its ``avoid`` constraints were given (None when neither has any)."""
    from ..ocp.collision import collision_constraints

    candidates = [getattr(sol.full_model, "visual_geometry", None)]
    candidates += [getattr(c.checker, "geometry", None) for c in collision_constraints(sol.path_constraints)]
    return next((g for g in candidates if g is not None and (g.visual or g.collision)), None)


def allot(counts, budget: int, least: int = 12) -> list[int]:
    """Triangles for parts of ``counts`` triangles within ``budget`` in all: the small parts keep theirs,
    the rest share what is left equally (each keeps at least ``least``)."""
    counts = [int(c) for c in counts]
    out = [0] * len(counts)
    remaining, left = int(budget), len(counts)
    for i in sorted(range(len(counts)), key=lambda i: counts[i]):
        out[i] = min(counts[i], max(least, remaining // left))
        remaining, left = remaining - out[i], left - 1
    return out


def decimate(vertices, faces, target: int) -> tuple[np.ndarray, np.ndarray]:
    """At most ``target`` triangles (F, 3) of about the same surface: quadric error decimation
    (fast-simplification, Garland & Heckbert 1997) when installed, else :func:`cluster`."""
    V, F = np.asarray(vertices, dtype=float), np.asarray(faces, dtype=np.int64)
    if len(F) <= target:
        return V, F
    try:
        import fast_simplification
    except ImportError:
        return cluster(V, F, target)
    Vd, Fd = fast_simplification.simplify(V.astype(np.float32), F.astype(np.int32), target_count=target)
    Vd, Fd = merged(Vd, Fd)
    return (Vd, Fd) if 0 < len(Fd) <= target else cluster(V, F, target)


def cluster(V, F, target: int) -> tuple[np.ndarray, np.ndarray]:
    """Vertex clustering (Rossignac & Borrel 1993): the vertices in each cell of a cubic grid merged into
    their mean; the finest grid (halving search on its cells per side) that leaves at most ``target``
    triangles."""
    lo, size = V.min(axis=0), float(np.ptp(V, axis=0).max()) or 1.0

    def at(n: int):
        cells = np.minimum(np.floor((V - lo) / size * n), n - 1).astype(np.int64)
        _, which = np.unique(cells, axis=0, return_inverse=True)
        which = which.reshape(-1)
        count = np.bincount(which)
        mean = np.stack([np.bincount(which, V[:, k]) for k in range(3)], -1) / count[:, None]
        return mean, _proper(which[F])

    low, high = 1, 1 << 12
    best = at(low)
    while high - low > 1:
        middle = (low + high) // 2
        trial = at(middle)
        if len(trial[1]) <= target:
            low, best = middle, trial
        else:
            high = middle
    return best


def decimated(parts, budget: int) -> list[Part]:
    """The parts with at most ``budget`` triangles in all (:func:`allot`, :func:`decimate`); parts sharing
    their triangles (one mesh drawn twice) still share them."""
    shared = {}
    for p in parts:
        shared.setdefault(id(p.vertices), (p.vertices, p.faces))
    keys = list(shared)
    counts = [len(shared[k][1]) for k in keys]
    done = {k: decimate(*shared[k], n) for k, n in zip(keys, allot(counts, budget))}
    return [dataclasses.replace(p, vertices=done[id(p.vertices)][0], faces=done[id(p.vertices)][1]) for p in parts]
