"""A robot's geometry from its URDF: every ``<collision>`` and ``<visual>`` element of every link as a
:class:`GeometryObject` (link, shape placed in the link frame, file, scale, color), collected in an
immutable, picklable :class:`RobotGeometry`.

Mesh file names are resolved as Pinocchio does: ``package://PKG/rest`` is ``DIR/PKG/rest`` for the
first ``DIR`` of ``package_dirs``, then of ``$ROS_PACKAGE_PATH`` (and ``$AMENT_PREFIX_PATH``'s
``share``) that has it; ``file://`` and absolute paths are taken as they are; a relative path is
relative to the URDF's folder. A mesh that cannot be found or read gives a warning naming the file
and the link, and is left out (the link keeps its other elements); an element with an unknown or
malformed geometry likewise; a ``package://`` name that leaves its package (``..``) likewise. The URDF
is read by :func:`read_urdf_text` only (pyoptc._files: a bounded regular file; no DTD or entities).
This module reads files and builds data; it must not compute kinematics or distances, nor import
anything of pyoptc above :mod:`.shapes` and :mod:`pyoptc._files`.
"""
from __future__ import annotations

import os
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._files import read_text
from .shapes import Box, Capsule, Cylinder, Mesh, Shape, Sphere, rpy_matrix


def read_urdf_text(source, max_bytes: int | None = None) -> tuple[str, Path | None]:
    """(XML text, folder of the file or None) of ``source``: URDF text (str/bytes holding ``<robot``)
    or the path of a regular file of at most ``max_bytes`` (default 64 MiB, pyoptc._files). ValueError
    otherwise. The one place this package reads a URDF for its geometry."""
    if isinstance(source, (bytes, bytearray)):
        source = bytes(source).decode("utf-8")
    text = os.fspath(source) if not isinstance(source, str) else source
    if isinstance(text, bytes):
        text = text.decode("utf-8")
    if "<robot" in text:
        return text, None
    path = Path(text)
    if not path.is_file():
        raise ValueError(f"URDF {text!r}: not found or not a regular file")
    return read_text(path, "URDF", max_bytes), path.resolve().parent


@dataclass(frozen=True, eq=False)
class GeometryObject:
    """One ``<collision>`` or ``<visual>`` element: ``shape`` placed in the frame of ``link`` (its
    ``shape.pose`` is the element's ``<origin>``), ``file`` (resolved path of a mesh, else None),
    ``scale`` (3,) of a mesh, ``color`` (4,) RGBA of a visual (None when the URDF gives none),
    ``name`` (unique, ``link/collision/0``)."""

    name: str
    link: str
    shape: Shape
    file: str | None = None
    scale: tuple = (1.0, 1.0, 1.0)
    color: tuple | None = None

    @property
    def placement(self) -> np.ndarray:
        """(4, 4) pose of the shape in the link frame."""
        return self.shape.pose


@dataclass(frozen=True, eq=False)
class RobotGeometry:
    """The geometry of one robot: ``collision`` and ``visual`` (tuples of GeometryObject, in the
    URDF's order), ``warnings`` (what was left out, and why), ``links`` (names with geometry)."""

    collision: tuple = ()
    visual: tuple = ()
    warnings: tuple = field(default=())

    @property
    def links(self) -> list[str]:
        """The names of the links with collision or visual geometry, sorted."""
        return sorted({g.link for g in self.collision + self.visual})

    def check_model(self, model) -> None:
        """ValueError unless every link with geometry is a frame of ``model``."""
        missing = [link for link in self.links if not model.has_frame(link)]
        if missing:
            raise ValueError(f"geometry: links {missing} are not frames of the model (another robot's geometry?)")


def _origin(element) -> dict:
    origin = element.find("origin")
    xyz = [0.0] * 3 if origin is None else [float(v) for v in origin.get("xyz", "0 0 0").split()]
    rpy = [0.0] * 3 if origin is None else [float(v) for v in origin.get("rpy", "0 0 0").split()]
    if len(xyz) != 3 or len(rpy) != 3:
        raise ValueError("<origin> needs 3 numbers in xyz and rpy")
    return {"position": xyz, "rotation": rpy_matrix(rpy)}


def resolve_mesh_path(filename: str, urdf_dir: Path | None, package_dirs=()) -> Path | None:
    """The file that a URDF mesh ``filename`` names (see the module's comment), or None if none exists."""
    if filename.startswith("package://"):
        rest = filename[len("package://"):]
        if ".." in Path(rest).parts:
            raise ValueError(f"mesh file {filename!r}: a package:// name may not leave its package (..)")
        roots = [Path(d) for d in package_dirs or ()]
        roots += [Path(d) for d in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if d]
        roots += [Path(d) / "share" for d in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if d]
        for root in roots:
            candidate = root / rest
            if candidate.is_file():
                return candidate
            # ROS_PACKAGE_PATH may name a package's own folder: PKG is its last component
            package, _, inner = rest.partition("/")
            if root.name == package and (root / inner).is_file():
                return root / inner
        return None
    if filename.startswith("file://"):
        filename = filename[len("file://"):]
    path = Path(filename)
    if not path.is_absolute():
        if urdf_dir is None:
            return None
        path = urdf_dir / path
    return path if path.is_file() else None


