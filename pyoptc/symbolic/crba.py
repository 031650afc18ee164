"""Composite-rigid-body mass matrix (twin of cpp/src/crba.cpp): the C++ passes on CasADi scalars; it
builds expressions only and must not call the C++ core or import the OCP.

q (nq scalars) -> M (nv x nv nested lists of scalars, symmetric: mirrored entries are the same node)
[kg m^2 | kg], rotor inertias (armature) on the diagonal.

One inward pass: body i's composite inertia IC_i is complete when i is reached (children have
larger indices); the force columns F = IC S of every dof in i's subtree (a contiguous range) are
projected on S_i and carried to the parent frame.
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
        data.IC[i] = model.I[i]
    F = [None] * model.nv  # per dof: the force column IC S, in the frame of the body being visited
    for i in reversed(range(nb)):
        k0, nj, ns = model.idx_v[i], model.nv_joint[i], model.subtree_nv[i]
        # F_k = IC_i S_k for the dofs of joint i
        for k in range(k0, k0 + nj):
            F[k] = data.IC[i] * model.S[k]
        # M_kj = S_k^T F_j for j in the subtree of i
        for k in range(k0, k0 + nj):
            for j in range(k0, k0 + ns):
                M[k][j] = M[j][k] = dot(model.S[k], F[j])
        p = model.parent[i]
        if p < 0:
            continue
        # IC_p += Xup^T IC_i Xup;  F <- Xup^T F  (to the parent frame)
        data.IC[p] = data.IC[p] + transform_to_parent(data.Xup[i], data.IC[i])
        for j in range(k0, k0 + ns):
            F[j] = data.Xup[i].apply_transpose(F[j])
    for k in range(model.nv):  # rotor inertia
        M[k][k] = al.add(M[k][k], model.armature[k])
    return M
