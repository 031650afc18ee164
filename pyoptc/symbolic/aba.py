"""Articulated-body forward dynamics, O(n) (twin of cpp/src/aba.cpp).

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
"""

from __future__ import annotations

from . import algebra as al
from .friction import friction_torque
from .joint import joint_placement, joint_velocity, joint_velocity_product
from .spatial import ArticulatedInertia, Motion, centripetal, dot, transform_to_parent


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
        for k in range(nj):
            D[k][k] = al.add(D[k][k], model.armature[k0 + k])
        if any(al.is_number(D[k][k]) and not D[k][k] > 0.0 for k in range(nj)):
            raise ValueError(
                f"singular mass matrix at joint '{model.joint_name[i]}': the inertia it moves vanishes in some "
                "direction (a massless subtree, or a massless body whose child joint spins about the same axis)"
            )
        data.Dinv[i] = al.SPDInverse(D)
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
