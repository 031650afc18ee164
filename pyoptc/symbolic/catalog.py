"""The casadi.Functions of a model, one set per model object (cached): :class:`Functions` (the mirror's
graphs), or for a model with mimic joints :class:`MimicFunctions` (its tree's, composed with the
coordinate map). It chooses and caches; it must not build a graph itself.
"""

from __future__ import annotations

import weakref

from .functions import Functions
from .mimic import MimicFunctions
from .model import SymbolicModel

_cache: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def functions(model) -> Functions:
    """The named casadi.Functions of a pyoptc.Model (cached per model object).

    >>> fns = pyoptc.symbolic.functions(model)
    >>> tau = fns.rnea(q, v, a)              # numbers -> DM; SX / MX -> SX / MX
    >>> T = fns.frame_pose("tool0")(q)       # (4, 4)
    >>> J = fns.frame_jacobian("tool0")(q)   # (6, nv), [linear; angular], world-aligned

    See :class:`Functions` for the list. Functions are SX graphs built on first use; a model with mimic
    joints gets the same interface (:class:`MimicFunctions`).
    """
    if isinstance(model, (Functions, MimicFunctions, SymbolicModel)):
        return model if isinstance(model, (Functions, MimicFunctions)) else Functions(model)
    try:
        fns = _cache.get(model)
    except TypeError:
        fns = None
    if fns is None:
        fns = MimicFunctions(model) if getattr(model, "tree", None) is not None else Functions(model)
        try:
            _cache[model] = fns
        except TypeError:
            pass
    return fns
