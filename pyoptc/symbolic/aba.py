"""Articulated-body forward dynamics, O(n) (twin of cpp/src/aba.cpp); the C++ passes written again on
CasADi scalars, which must not call the C++ core or import the OCP.

q (nq scalars), v, tau (nv scalars) -> a (list of nv scalars) [rad/s^2 | m/s^2]
= M(q)^-1 (tau - C(q, v) v - g(q) - friction(v) + sum J^T fext).
fext: None or a list of one Force per body (body frame).

The three passes, their order and names are the C++ ones. As in rnea.py, body accelerations
are classical (they differ from spatial ones by (0, w x v)), so the velocity-product terms
need only angular velocities:

    c_i  = Xup (0, w_p x (w_p x r)) + c_J       (spatial: v_i x vJ)
    pA_i = (w x Io w, w x (w x h)) - fext_i     (spatial: v_i x* I v_i - fext_i)

a_i = Xup a_p + S qdd + c_i and f_i = IA_i a_i + pA_i hold as before, so the articulated-body
recursion is unchanged and the joint accelerations are identical.

Singular mass matrices are decided as in C++ (cpp/include/pyoptc/aba.hpp): with the joint's
D = S^T IA S + armature = L diag(d) L^T, M(q) is singular when a pivot d_k <= SINGULAR_PIVOT_RATIO
(S_k^T IC S_k + armature_k), IC the composite inertia of the joint's subtree locked rigid. When the
pivots are numbers (numeric q, or a leaf body) aba raises the C++ ValueError naming the joint. In a
graph built on symbols the pivots are symbolic: ``data.pivot_ratio[i]`` then holds the smallest
d_k / (S_k^T IC S_k + armature_k) of each joint as an expression, and a numeric evaluation is
checked with :func:`check_mass_matrix` (numeric q), which raises that same ValueError.
"""

from __future__ import annotations

import casadi as cs

from .._core import SINGULAR_PIVOT_RATIO  # the C++ threshold (aba.hpp: singular_pivot_ratio)
from . import algebra as al
from .friction import friction_torque
from .joint import joint_placement, joint_velocity, joint_velocity_product
from .spatial import ArticulatedInertia, Motion, centripetal, dot, transform_to_parent


def singular_mass_matrix(model, i):
    """The ValueError aba raises (in C++ too) when the mass matrix is singular at body i's joint."""
    return ValueError(
        f"singular mass matrix at joint '{model.joint_name[i]}': the inertia it moves vanishes in some "
        "direction (a massless subtree, or a massless body whose child joint spins about the same axis)"
    )


