"""The module paths pyoptc had before it was laid out by concept, kept importable with a warning.

``from pyoptc.batch import solve_many`` (and every old path in :data:`MOVED`) still works: the old
name is a stand-in module in ``sys.modules`` that imports the new home on first use and hands out
its attributes, each access with a DeprecationWarning naming the new path. Code that pickled an
object under an old path loads it the same way. This module only maps names: it imports no pyoptc
module until an old path is used, holds no behaviour of its own, and nothing but the package
``__init__`` imports it. New code imports from the new paths.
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
    "pyoptc.models": "pyoptc.model.shipped",
    "pyoptc.models.human_arm": "pyoptc.model.shipped.human_arm",
    "pyoptc.ocp.reduction": "pyoptc.model.locking",
}


class MovedModule(types.ModuleType):
    """Stands in for the old path ``name``; every attribute comes from the module ``target``."""

    def __init__(self, name: str, target: str):
        super().__init__(name, f"Moved to {target}.")
        self.__target = target

    def __getattr__(self, attribute: str):
        if attribute.startswith("__") and attribute.endswith("__"):
            raise AttributeError(attribute)  # (no dunders: copy, pickle and inspect see a plain module)
        warnings.warn(f"{self.__name__} moved to {self.__target}: import {attribute} from there",
                      DeprecationWarning, stacklevel=2)
        return getattr(importlib.import_module(self.__target), attribute)

    def __dir__(self):
        return dir(importlib.import_module(self.__target))


def install() -> None:
    """Put a stand-in for every old path into ``sys.modules`` (where nothing is there yet)."""
    for old, new in MOVED.items():
        sys.modules.setdefault(old, MovedModule(old, new))


def moved(name: str):
    """The stand-in for ``pyoptc.<name>`` (for the package's ``__getattr__``), or None."""
    return sys.modules.get(f"pyoptc.{name}") if f"pyoptc.{name}" in MOVED else None
