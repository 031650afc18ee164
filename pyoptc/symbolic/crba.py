"""Composite-rigid-body mass matrix (twin of cpp/src/crba.cpp).

q (nq scalars) -> M (nv x nv nested lists of scalars, symmetric: mirrored entries are the same node)
[kg m^2 | kg], rotor inertias (armature) on the diagonal.
"""

from __future__ import annotations

from . import algebra as al
from .joint import joint_placement
from .spatial import dot, transform_to_parent


def crba(model, data, q):
    nb = model.n_bodies()
    M = [[0.0] * model.nv for _ in range(model.nv)]  # entries of bodies on different branches stay zero
    for i in range(nb):
        data.Xup[i] = joint_placement(model, i, q)
    # Composite inertias, inward: IC_p += Xup^T IC_i Xup
    for i in range(nb):
        data.IC[i] = model.I[i]
    for i in reversed(range(nb)):
        p = model.parent[i]
        if p >= 0:
            data.IC[p] = data.IC[p] + transform_to_parent(data.Xup[i], data.IC[i])
    # M_ij = S_j^T X_j..i^T IC_i S_i for every ancestor j of i
    for i in range(nb):
        for k in range(model.idx_v[i], model.idx_v[i] + model.nv_joint[i]):
            F = data.IC[i] * model.S[k]
            j = i
            while True:
                for l in range(model.idx_v[j], model.idx_v[j] + model.nv_joint[j]):
                    M[l][k] = M[k][l] = dot(model.S[l], F)
                p = model.parent[j]
                if p < 0:
                    break
                F = data.Xup[j].apply_transpose(F)
                j = p
    for k in range(model.nv):  # rotor inertia
        M[k][k] = al.add(M[k][k], model.armature[k])
    return M
