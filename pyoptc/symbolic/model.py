"""The parameters of a C++ ``pyoptc.Model`` as numeric spatial objects (floats), read once; the only
place the mirror reads the C++ model, and it must not evaluate any algorithm.

The CasADi recursions take this object where the C++ ones take ``const Model&``; it is
built only from the Model's exposed properties, so both sides describe the same robot.
"""

from __future__ import annotations

from . import algebra as al
from .spatial import Inertia, Motion, Transform


class SymbolicModel:
    """Read-only mirror of ``pyoptc.Model`` (same field names as cpp/include/pyoptc/model.hpp).

    Per body i: parent[i] (-1: world), joint_type[i] ("revolute" | "prismatic" | "free_flyer"),
    axis[i] (unit 3-vector, body frame), Xtree[i] (Transform parent body -> joint frame),
    I[i] (Inertia, body frame), idx_q[i], idx_v[i], nv_joint[i], subtree_nv[i].
    Per velocity coordinate k: S[k] (Motion, body frame), armature[k] (rotor inertia [kg m^2]),
    damping[k], friction[k] (viscous, Coulomb; applied when joint_friction, Coulomb smoothed by
    coulomb_smoothing [rad/s] when > 0). Also gravity (3,) [m/s^2], root_inertia, nq, nv,
    floating_base and the frames {name: (body, Transform body -> frame)}.
    """

    def __init__(self, model):
        if getattr(model, "tree", None) is not None:
            raise ValueError("a model with mimic joints has no SymbolicModel of its own: use "
                             "pyoptc.symbolic.functions(model) (its tree's graphs, composed with the coordinate map)")
        self.nq, self.nv = int(model.nq), int(model.nv)
        self.floating_base = bool(model.floating_base)
        self.gravity = al.numeric_vector(model.gravity)
        self.parent = [int(p) for p in model.body_parents]
        self.joint_type = list(model.body_joint_types)
        self.joint_name = list(model.body_joint_names)
        self.axis = [al.numeric_vector(u) for u in model.body_axes]
        self.Xtree = [Transform(_rotation(E), al.numeric_vector(r)) for E, r in model.body_tree_transforms]
        self.I = [_inertia(I) for I in model.body_inertias]
        self.root_inertia = _inertia(model.root_inertia)
        self.idx_q = [int(k) for k in model.body_idx_q]
        self.idx_v = [int(k) for k in model.body_idx_v]
        self.nv_joint = [int(k) for k in model.body_nv]
        self.subtree_nv = [int(k) for k in model.body_subtree_nv]
        self.S = [Motion(al.numeric_vector(row[3:6]), al.numeric_vector(row[0:3])) for row in model.motion_subspace]
        self.armature = al.numeric_vector(model.armature)
        self.damping = al.numeric_vector(model.damping)
        self.friction = al.numeric_vector(model.friction)
        self.joint_friction = bool(model.joint_friction)
        self.coulomb_smoothing = float(model.coulomb_smoothing)
        self.frame_names = list(model.frame_names)
        self.frames = {}  # name -> (body (-1: world), Transform body frame -> frame)
        for name in self.frame_names:
            E, r = model.frame_transform(name)
            self.frames[name] = (int(model.frame_body(name)), Transform(_rotation(E), al.numeric_vector(r)))

    def n_bodies(self) -> int:
        """Moving bodies (as Model.n_bodies)."""
        return len(self.parent)

    def total_mass(self) -> float:
        """Mass of all links [kg], the root's included (as Model.total_mass)."""
        return self.root_inertia.m + sum(I.m for I in self.I)

    def frame(self, name: str):
        """(body, X: body frame -> frame) of a named frame; ValueError naming unknown frames."""
        try:
            return self.frames[name]
        except (KeyError, TypeError):
            some = ", ".join(self.frame_names[:8]) + (", ..." if len(self.frame_names) > 8 else "")
            raise ValueError(f"unknown frame {name!r} (not a link of this model; frames: {some})") from None


ROUND_OFF = 4 * 2.0**-52  # 8.9e-16


def _rotation(E):
    """A rotation's entries as floats; those within ROUND_OFF of 0 or +-1 (cos(pi/2) = 6e-17 or
    2e-16 left by rpy -> quaternion -> matrix) become exactly 0 or +-1. Rotation entries are
    at most 1, so this changes results by less than the round-off already in the matrix, and
    turns permutation-like Xtree rotations into free sign flips."""
    def snap(x):
        if abs(x) <= ROUND_OFF:
            return 0.0
        if abs(abs(x) - 1.0) <= ROUND_OFF:
            return 1.0 if x > 0 else -1.0
        return x

    return tuple(tuple(snap(x) for x in row) for row in al.numeric_matrix(E))


def _inertia(I):
    m, h, Io = I
    return Inertia(al.number(m), al.numeric_vector(h), al.numeric_matrix(Io))