def aba(model, data, q, v, tau, fext=None):
    nb = model.n_bodies()
    # Pass 1, outward: velocities, velocity-product accelerations c, bias forces.
    for i in range(nb):
        p = model.parent[i]
        data.Xup[i] = joint_placement(model, i, q)
        vJ = joint_velocity(model, i, v)
        # w_i = E w_p + wJ,  c_i = Xup (0, w_p x (w_p x r)) + c_J
        if p < 0:
            wp, data.c[i] = al.ZERO3, joint_velocity_product(al.ZERO3, vJ)
        else:
            wp = data.Xup[i].rotate(data.v[p].w)
            wwr = centripetal(data.v[p].w, data.Xup[i].r)
            data.c[i] = Motion(al.ZERO3, data.Xup[i].rotate(wwr)) + joint_velocity_product(wp, vJ)
        data.v[i] = Motion(al.vadd(wp, vJ.w))  # angular part only (the linear one drops out)
        I = model.I[i]
        data.IC[i] = I
        data.IA[i] = ArticulatedInertia.from_inertia(I)
        data.pA[i] = I.bias(data.v[i].w)  # pA = (w x Io w, w x (w x h)) - fext
        if fext is not None:
            data.pA[i] = data.pA[i] - fext[i]
    # Pass 2, inward: articulated inertias IA and bias forces pA.
    for i in reversed(range(nb)):
        k0, nj = model.idx_v[i], model.nv_joint[i]
        dofs = range(k0, k0 + nj)
        # U = IA S,  D = S^T U + armature,  u = tau - friction(v) - S^T pA
        for k in dofs:
            data.U[k] = data.IA[i] * model.S[k]
            data.u[k] = al.sub(al.sub(tau[k], friction_torque(model, k, v[k])), dot(model.S[k], data.pA[i]))
        D = [[dot(model.S[l], data.U[k]) for k in dofs] for l in dofs]
        rigid = [al.add(dot(model.S[k], data.IC[i] * model.S[k]), model.armature[k]) for k in dofs]
        for k in range(nj):
            D[k][k] = al.add(D[k][k], model.armature[k0 + k])
        # D = L diag(d) L^T; singular when a pivot d_k <= SINGULAR_PIVOT_RATIO (S_k^T IC S_k + armature_k)
        floor = [al.mul(SINGULAR_PIVOT_RATIO, r) for r in rigid]
        data.Dinv[i] = al.SPDInverse(D, floor, lambda: singular_mass_matrix(model, i))
        ratios = [d_k if al.is_number(r) and r == 0.0 else al.div(d_k, r) for d_k, r in zip(data.Dinv[i].d, rigid)]
        data.pivot_ratio[i] = min(ratios) if all(map(al.is_number, ratios)) else cs.mmin(al.column(ratios))
        p = model.parent[i]
        if p < 0:
            continue
        # Ia = IA - U D^-1 U^T,  pa = pA + Ia c + U D^-1 u
        U = [data.U[k] for k in dofs]
        Ia = data.IA[i].subtract_outer(U, data.Dinv[i])
        pa = data.pA[i]
        for Uk, Du_k in zip(U, data.Dinv[i].solve([data.u[k] for k in dofs])):
            pa = pa + Uk * Du_k
        pa = pa + Ia * data.c[i]
        data.IA[p] = data.IA[p] + transform_to_parent(data.Xup[i], Ia)
        data.IC[p] = data.IC[p] + transform_to_parent(data.Xup[i], data.IC[i])
        data.pA[p] = data.pA[p] + data.Xup[i].apply_transpose(pa)
    # Pass 3, outward: accelerations.
    a = [None] * model.nv
    a0 = Motion(al.ZERO3, al.vneg(model.gravity))
    for i in range(nb):
        p, k0, nj = model.parent[i], model.idx_v[i], model.nv_joint[i]
        dofs = range(k0, k0 + nj)
        # a' = Xup a_p + c,  qdd = D^-1 (u - U^T a'),  a_i = a' + S qdd
        ap = data.Xup[i].apply(a0 if p < 0 else data.a[p]) + data.c[i]
        rhs = [al.sub(data.u[k], dot(ap, data.U[k])) for k in dofs]
        a[k0 : k0 + nj] = data.Dinv[i].solve(rhs)
        data.a[i] = ap
        for k in dofs:
            data.a[i] = data.a[i] + model.S[k] * a[k]
    return a


def check_mass_matrix(model, q):
    """Raise aba's ValueError (the C++ one, naming the joint) if M(q) is singular, for numeric q (nq,).

    model: a pyoptc.Model or a SymbolicModel. The check numeric evaluations of a graph built on
    symbolic q need (the pivots in the graph are expressions): the same recursion on numbers, whose
    pivots are then numbers tested against SINGULAR_PIVOT_RATIO exactly as in C++."""
    from .data import Data
    from .model import SymbolicModel

    m = model if isinstance(model, SymbolicModel) else SymbolicModel(model)
    q = [float(x) for x in q]
    if len(q) != m.nq:
        raise ValueError(f"q has {len(q)} entries, expected nq = {m.nq}")
    zeros = [0.0] * m.nv
    aba(m, Data(m), q, zeros, zeros)
