"""Coriolis matrix and configuration-space coefficients (twin of cpp/src/coriolis.cpp). It builds
expressions only and must not call the C++ core or import the OCP.

The body-level factorization (Echeandia & Wensing, J. Comput. Nonlinear Dyn. 16(9), 2021), in
world coordinates:  C = sum_i J_i^T (I_i dJ_i/dt + B_i J_i),  B(I, v) = 1/2 (v x* I - I v x + (I v) xbar*).
With I = (m, h, Io), v = (w, vo), momentum linear part p = m vo + w x h:
  B m = (P m.w, m.w x p),   P = 1/2 ([w]x Io - Io [w]x - [Io w]x) - [h]x [vo]x,
and for dof k of body j and l of j or an ancestor (composites IC_j, PC_j, pC_j):
  C_lk = s_l . (IC_j sdot_k + BC_j s_k),   C_kl = sdot_l . (IC_j s_k) + s_l . (BC_j^T s_k).
Friction is not part of C; the armature adds nothing. Results are nested lists of scalars.
"""

from __future__ import annotations

from . import algebra as al
from .joint import joint_placement
from .spatial import Force, Motion, cross, dot, transform_to_parent


class CoriolisData:
    """Per dof s, sdot (world Jacobian column and its time derivative v_i x s_k); per body v (spatial
    velocity), adot (dJ/dt v), IC (composite inertia), PC, pC (composite body Coriolis matrix)."""

    def __init__(self, model):
        nb, nv = model.n_bodies(), model.nv
        self.s, self.sdot = [None] * nv, [None] * nv
        self.v, self.adot = [None] * nb, [None] * nb
        self.IC, self.PC, self.pC = [None] * nb, [None] * nb, [None] * nb


def _mscale(s, A):
    return tuple(tuple(al.mul(s, x) for x in row) for row in A)


def _msub(A, B):
    return tuple(tuple(al.sub(A[i][j], B[i][j]) for j in range(3)) for i in range(3))


def coriolis_matrix(model, data, cd, q, v):
    """C(q, v) (nv x nv nested lists); leaves data.X0 and cd.v, cd.adot (= dJ/dt v) filled."""
    nb, nv = model.n_bodies(), model.nv
    C = [[0.0] * nv for _ in range(nv)]  # dofs on different branches do not couple
    for i in range(nb):
        p = model.parent[i]
        data.Xup[i] = joint_placement(model, i, q)
        data.X0[i] = data.Xup[i].evaluated() if p < 0 else data.Xup[i] * data.X0[p]
        # v_i = v_p + sum_k s_k v_k  (world);  then sdot_k = v_i x s_k
        k0, k1 = model.idx_v[i], model.idx_v[i] + model.nv_joint[i]
        vi = Motion.Zero() if p < 0 else cd.v[p]
        for k in range(k0, k1):
            cd.s[k] = data.X0[i].apply_inverse(model.S[k])
            vi = vi + cd.s[k] * v[k]
        cd.v[i] = vi
        adot = Motion.Zero() if p < 0 else cd.adot[p]  # dJ/dt v = sum_k sdot_k v_k
        for k in range(k0, k1):
            cd.sdot[k] = cross(vi, cd.s[k])
            adot = adot + cd.sdot[k] * v[k]
        cd.adot[i] = adot
        # body i in world coordinates: IC_i = I_i, BC_i = (P_i, p_i), completed by the inward pass
        I = cd.IC[i] = transform_to_parent(data.X0[i], model.I[i])
        cd.pC[i] = (I * vi).f
        # [w]x Io - Io [w]x = W + W^T with W = [w]x Io (Io symmetric);  [h]x [vo]x = vo h^T - (h . vo) 1
        W = al.matmul(al.skew(vi.w), I.Io)
        hv_d = al.dot(I.h, vi.v)
        hv = tuple(tuple(al.sub(al.mul(vi.v[a], I.h[b]), hv_d if a == b else 0.0) for b in range(3)) for a in range(3))
        inner = _msub(al.madd(W, al.transpose(W)), al.skew(al.matvec(I.Io, vi.w)))
        cd.PC[i] = _msub(_mscale(0.5, inner), hv)
    for i in reversed(range(nb)):
        IC, PC, pC = cd.IC[i], cd.PC[i], cd.pC[i]
        for k in range(model.idx_v[i], model.idx_v[i] + model.nv_joint[i]):
            s = cd.s[k]
            fk = IC * cd.sdot[k] + Force(al.matvec(PC, s.w), al.cross(s.w, pC))  # IC sdot_k + BC s_k
            gk = IC * s                                                           # IC s_k
            ek = al.vadd(al.tmatvec(PC, s.w), al.cross(pC, s.v))                  # BC^T s_k (angular part)
            j = i
            while j >= 0:
                for l in range(model.idx_v[j], model.idx_v[j] + model.nv_joint[j]):
                    C[l][k] = dot(cd.s[l], fk)
                    if j != i:
                        C[k][l] = al.add(dot(cd.sdot[l], gk), al.dot(cd.s[l].w, ek))
                j = model.parent[j]
        p = model.parent[i]
        if p < 0:
            continue
        cd.IC[p] = cd.IC[p] + IC
        cd.PC[p] = al.madd(cd.PC[p], PC)
        cd.pC[p] = al.vadd(cd.pC[p], pC)
    return C


def velocity_pair_index(n, j, k):
    """Column of B multiplying v_j v_k (j < k): row-major upper triangle."""
    return j * (2 * n - j - 1) // 2 + (k - j - 1)


def coriolis_coefficients(model, data, q):
    """(B, Cc): B (nv x nv(nv-1)/2) on [v0 v1, v0 v2, ..., v1 v2, ...], Cc (nv x nv) on [v0^2, ...]:
    Cc[:, j] = C(q, e_j) e_j,  B[:, (j, k)] = C(q, e_j) e_k + C(q, e_k) e_j."""
    n = model.nv
    B = [[0.0] * (n * (n - 1) // 2) for _ in range(n)]
    Cc = [[0.0] * n for _ in range(n)]
    for m in range(n):
        e = [0.0] * n
        e[m] = 1.0
        Cm = coriolis_matrix(model, data, CoriolisData(model), q, e)
        for i in range(n):
            Cc[i][m] = Cm[i][m]
            for k in range(m + 1, n):
                c = velocity_pair_index(n, m, k)
                B[i][c] = al.add(B[i][c], Cm[i][k])
            for j in range(m):
                c = velocity_pair_index(n, j, m)
                B[i][c] = al.add(B[i][c], Cm[i][j])
    return B, Cc
