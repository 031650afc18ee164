"""Locking joints: a reduced model in which chosen joints are fixed at given positions.

A locked joint becomes a fixed joint (its child body is merged into the parent body's
inertia, as a URDF fixed joint is), exactly as Pinocchio's ``buildReducedModel`` does. The
reduced model is a plain :class:`pyoptc.Model`, so the C++ core and the CasADi mirror
evaluate it directly (true ABA for the forward dynamics of the remaining joints), and every
frame of the original model stays available under its name.

This is model bookkeeping only (poses and inertias are copied, never recomputed by a
dynamics algorithm).
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from .._core import Model, ModelBuilder

_MOVABLE = ("revolute", "continuous", "prismatic")


def _pose(E: np.ndarray, r: np.ndarray) -> np.ndarray:
    """4x4 pose of a child frame in its parent from Featherstone's (E, r): parent -> child.

    E (3, 3) rotates parent coordinates into child coordinates, r (3,) [m] is the child origin in
    parent coordinates, so the pose has rotation E^T and translation r."""
    T = np.eye(4)
    T[:3, :3] = np.asarray(E).T
    T[:3, 3] = np.asarray(r).ravel()
    return T


def _com_inertia(m: float, h: np.ndarray, Io: np.ndarray):
    """(mass, com, inertia about the com) from a body's spatial inertia (m, h = m c, Io about the origin)."""
    c = np.asarray(h, dtype=float) / m if m > 0 else np.zeros(3)
    cx = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
    Ic = np.asarray(Io, dtype=float) + m * cx @ cx
    return m, c, 0.5 * (Ic + Ic.T)


def _joint_motion(kind: str, axis: np.ndarray, q: float) -> np.ndarray:
    """4x4 pose of the child link in the joint frame for joint position q [rad | m]."""
    T = np.eye(4)
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    if kind == "prismatic":
        T[:3, 3] = q * axis
    else:  # Rodrigues' rotation about the unit axis
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        T[:3, :3] = np.eye(3) + np.sin(q) * K + (1 - np.cos(q)) * (K @ K)
    return T


def check_locked_joints(model: Model, locked_joints: Mapping[str, float]) -> dict[str, float]:
    """Validate {joint name: position [rad | m]}; raise ValueError naming the bad entry."""
    names = list(model.joint_names)
    checked = {}
    for name, value in dict(locked_joints).items():
        if name not in names:
            raise ValueError(f"locked joint {name!r} is not a joint of the model; joints: {', '.join(names)}")
        value = float(value)
        k = names.index(name)
        lo, hi = model.lower_position_limit[model.idx_q[k]], model.upper_position_limit[model.idx_q[k]]
        if not np.isfinite(value):
            raise ValueError(f"locked joint {name!r}: position {value} is not finite")
        if lo < hi and not lo - 1e-12 <= value <= hi + 1e-12:
            raise ValueError(f"locked joint {name!r}: position {value} is outside its limits [{lo}, {hi}]")
        checked[name] = value
    if len(checked) == len(names) and not model.floating_base:
        raise ValueError("all joints are locked: nothing is left to move")
    return checked


def reduce_model(model: Model, locked_joints: Mapping[str, float]) -> Model:
    """The model with the joints in ``locked_joints`` ({name: position}) turned into fixed joints.

    Joint order, names, limits, damping, friction, armature and the friction switches of the other
    joints are kept; every frame name of ``model`` is a frame of the result (frame_mass of merged
    links is not kept). ValueError naming a bad entry of ``locked_joints``."""
    return reduced_model(model, check_locked_joints(model, locked_joints))


def reduced_model(model: Model, locked: dict[str, float]) -> Model:
    """:func:`reduce_model` for ``locked`` already checked by :func:`check_locked_joints`."""
    if not locked:
        return model
    names = list(model.body_names)
    floating = model.floating_base  # body 0 is then the base link, on the free flyer: the builder's root
    root = names[0] if floating else model.root_link
    mass, com, inertia = _com_inertia(*(model.body_inertias[0] if floating else model.root_inertia))
    builder = ModelBuilder(root, mass=mass, com=com, inertia=inertia)
    for i, body in enumerate(names):
        if floating and i == 0:
            continue
        kind = model.body_joint_types[i]
        if kind not in _MOVABLE:
            raise ValueError(f"cannot reduce a model with a {kind!r} joint ({model.body_joint_names[i]!r})")
        joint = model.body_joint_names[i]
        parent = model.root_link if model.body_parents[i] < 0 else names[model.body_parents[i]]
        origin = _pose(*model.body_tree_transforms[i])
        b_mass, b_com, b_inertia = _com_inertia(*model.body_inertias[i])
        iq, iv = model.body_idx_q[i], model.body_idx_v[i]
        common = dict(mass=b_mass, com=b_com, inertia=b_inertia, joint_name=joint)
        if joint in locked:
            builder.add_link(body, parent, joint="fixed",
                             origin=origin @ _joint_motion(kind, model.body_axes[i], locked[joint]), **common)
        else:
            builder.add_link(body, parent, joint=kind, axis=model.body_axes[i], origin=origin,
                             lower=model.lower_position_limit[iq], upper=model.upper_position_limit[iq],
                             velocity=model.velocity_limit[iv], effort=model.effort_limit[iv],
                             damping=model.damping[iv], friction=model.friction[iv],
                             actuated=bool(model.actuated[iv]), **common)
    known = set(names) | {model.root_link}
    for frame in model.frame_names:  # links attached by fixed joints: massless frames now
        if frame in known:
            continue
        b = model.frame_body(frame)
        parent = root if b < 0 else names[b]
        builder.add_link(frame, parent, joint="fixed", origin=_pose(*model.frame_transform(frame)),
                         joint_name=f"{parent}_to_{frame}__frame")
    reduced = builder.build(floating_base=floating, gravity=model.gravity)
    free = free_joint_mask(model, locked)
    return reduced.copy_with(armature=np.asarray(model.armature)[free], joint_friction=model.joint_friction,
                             coulomb_smoothing=model.coulomb_smoothing)


def free_joint_mask(model: Model, locked_joints: Mapping[str, float]) -> np.ndarray:
    """(nv,) bool: True for the velocity coordinates of ``model`` that are not locked."""
    mask = np.ones(model.nv, dtype=bool)
    for k, name in enumerate(model.joint_names):
        if name in locked_joints:
            mask[model.idx_v[k]] = False
    return mask


def full_configuration(model: Model, locked_joints: Mapping[str, float], q) -> np.ndarray:
    """Configurations (..., model.nq) of ``model`` from (..., n) ones of its reduced model: the free
    joints in order, the locked joints at their positions."""
    q = np.asarray(q, dtype=float)
    out = np.zeros(q.shape[:-1] + (model.nq,))
    base = 7 if model.floating_base else 0  # a floating base's q[0:7] come first in both (it is no joint)
    free = [k for k, name in enumerate(model.joint_names) if name not in locked_joints]
    if q.shape[-1] != base + len(free):
        raise ValueError(f"q has {q.shape[-1]} entries per configuration, the reduced model {base + len(free)}")
    out[..., :base] = q[..., :base]
    for j, k in enumerate(free):
        out[..., model.idx_q[k]] = q[..., base + j]
    for k, name in enumerate(model.joint_names):
        if name in locked_joints:
            out[..., model.idx_q[k]] = locked_joints[name]
    return out
