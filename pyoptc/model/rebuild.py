"""A Model built again from another Model's parameters, with some joints fixed at given positions or
every mass scaled: the one place that walks a model body by body into a ``ModelBuilder``.

A locked joint becomes a fixed joint (its child body is merged into the parent body's inertia, as a
URDF fixed joint is), as Pinocchio's ``buildReducedModel`` does; scaling multiplies every mass and
inertia (the same shapes, a denser material). Joint order, names, limits, damping, friction,
armature, actuation and the friction switches of the kept joints are copied, and every frame of the
original stays available under its name (so the geometry of Model.from_urdf, placed in the links'
frames, is kept as it is). A model with mimic joints is rebuilt from its tree: a mimic
joint whose joint is locked is locked with it (at multiplier x position + offset), the other pairs are
coupled again. This is bookkeeping only: poses and inertias are copied,
never recomputed by a dynamics algorithm, and nothing here checks the user's locked joints
(locking.py does, at the boundary).
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from .._core import Model, ModelBuilder
from .geometry_source import carry

_MOVABLE = ("revolute", "continuous", "prismatic", "spherical")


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


def _joint_motion(kind: str, axis: np.ndarray, q) -> np.ndarray:
    """4x4 pose of the child link in the joint frame for joint position q [rad | m] (a spherical joint's:
    its unit quaternion [qx, qy, qz, qw])."""
    T = np.eye(4)
    if kind == "spherical":
        x, y, z, w = np.asarray(q, dtype=float) / np.linalg.norm(q)
        T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
        return T
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    if kind == "prismatic":
        T[:3, 3] = q * axis
    else:  # Rodrigues' rotation about the unit axis
        K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
        T[:3, :3] = np.eye(3) + np.sin(q) * K + (1 - np.cos(q)) * (K @ K)
    return T


JOINT_NQ, JOINT_NV = {"spherical": 4, "free_flyer": 7}, {"spherical": 3, "free_flyer": 6}


def joint_sizes(model: Model) -> list[tuple[int, int]]:
    """(nq, nv) of each joint of ``model.joint_names``: 1, 1 but a spherical joint's 4, 3."""
    kinds = dict(zip(model.body_joint_names, model.body_joint_types))
    return [(JOINT_NQ.get(kinds[name], 1), JOINT_NV.get(kinds[name], 1)) for name in model.joint_names]


def free_joint_mask(model: Model, locked_joints: Mapping[str, float]) -> np.ndarray:
    """(nv,) bool: True for the velocity coordinates of ``model`` that are not locked."""
    mask = np.ones(model.nv, dtype=bool)
    for k, (name, (_, nv)) in enumerate(zip(model.joint_names, joint_sizes(model))):
        if name in locked_joints:
            mask[model.idx_v[k]: model.idx_v[k] + nv] = False
    return mask


def rebuild(model: Model, locked: Mapping[str, float] | None = None, mass_scale: float = 1.0) -> Model:
    """``model`` built again with the joints of ``locked`` ({name: position [rad | m]}, already
    checked) fixed at their positions and every mass and inertia times ``mass_scale``. Its geometry
    (Model.from_urdf's) is kept: every link stays a frame, so each geometry object, placed in its
    link's frame, moves as before."""
    return carry(model, _rebuilt(model, dict(locked or {}), mass_scale))


