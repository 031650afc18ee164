"""M = L^T D L with the sparsity of the kinematic tree (twin of cpp/src/tree_factorization.cpp): it builds
expressions only and must not call the C++ core.

L is unit lower triangular with L_kj != 0 only for j on dof k's path to the root (Featherstone, RBDA
sec. 6.5, the LTDL factorization), so the graph of a factor or a solve grows as nv d, not nv^3. M is a
nested list of scalars (lower triangle read and written), a right-hand side W a list over the dofs of
lists of scalars (the rows of X, dof by dof, as the C++ columns of W = X^T). No singularity test here: a
graph has symbolic pivots (pyoptc.symbolic.aba.check_mass_matrix decides on numbers).
"""

from __future__ import annotations

from . import algebra as al


def dof_tree(model):
    """(parent, body) per dof: the previous dof on its path to the root (-1 at a root), the body it moves."""
    parent, body = [0] * model.nv, [0] * model.nv
    for i in range(model.n_bodies()):
        p, k0 = model.parent[i], model.idx_v[i]
        for k in range(k0, k0 + model.nv_joint[i]):
            parent[k] = k - 1 if k > k0 else (-1 if p < 0 else model.idx_v[p] + model.nv_joint[p] - 1)
            body[k] = i
    return parent, body


def _path(parent, k):
    i = parent[k]
    while i >= 0:
        yield i
        i = parent[i]


def factor_ltdl(parent, M):
    """M = L^T D L in place: L_ki = M_ki / D_k, then M_ij -= L_ki M_kj for i, j on k's path (j = i or above)."""
    for k in reversed(range(len(M))):
        for i in _path(parent, k):
            x = al.div(M[k][i], M[k][k])
            for j in [i, *_path(parent, i)]:
                M[i][j] = al.sub(M[i][j], al.mul(x, M[k][j]))
            M[k][i] = x
    return M


def solve_lt(parent, LD, W):
    """W <- L^-T W (solves L^T y = x, leaves first), in place."""
    for k in reversed(range(len(LD))):
        for i in _path(parent, k):
            W[i] = [al.sub(wi, al.mul(LD[k][i], wk)) for wi, wk in zip(W[i], W[k])]
    return W


def solve_l(parent, LD, W):
    """W <- L^-1 W (solves L y = x, root first), in place."""
    for k in range(len(LD)):
        for i in _path(parent, k):
            W[k] = [al.sub(wk, al.mul(LD[k][i], wi)) for wk, wi in zip(W[k], W[i])]
    return W


def solve_ltdl(parent, LD, W):
    """W <- M^-1 W: L^T y = x, z = D^-1 y, L x = z."""
    solve_lt(parent, LD, W)
    for k in range(len(LD)):
        W[k] = [al.div(w, LD[k][k]) for w in W[k]]
    return solve_l(parent, LD, W)