def _shape(geometry, placement: dict, urdf_dir, package_dirs) -> tuple[Shape, str | None, tuple]:
    if geometry is None or len(geometry) != 1:
        raise ValueError("<geometry> must hold exactly one shape")
    g = geometry[0]
    if g.tag == "box":
        return Box([float(v) for v in g.get("size", "").split()], **placement), None, (1.0, 1.0, 1.0)
    if g.tag == "sphere":
        return Sphere(float(g.get("radius")), **placement), None, (1.0, 1.0, 1.0)
    if g.tag == "cylinder":
        return Cylinder(float(g.get("radius")), float(g.get("length")), **placement), None, (1.0, 1.0, 1.0)
    if g.tag == "capsule":
        return Capsule(float(g.get("radius")), float(g.get("length")), **placement), None, (1.0, 1.0, 1.0)
    if g.tag == "mesh":
        name = g.get("filename") or ""
        scale = [float(v) for v in g.get("scale", "1 1 1").split()]
        if len(scale) == 1:
            scale *= 3
        if len(scale) != 3:
            raise ValueError(f"mesh {name!r}: scale needs 3 numbers, got {len(scale)}")
        path = resolve_mesh_path(name, urdf_dir, package_dirs)
        if path is None:
            raise FileNotFoundError(f"mesh file {name!r} not found (relative names need the URDF's path; "
                                    "package:// names package_dirs=[...] or $ROS_PACKAGE_PATH)")
        return Mesh.from_file(path, scale, **placement), str(path), tuple(scale)
    raise ValueError(f"unknown geometry <{g.tag}>")


def _materials(root) -> dict:
    colors = {}
    for m in root.findall("material"):
        c = m.find("color")
        if m.get("name") and c is not None and c.get("rgba"):
            colors[m.get("name")] = tuple(float(v) for v in c.get("rgba").split())
    return colors


def _color(visual, named: dict):
    m = visual.find("material")
    if m is None:
        return None
    c = m.find("color")
    if c is not None and c.get("rgba"):
        rgba = tuple(float(v) for v in c.get("rgba").split())
    else:
        rgba = named.get(m.get("name"))
    return rgba if rgba is not None and len(rgba) == 4 else None


def load_geometry(urdf, package_dirs=(), *, visual: bool = True) -> RobotGeometry:
    """The collision (and, if ``visual``, visual) geometry of the URDF ``urdf`` (a path or the text;
    relative mesh paths need a path). ``package_dirs``: folders to find ``package://`` names in,
    before $ROS_PACKAGE_PATH. Each element left out gives a UserWarning naming the link and the
    file or the reason, also kept in ``warnings``. ValueError for a file that is not URDF XML.
    (A model loaded by ``Model.from_urdf(path, package_dirs=...)`` has it as ``model.collision_geometry``.)"""
    text, urdf_dir = read_urdf_text(urdf)
    return geometry_from_text(text, urdf_dir, package_dirs, kinds=("collision", "visual") if visual else ("collision",))


def geometry_from_text(text: str, urdf_dir, package_dirs=(), *, kinds=("collision", "visual")) -> RobotGeometry:
    """The elements ``kinds`` ("collision", "visual") of the URDF ``text`` (relative mesh names are
    relative to ``urdf_dir``, a folder or None), as :func:`load_geometry` reads them."""
    if "<!ENTITY" in text or "<!DOCTYPE" in text:
        raise ValueError("URDF: a DTD or entity declaration is not accepted (geometry is read without them)")
    try:  # (urdfdom's parser, tinyxml, takes blank lines before the XML declaration: so does this one)
        root = ET.fromstring(text.lstrip("\ufeff \t\r\n"))
    except ET.ParseError as e:
        raise ValueError(f"URDF: not well-formed XML ({e})") from None
    if root.tag != "robot":
        raise ValueError(f"URDF: the root element is <{root.tag}>, expected <robot>")
    if isinstance(package_dirs, (str, os.PathLike)):
        package_dirs = [package_dirs]
    urdf_dir = None if urdf_dir is None else Path(urdf_dir)
    named = _materials(root)
    found = {"collision": [], "visual": []}
    notes = []
    for link in root.findall("link"):
        link_name = link.get("name")
        for kind in kinds:
            for i, element in enumerate(link.findall(kind)):
                try:
                    shape, file, scale = _shape(element.find("geometry"), _origin(element), urdf_dir, package_dirs)
                except (ValueError, TypeError, FileNotFoundError) as e:
                    notes.append(f"link {link_name!r}: <{kind}> {i} left out: {e}")
                    continue
                color = _color(element, named) if kind == "visual" else None
                found[kind].append(GeometryObject(f"{link_name}/{kind}/{i}", link_name, shape, file, scale, color))
    for note in notes:
        warnings.warn(note, UserWarning, stacklevel=3)
    return RobotGeometry(tuple(found["collision"]), tuple(found["visual"]), tuple(notes))


def srdf_disabled_pairs(srdf) -> list[tuple[str, str]]:
    """The ``<disable_collisions link1= link2=>`` pairs of an SRDF (path or text)."""
    text, _ = read_urdf_text(srdf)
    if "<!ENTITY" in text or "<!DOCTYPE" in text:
        raise ValueError("SRDF: a DTD or entity declaration is not accepted")
    root = ET.fromstring(text.lstrip("\ufeff \t\r\n"))
    return [(e.get("link1"), e.get("link2")) for e in root.iter("disable_collisions")]
