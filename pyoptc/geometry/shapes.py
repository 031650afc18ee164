"""Shapes: the solids that links and obstacles are made of, as immutable data in SI units.

``Sphere(radius)``, ``Box(size)`` (full side lengths, as URDF), ``Capsule(radius, length)`` and
``Cylinder(radius, length)`` (along their z axis, ``length`` of the straight part, as URDF),
``HalfSpace(normal, offset)`` (the solid ``{x : normal . x <= offset}``) and ``Mesh`` (triangles,
from a file through trimesh or given as arrays), each placed by ``position=`` (3,) [m] and
``rotation=`` (3, 3) in the frame it belongs to: the world for an obstacle, the link for a robot's
geometry. Each has ``pose`` (4, 4), ``to_dict()`` and :func:`shape_from_dict` (obstacles are data in
problem files: a mesh is written by its file, never its triangles). Values are checked on
construction (ValueError naming the field). This module describes solids; it must not compute
distances (:mod:`pyoptc.geometry.distance` does) nor import anything of pyoptc but the mesh reader
(:mod:`pyoptc.geometry.mesh_files`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .mesh_files import MAX_MESH_BYTES, read_mesh  # noqa: F401 (MAX_MESH_BYTES: where it was documented)


def _vector(x, n: int, what: str) -> tuple:
    a = np.asarray(x, dtype=float)
    if a.shape != (n,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{what}: expected {n} finite numbers, got {x!r}")
    return tuple(float(v) for v in a)


def _rotation(R, what: str) -> tuple:
    if R is None:
        return ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    a = np.asarray(R, dtype=float)
    if a.shape != (3, 3) or not np.all(np.isfinite(a)):
        raise ValueError(f"{what}: expected a 3x3 rotation matrix, got shape {a.shape}")
    if np.abs(a @ a.T - np.eye(3)).max() > 1e-6 or np.linalg.det(a) < 0:
        raise ValueError(f"{what}: not a rotation matrix (R R^T != I or det R < 0)")
    return tuple(tuple(float(v) for v in row) for row in a)


def _positive(x, what: str) -> float:
    v = float(x)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{what}: must be finite and > 0, got {x!r}")
    return v


def rpy_matrix(rpy) -> np.ndarray:
    """URDF's roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


@dataclass(frozen=True)
class Shape:
    """Base of the shapes: a placement (position (3,) [m], rotation (3, 3)) in the owning frame."""

    position: tuple = field(default=(0.0, 0.0, 0.0), kw_only=True)
    rotation: tuple = field(default=None, kw_only=True)

    def __post_init__(self):
        name = type(self).__name__
        object.__setattr__(self, "position", _vector(self.position, 3, f"{name} position"))
        object.__setattr__(self, "rotation", _rotation(self.rotation, f"{name} rotation"))

    @property
    def pose(self) -> np.ndarray:
        """(4, 4) homogeneous placement of the shape in its frame."""
        T = np.eye(4)
        T[:3, :3] = self.rotation
        T[:3, 3] = self.position
        return T

    def placed(self, pose) -> "Shape":
        """The same solid placed at ``pose @ self.pose`` (pose: (4, 4), e.g. link -> world)."""
        T = np.asarray(pose, dtype=float) @ self.pose
        return _replace(self, position=T[:3, 3], rotation=T[:3, :3])

    def to_dict(self) -> dict:
        """The shape as plain data: {"type", its sizes [m], "position" (3,) [m], "rotation" (3, 3)}
        (shape_from_dict reads it back)."""
        d = {"type": type(self).__name__.lower()}
        d.update({k: (list(v) if isinstance(v, tuple) else v) for k, v in self._fields().items()})
        d["position"] = list(self.position)
        d["rotation"] = [list(r) for r in self.rotation]
        return d

    def _fields(self) -> dict:
        return {}


def _replace(shape: Shape, **changes) -> Shape:
    import dataclasses

    return dataclasses.replace(shape, **changes)


@dataclass(frozen=True)
class Sphere(Shape):
    """Ball of ``radius`` [m] centred at ``position``."""

    radius: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "radius", _positive(self.radius, "Sphere radius"))

    def _fields(self):
        return {"radius": self.radius}


@dataclass(frozen=True)
class Box(Shape):
    """Box of full side lengths ``size`` (3,) [m] along its x, y, z, centred at ``position``."""

    size: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        super().__post_init__()
        size = _vector(self.size, 3, "Box size")
        for s in size:
            _positive(s, "Box size")
        object.__setattr__(self, "size", size)

    def _fields(self):
        return {"size": self.size}


@dataclass(frozen=True)
class Capsule(Shape):
    """Segment of ``length`` [m] along z (centred) swept by a ball of ``radius`` [m]."""

    radius: float = 0.0
    length: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "radius", _positive(self.radius, "Capsule radius"))
        length = float(self.length)
        if not (math.isfinite(length) and length >= 0):
            raise ValueError(f"Capsule length: must be finite and >= 0, got {self.length!r}")
        object.__setattr__(self, "length", length)

    def _fields(self):
        return {"radius": self.radius, "length": self.length}