def _rebuilt(model: Model, locked: dict, mass_scale: float) -> Model:
    if model.tree is not None:
        return _rebuild_with_mimic(model, locked, mass_scale)
    names = list(model.body_names)
    floating = model.floating_base  # body 0 is then the base link, on the free flyer: the builder's root
    root = names[0] if floating else model.root_link
    mass, com, inertia = _com_inertia(*(model.body_inertias[0] if floating else model.root_inertia))
    builder = ModelBuilder(root, mass=mass_scale * mass, com=com, inertia=mass_scale * inertia)
    for i, body in enumerate(names):
        if floating and i == 0:
            continue
        kind = model.body_joint_types[i]
        if kind not in _MOVABLE:
            raise ValueError(f"cannot rebuild a model with a {kind!r} joint ({model.body_joint_names[i]!r})")
        joint = model.body_joint_names[i]
        parent = model.root_link if model.body_parents[i] < 0 else names[model.body_parents[i]]
        origin = _pose(*model.body_tree_transforms[i])
        b_mass, b_com, b_inertia = _com_inertia(*model.body_inertias[i])
        iq, iv = model.body_idx_q[i], model.body_idx_v[i]
        common = dict(mass=mass_scale * b_mass, com=b_com, inertia=mass_scale * b_inertia, joint_name=joint)
        if joint in locked:
            builder.add_link(body, parent, joint="fixed",
                             origin=origin @ _joint_motion(kind, model.body_axes[i], locked[joint]), **common)
        elif kind == "spherical":
            builder.add_link(body, parent, joint="spherical", origin=origin, velocity=model.velocity_limit[iv],
                             effort=model.effort_limit[iv], damping=model.damping[iv], friction=model.friction[iv],
                             actuated=bool(model.actuated[iv]), **common)
        else:
            builder.add_link(body, parent, joint=kind, axis=model.body_axes[i], origin=origin,
                             lower=model.lower_position_limit[iq], upper=model.upper_position_limit[iq],
                             velocity=model.velocity_limit[iv], effort=model.effort_limit[iv],
                             damping=model.damping[iv], friction=model.friction[iv],
                             actuated=bool(model.actuated[iv]), **common)
    known = set(names) | {model.root_link}
    for frame in model.frame_names:  # links attached by fixed joints: massless frames now (their mass is in their body)
        if frame in known:
            continue
        b = model.frame_body(frame)
        parent = root if b < 0 else names[b]
        builder.add_link(frame, parent, joint="fixed", origin=_pose(*model.frame_transform(frame)),
                         joint_name=f"{parent}_to_{frame}__frame")
    rebuilt = builder.build(floating_base=floating, gravity=model.gravity)
    free = free_joint_mask(model, locked)
    return rebuilt.copy_with(armature=np.asarray(model.armature)[free], joint_friction=model.joint_friction,
                             coulomb_smoothing=model.coulomb_smoothing)


def _rebuild_with_mimic(model: Model, locked: dict, mass_scale: float) -> Model:
    """rebuild() of a model with mimic joints: its tree rebuilt, each mimic joint following a locked
    joint locked too, the others coupled again (Model.with_mimic)."""
    tree, c = model.tree, model.coordinate_map
    independent = {model.idx_q[k]: name for k, name in enumerate(model.joint_names)}  # q index -> joint
    tree_locked = dict(locked)
    for i, kind in enumerate(tree.body_joint_types):
        k = tree.body_idx_q[i]
        if kind == "free_flyer" or k in c["independent_q"]:
            continue
        source = independent[c["source_q"][k]]  # the independent joint it follows (chains resolved)
        if source in locked:
            tree_locked[tree.body_joint_names[i]] = c["offset_q"][k] + c["multiplier_q"][k] * locked[source]
    rebuilt = rebuild(tree, tree_locked, mass_scale)
    kept = {joint: (mimicked, multiplier, offset) for joint, mimicked, multiplier, offset in model.mimic_joints
            if joint not in tree_locked}
    return rebuilt.with_mimic(kept) if kept else rebuilt


def scale_masses(model: Model, factor: float) -> Model:
    """A copy of ``model`` whose links are ``factor`` times heavier: every mass and inertia x factor;
    centres of mass, kinematics, limits, friction, actuation and rotor inertia unchanged (the same
    shapes, a denser material: a model error for tests of robustness). ValueError unless factor > 0."""
    if not factor > 0:
        raise ValueError(f"mass scale must be > 0, got {factor}")
    return rebuild(model, mass_scale=float(factor))
