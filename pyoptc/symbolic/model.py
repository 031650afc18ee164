"""The parameters of a C++ ``pyoptc.Model`` as numeric spatial objects (floats), read once.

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
    I[i] (Inertia, body frame), idx_q[i], idx_v[i], nv_joint[i].
    Per velocity coordinate k: S[k] (Motion, body frame). Also gravity (3,) [m/s^2],
    root_inertia, nq, nv, floating_base and the frames {name: (body, Transform body -> frame)}.
    """

    def __init__(self, model):
        self.source = model
        self.nq, self.nv = int(model.nq), int(model.nv)
        self.floating_base = bool(model.floating_base)
        self.gravity = al.numeric_vector(model.gravity)
        self.parent = [int(p) for p in model.body_parents]
        self.joint_type = list(model.body_joint_types)
        self.joint_name = list(model.body_joint_names)
        self.axis = [al.numeric_vector(u) for u in model.body_axes]
        self.Xtree = [Transform(al.numeric_matrix(E), al.numeric_vector(r)) for E, r in model.body_tree_transforms]
        self.I = [_inertia(I) for I in model.body_inertias]
        self.root_inertia = _inertia(model.root_inertia)
        self.idx_q = [int(k) for k in model.body_idx_q]
        self.idx_v = [int(k) for k in model.body_idx_v]
        self.nv_joint = [int(k) for k in model.body_nv]
        self.S = [Motion(al.numeric_vector(row[3:6]), al.numeric_vector(row[0:3])) for row in model.motion_subspace]
        self.frame_names = list(model.frame_names)
        self._frames = {}

    def n_bodies(self) -> int:
        return len(self.parent)

    def total_mass(self) -> float:
        return self.root_inertia.m + sum(I.m for I in self.I)

    def frame(self, name: str):
        """(body, X: body frame -> frame) of a named frame; ValueError naming unknown frames."""
        if name not in self._frames:
            if not self.source.has_frame(name):
                raise ValueError(
                    f"unknown frame '{name}' (not a link of this model; frames: {', '.join(self.frame_names)})"
                )
            E, r = self.source.frame_transform(name)
            self._frames[name] = (int(self.source.frame_body(name)), Transform(al.numeric_matrix(E), al.numeric_vector(r)))
        return self._frames[name]


def _inertia(I):
    m, h, Io = I
    return Inertia(al.number(m), al.numeric_vector(h), al.numeric_matrix(Io))
