"""Geometry on the model: ``Model.from_urdf(path_or_xml, ..., package_dirs=[...])`` keeps what
re-derives the robot's collision and visual geometry, a :class:`GeometrySource` (the URDF text, the
file's folder for relative mesh names, the package folders), and ``model.collision_geometry`` /
``model.visual_geometry`` read it on first use (:func:`pyoptc.geometry.urdf.geometry_from_text`:
meshes resolved as Pinocchio does; each RobotGeometry is cached per source).

The C++ Model is immutable and knows nothing of geometry: the source is attached to the Python
object (a weak mapping: it lives as long as the model), travels with pickling and ``to_state()`` (an
optional entry ``"geometry": {"urdf": text, "folder": path or null, "package_dirs": [paths]}``,
which ``from_state`` reads back), and is carried over to the models made from this one by
``copy_with``, ``with_mimic``, ``lock_joints`` and ``scale_masses``, which keep every link as a frame
under its name, so a geometry object placed in its link's frame stays where it was (a link merged
into its parent body moves with that body's frame). A model made otherwise (ModelBuilder, DH, MJCF,
a state without the entry) has no geometry: both properties are None.

A state read from a file is data: its geometry entry must be these strings (a URDF text, no DTD),
and on first use pyoptc reads only the mesh files that URDF names (``package://`` names may not
leave their package with ``..``), each as a bounded regular file parsed by trimesh; one that cannot
be read is a warning naming the link. So a received state reads what loading its URDF with
Pinocchio would read, and nothing else. This module attaches and carries sources; it must not parse
URDF or mesh files itself, nor compute kinematics.
"""
from __future__ import annotations

import functools
import os
import weakref
from dataclasses import dataclass

from .._core import Model

__all__ = ["GeometrySource", "collision_geometry", "geometry_source", "visual_geometry"]

#: The C++ methods that the functions below wrap (taken once, before pyoptc/__init__.py attaches these).
_CORE = {name: getattr(Model, name) for name in ("from_urdf", "copy_with", "with_mimic", "to_state", "from_state",
                                                  "__getstate__", "__setstate__")}
_SOURCES: "weakref.WeakKeyDictionary[Model, GeometrySource]" = weakref.WeakKeyDictionary()
_KEYS = ("urdf", "folder", "package_dirs")


@dataclass(frozen=True)
class GeometrySource:
    """What re-derives a model's geometry: ``urdf`` (the URDF text), ``folder`` (the URDF file's
    folder, relative mesh names are relative to it; None for text), ``package_dirs`` (folders of
    ``package://`` names, searched before $ROS_PACKAGE_PATH)."""

    urdf: str
    folder: str | None = None
    package_dirs: tuple = ()

    def to_data(self) -> dict:
        """The state's ``geometry`` entry: {"urdf", "folder", "package_dirs"} (plain strings)."""
        return {"urdf": self.urdf, "folder": self.folder, "package_dirs": list(self.package_dirs)}

    @classmethod
    def from_data(cls, d) -> "GeometrySource":
        """The source of a state's ``geometry`` entry; ValueError naming what is wrong (it may come from a file)."""
        if not isinstance(d, dict) or set(d) - set(_KEYS) or "urdf" not in d:
            raise ValueError(f"model state: geometry must be a dict with urdf (the URDF text), folder and "
                             f"package_dirs, got {str(d)[:120]!r}")
        urdf, folder, dirs = d["urdf"], d.get("folder"), d.get("package_dirs") or []
        if not isinstance(urdf, str) or "<robot" not in urdf:
            raise ValueError("model state: geometry urdf must be URDF text (a <robot> element)")
        if folder is not None and not isinstance(folder, str):
            raise ValueError(f"model state: geometry folder must be a path (a string) or null, got {folder!r:.80}")
        if not isinstance(dirs, list) or not all(isinstance(p, str) for p in dirs):
            raise ValueError(f"model state: geometry package_dirs must be a list of paths, got {dirs!r:.80}")
        return cls(urdf, folder, tuple(dirs))


def geometry_source(model: Model) -> GeometrySource | None:
    """The GeometrySource attached to ``model`` (None: it was not loaded from a URDF)."""
    return _SOURCES.get(model)


def attach(model: Model, source: GeometrySource | None) -> Model:
    """``model``, with ``source`` as its geometry's (nothing when None)."""
    if source is not None:
        _SOURCES[model] = source
    return model


