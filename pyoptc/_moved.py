"""The module paths pyoptc had before it was laid out by concept, kept importable with a warning;
it maps names and must not import any pyoptc module before an old path is used.

``from pyoptc.batch import solve_many`` (and every old path in :data:`MOVED`) still works: the old
name is a stand-in module in ``sys.modules`` that imports the new home on first use and hands out
its attributes, each access with a DeprecationWarning naming the new path (:data:`RENAMED` holds the
names that changed as well, e.g. ``pyoptc.study.urdf_with_payload`` is
``pyoptc.model.urdf_text.with_payload``). Code that pickled an object under an old path loads it
the same way. It holds no behaviour of its own, and nothing but the package ``__init__`` imports
it. New code imports from the new paths.
"""
from __future__ import annotations

import importlib
import sys
import types
import warnings

#: old module path -> the module that holds its code now
MOVED = {
    "pyoptc.batch": "pyoptc.studies",
    "pyoptc.study": "pyoptc.studies.study",
    "pyoptc.simulation": "pyoptc.sim.simulation",
    "pyoptc.crosscheck": "pyoptc.analysis.consistency",
    "pyoptc.animation": "pyoptc.viz.animation",
    "pyoptc.html_viewer": "pyoptc.viz.html_viewer",
    "pyoptc.progress": "pyoptc.viz.progress",
    "pyoptc.cpu": "pyoptc._cpu",
    "pyoptc.dh": "pyoptc.model.dh",
    "pyoptc.sampling": "pyoptc.model.configurations",
    "pyoptc.ocp.reduction": "pyoptc.model.locking",
}

#: (old module path, old name) -> "new.module:new_name", for names that changed as well as moved
RENAMED = {
    ("pyoptc.study", "urdf_with_payload"): "pyoptc.model.urdf_text:with_payload",
    ("pyoptc.ocp.reduction", "reduce_model"): "pyoptc.model.locking:lock_joints",
    ("pyoptc.ocp.reduction", "reduced_model"): "pyoptc.model.locking:lock_joints",
    ("pyoptc.ocp.reduction", "_com_inertia"): "pyoptc.model.rebuild:_com_inertia",
    ("pyoptc.ocp.reduction", "_pose"): "pyoptc.model.rebuild:_pose",
}


class MovedModule(types.ModuleType):
    """Stands in for the old path ``name``; every attribute comes from the module ``target``."""

    def __init__(self, name: str, target: str):
        super().__init__(name, f"Moved to {target}.")
        self.__target = target

    def __getattr__(self, attribute: str):
        if attribute.startswith("__") and attribute.endswith("__"):
            raise AttributeError(attribute)  # (no dunders: copy, pickle and inspect see a plain module)
        module, name = self.__target, attribute
        if (self.__name__, attribute) in RENAMED:
            module, name = RENAMED[self.__name__, attribute].split(":")
        value = getattr(importlib.import_module(module), name)  # (AttributeError: no such name, no warning)
        warnings.warn(f"{self.__name__}.{attribute} is now {module}.{name}", DeprecationWarning, stacklevel=2)
        return value

    def __dir__(self):
        return dir(importlib.import_module(self.__target))


def install() -> None:
    """Put a stand-in for every old path into ``sys.modules`` (where nothing is there yet)."""
    for old, new in MOVED.items():
        sys.modules.setdefault(old, MovedModule(old, new))


def moved(name: str):
    """The stand-in for ``pyoptc.<name>`` (for the package's ``__getattr__``), or None."""
    return sys.modules.get(f"pyoptc.{name}") if f"pyoptc.{name}" in MOVED else None
