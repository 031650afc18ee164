"""Locking joints: ``lock_joints(model, {joint: position})`` is the model in which those joints are
fixed at those positions (Pinocchio's ``buildReducedModel``), a plain :class:`pyoptc.Model`, so the
C++ core and the CasADi mirror evaluate it directly (true ABA for the forward dynamics of the
remaining joints) and every frame of the original model stays available under its name; and the
way back, :func:`full_configuration`. This module checks the user's locked joints (names, finite
positions within the limits) and leaves the rebuilding to rebuild.py; it must not run a dynamics
algorithm or import the OCP.
"""
from __future__ import annotations

import warnings
from typing import Mapping

import numpy as np

from .._core import Model
from .rebuild import free_joint_mask, joint_sizes, rebuild

__all__ = ["check_locked_joints", "free_joint_mask", "full_configuration", "lock_joints"]


def check_locked_joints(model: Model, locked_joints: Mapping[str, float]) -> dict[str, float]:
    """Validate {joint name: position [rad | m]} (a spherical joint's: its quaternion [qx, qy, qz, qw],
    normalized here); raise ValueError naming the bad entry."""
    names = list(model.joint_names)
    sizes = joint_sizes(model)
    checked = {}
    for name, value in dict(locked_joints).items():
        if name not in names:
            raise ValueError(f"locked joint {name!r} is not a joint of the model; joints: {', '.join(names)}")
        k = names.index(name)
        if sizes[k][0] == 4:  # a spherical joint: at a unit quaternion
            quat = np.asarray(value, dtype=float).ravel()
            if quat.shape != (4,) or not np.all(np.isfinite(quat)) or np.linalg.norm(quat) < 1e-12:
                raise ValueError(f"locked joint {name!r} is spherical: lock it at a quaternion [qx, qy, qz, qw] "
                                 f"(4 finite numbers, not all 0), got {value!r}")
            checked[name] = tuple(quat / np.linalg.norm(quat))
            continue
        value = float(value)
        lo, hi = model.lower_position_limit[model.idx_q[k]], model.upper_position_limit[model.idx_q[k]]
        if not np.isfinite(value):
            raise ValueError(f"locked joint {name!r}: position {value} is not finite")
        if lo < hi and not lo - 1e-12 <= value <= hi + 1e-12:
            raise ValueError(f"locked joint {name!r}: position {value} is outside its limits [{lo}, {hi}]")
        checked[name] = value
    if names and len(checked) == len(names) and not model.floating_base:
        raise ValueError("all joints are locked: nothing is left to move")
    return checked


def lock_joints(model: Model, locked_joints: Mapping[str, float]) -> Model:
    """The model with the joints in ``locked_joints`` ({name: position [rad | m]}) turned into fixed
    joints at those positions (``model`` itself when there are none).

    Joint order, names, limits, damping, friction, armature, actuation and the friction switches of
    the other joints are kept; every frame name of ``model`` is a frame of the result (frame_mass of
    merged links is not kept). ValueError naming a bad entry of ``locked_joints``."""
    locked = check_locked_joints(model, locked_joints)
    return rebuild(model, locked) if locked else model


def reduce_model(model: Model, locked_joints: Mapping[str, float]) -> Model:
    """Deprecated name of :func:`lock_joints` (``pyoptc.ocp.reduce_model``)."""
    warnings.warn("pyoptc.ocp.reduce_model is now pyoptc.lock_joints (pyoptc.model.lock_joints)", DeprecationWarning,
                  stacklevel=2)
    return lock_joints(model, locked_joints)


def full_configuration(model: Model, locked_joints: Mapping[str, float], q) -> np.ndarray:
    """Configurations (..., model.nq) of ``model`` from (..., n) ones of its reduced model: the free
    joints in order, the locked joints at their positions."""
    q = np.asarray(q, dtype=float)
    out = np.zeros(q.shape[:-1] + (model.nq,))
    base = 7 if model.floating_base else 0  # a floating base's q[0:7] come first in both (it is no joint)
    sizes = [nq for nq, _ in joint_sizes(model)]
    free = [k for k, name in enumerate(model.joint_names) if name not in locked_joints]
    n = base + sum(sizes[k] for k in free)
    if q.shape[-1] != n:
        raise ValueError(f"q has {q.shape[-1]} entries per configuration, the reduced model {n}")
    out[..., :base] = q[..., :base]
    at = base
    for k in free:
        out[..., model.idx_q[k]: model.idx_q[k] + sizes[k]] = q[..., at: at + sizes[k]]
        at += sizes[k]
    for k, name in enumerate(model.joint_names):
        if name in locked_joints:
            out[..., model.idx_q[k]: model.idx_q[k] + sizes[k]] = locked_joints[name]
    return out