@dataclass(frozen=True)
class Cylinder(Shape):
    """Solid cylinder of ``radius`` and ``length`` [m] along z, centred at ``position``."""

    radius: float = 0.0
    length: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        object.__setattr__(self, "radius", _positive(self.radius, "Cylinder radius"))
        object.__setattr__(self, "length", _positive(self.length, "Cylinder length"))

    def _fields(self):
        return {"radius": self.radius, "length": self.length}


@dataclass(frozen=True)
class HalfSpace(Shape):
    """The solid ``{x : n . x <= offset}`` (n = ``normal`` normalized, in the shape's frame): a floor
    is ``HalfSpace((0, 0, 1), 0.0)``, everything below z = 0."""

    normal: tuple = (0.0, 0.0, 1.0)
    offset: float = 0.0

    def __post_init__(self):
        super().__post_init__()
        n = np.asarray(_vector(self.normal, 3, "HalfSpace normal"))
        if np.linalg.norm(n) < 1e-12:
            raise ValueError("HalfSpace normal: must not be zero")
        object.__setattr__(self, "normal", tuple(float(v) for v in n / np.linalg.norm(n)))
        offset = float(self.offset)
        if not math.isfinite(offset):
            raise ValueError(f"HalfSpace offset: must be finite, got {self.offset!r}")
        object.__setattr__(self, "offset", offset)

    def _fields(self):
        return {"normal": self.normal, "offset": self.offset}


@dataclass(frozen=True, eq=False)
class Mesh(Shape):
    """Triangle mesh: ``vertices`` (n, 3) [m, after ``scale``] and ``faces`` (m, 3) indices, read-only.
    ``Mesh.from_file(path, scale=...)`` reads STL, OBJ, DAE (pycollada) ... through trimesh
    (:func:`pyoptc.geometry.mesh_files.read_mesh`); ``file``
    and ``scale`` say where it came from (``to_dict`` writes those, not the triangles)."""

    vertices: np.ndarray = None
    faces: np.ndarray = None
    file: str | None = None
    scale: tuple = (1.0, 1.0, 1.0)

    def __post_init__(self):
        super().__post_init__()
        V = np.array(self.vertices, dtype=float)
        F = np.array(self.faces, dtype=np.int64)
        if V.ndim != 2 or V.shape[1] != 3 or len(V) == 0 or not np.all(np.isfinite(V)):
            raise ValueError(f"Mesh vertices: expected (n, 3) finite numbers with n > 0, got shape {V.shape}")
        if F.ndim != 2 or F.shape[1] != 3 or len(F) == 0 or F.min() < 0 or F.max() >= len(V):
            raise ValueError(f"Mesh faces: expected (m, 3) indices into the {len(V)} vertices")
        V.setflags(write=False)
        F.setflags(write=False)
        object.__setattr__(self, "vertices", V)
        object.__setattr__(self, "faces", F)
        object.__setattr__(self, "scale", _vector(self.scale, 3, "Mesh scale"))

    @classmethod
    def from_file(cls, path, scale=(1.0, 1.0, 1.0), **placement) -> "Mesh":
        """The triangles of the mesh file ``path`` (every part of a scene, in its frame), times ``scale``.
        ValueError if the file is missing, not a regular file, of another format, too large or holds no
        triangles (:func:`pyoptc.geometry.mesh_files.read_mesh`)."""
        vertices, faces = read_mesh(path)
        s = np.asarray(_vector(scale, 3, "Mesh scale"))
        return cls(vertices=vertices * s, faces=faces, file=str(path), scale=tuple(s), **placement)

    def _fields(self):
        return {"file": self.file, "scale": self.scale}


SHAPES = {c.__name__.lower(): c for c in (Sphere, Box, Capsule, Cylinder, HalfSpace, Mesh)}


def shape_from_dict(d: dict, base_dir=None) -> Shape:
    """The shape that ``to_dict`` wrote (a mesh is read again from its file, relative to ``base_dir``).
    ValueError naming an unknown type or key."""
    if not isinstance(d, dict) or d.get("type") not in SHAPES:
        raise ValueError(f"shape: expected a dict with type one of {sorted(SHAPES)}, got {d!r:.200}")
    d = dict(d)
    cls = SHAPES[d.pop("type")]
    placement = {k: d.pop(k) for k in ("position", "rotation") if k in d}
    if cls is Mesh:
        unknown = set(d) - {"file", "scale"}
        if unknown or not d.get("file"):
            raise ValueError(f"mesh shape: give file (and scale); unknown keys {sorted(unknown)}")
        path = Path(d["file"])
        if base_dir is not None and not path.is_absolute():
            path = Path(base_dir) / path
        return Mesh.from_file(path, d.get("scale", (1.0, 1.0, 1.0)), **placement)
    try:
        return cls(**d, **placement)
    except TypeError as e:
        raise ValueError(f"{cls.__name__}: {e}") from None