def carry(original: Model, derived: Model) -> Model:
    """``derived`` (made from ``original``, with the same links as frames), with ``original``'s geometry."""
    return attach(derived, _SOURCES.get(original))


@functools.lru_cache(maxsize=32)
def _geometry(source: GeometrySource, kind: str):
    from ..geometry.urdf import geometry_from_text

    return geometry_from_text(source.urdf, source.folder, source.package_dirs, kinds=(kind,))


def _geometry_of(model: Model, kind: str):
    source = _SOURCES.get(model)
    if source is None:
        return None
    geometry = _geometry(source, kind)
    geometry.check_model(model)  # (a state's URDF of another robot: refused by name)
    return geometry


def collision_geometry(model: Model):
    """The robot's ``<collision>`` elements (a pyoptc.geometry.RobotGeometry whose ``collision`` holds
    them), read from its URDF on first use; None for a model not loaded from a URDF."""
    return _geometry_of(model, "collision")


def visual_geometry(model: Model):
    """The robot's ``<visual>`` elements (a pyoptc.geometry.RobotGeometry whose ``visual`` holds them,
    with their colours), read from its URDF on first use; None for a model not loaded from a URDF."""
    return _geometry_of(model, "visual")


def from_urdf(path_or_xml, floating_base: bool = False, gravity=None, joint_friction: bool = False,
              repair_inertia: bool = False, passive_joints=(), mimic: bool = False, *,
              max_bytes: int = 64 * 2**20, package_dirs=()) -> Model:
    model = _CORE["from_urdf"](path_or_xml, floating_base, gravity, joint_friction, repair_inertia,
                               passive_joints, mimic, max_bytes=max_bytes)
    from ..geometry.urdf import read_urdf_text  # (the text the C++ loader has just read and checked)

    text, folder = read_urdf_text(path_or_xml, max_bytes=max_bytes)
    if isinstance(package_dirs, (str, os.PathLike)):
        package_dirs = [package_dirs]
    dirs = tuple(os.path.abspath(os.fspath(d)) for d in package_dirs)
    return attach(model, GeometrySource(text, None if folder is None else str(folder), dirs))


from_urdf.__doc__ = _CORE["from_urdf"].__doc__.split("\n", 1)[-1].replace(
    "Geometry is not read:", """package_dirs: folders in which package://PKG/... mesh names are found (before
  $ROS_PACKAGE_PATH and $AMENT_PREFIX_PATH's share/), as Pinocchio's buildGeomFromUrdf; the geometry is
  read on first use of model.collision_geometry / model.visual_geometry (pyoptc.model.geometry_source).
The dynamics do not read geometry:""")


def copy_with(self: Model, *args, **kwargs) -> Model:
    return carry(self, _CORE["copy_with"](self, *args, **kwargs))


def with_mimic(self: Model, *args, **kwargs) -> Model:
    return carry(self, _CORE["with_mimic"](self, *args, **kwargs))


def to_state(self: Model) -> dict:
    state = _CORE["to_state"](self)
    source = _SOURCES.get(self)
    if source is not None:
        state["geometry"] = source.to_data()
    return state


def from_state(state) -> Model:
    if isinstance(state, dict) and "geometry" in state:
        state = dict(state)
        source = GeometrySource.from_data(state.pop("geometry"))
        return attach(_CORE["from_state"](state), source)
    return _CORE["from_state"](state)


def _getstate(self: Model) -> dict:
    return to_state(self)


def _setstate(self: Model, state: dict) -> None:
    source = None
    if isinstance(state, dict) and "geometry" in state:
        state = dict(state)
        source = GeometrySource.from_data(state.pop("geometry"))
    _CORE["__setstate__"](self, state)
    attach(self, source)


for _f, _name in ((copy_with, "copy_with"), (with_mimic, "with_mimic"), (to_state, "to_state"),
                  (from_state, "from_state")):
    _f.__doc__ = _CORE[_name].__doc__.split("\n", 1)[-1].strip() + \
        "\n\nThe model's geometry source (Model.from_urdf) is kept (pyoptc.model.geometry_source)."


def install() -> None:
    """Attach these to pyoptc.Model (called once by pyoptc/__init__.py)."""
    Model.from_urdf = staticmethod(from_urdf)
    Model.from_state = staticmethod(from_state)
    Model.copy_with, Model.with_mimic, Model.to_state = copy_with, with_mimic, to_state
    Model.__getstate__, Model.__setstate__ = _getstate, _setstate
    Model.collision_geometry = property(collision_geometry)
    Model.visual_geometry = property(visual_geometry)
