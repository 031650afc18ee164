"""Recursive Newton-Euler inverse dynamics (twin of cpp/src/rnea.cpp).

q (nq scalars), v, a (nv scalars) -> tau (list of nv scalars) [N m | N]
= M(q) a + C(q, v) v + g(q) + friction(v) - sum J^T fext, M including the rotor inertias (armature).
fext: None or a list of one Force per body (body frame), see add_frame_force.

The two passes, their order and names are the C++ ones. One change of variable makes the
graph smaller: the body acceleration a_i carried outward is the *classical* acceleration
(angular acceleration, acceleration of the body-fixed point at the origin), which differs from
Featherstone's spatial acceleration by (0, w_i x v_i). Then

    f_i = I a_i + v_i x* I v_i   becomes   f_i = I a_i + (w x Io w, w x (w x h)),
    a_i = Xup a_p + S qdd + v_i x vJ   becomes   a_i = Xup (a_p + (0, w_p x (w_p x r))) + S qdd + c_J,

with r the joint origin in the parent body and c_J the joint's own velocity product: the
linear velocities are never needed. Values are identical (an exact rewriting).
"""

from __future__ import annotations

from . import algebra as al
from .friction import friction_torque
from .joint import joint_placement, joint_velocity, joint_velocity_product
from .spatial import Force, Motion, centripetal, dot


def rnea(model, data, q, v, a, fext=None):
    a0 = Motion(al.ZERO3, al.vneg(model.gravity))  # gravity as a base acceleration
    for i in range(model.n_bodies()):
        p = model.parent[i]
        data.Xup[i] = joint_placement(model, i, q)
        vJ = joint_velocity(model, i, v)
        # v_i = Xup v_p + vJ,  a_i = Xup (a_p + (0, w_p x (w_p x r))) + S qdd + c_J
        if p < 0:
            wp = al.ZERO3
            data.a[i] = data.Xup[i].apply(a0) + joint_velocity(model, i, a)
        else:
            wp = data.Xup[i].rotate(data.v[p].w)  # parent angular velocity, body coordinates
            ap = data.a[p] + Motion(al.ZERO3, centripetal(data.v[p].w, data.Xup[i].r))
            data.a[i] = data.Xup[i].apply(ap) + joint_velocity(model, i, a)
        data.v[i] = Motion(al.vadd(wp, vJ.w))  # angular part only (the linear one drops out)
        data.a[i] = data.a[i] + joint_velocity_product(wp, vJ)
        # f_i = I a_i + (w x Io w, w x (w x h)) - fext_i
        I = model.I[i]
        data.f[i] = I * data.a[i] + I.bias(data.v[i].w)
        if fext is not None:
            data.f[i] = data.f[i] - fext[i]
    tau = [0.0] * model.nv
    for i in reversed(range(model.n_bodies())):
        # tau_i = S^T f_i + armature a_i + friction(v_i);  f_p += Xup^T f_i
        for k in range(model.idx_v[i], model.idx_v[i] + model.nv_joint[i]):
            rotor = al.mul(model.armature[k], a[k])
            tau[k] = al.total((dot(model.S[k], data.f[i]), rotor, friction_torque(model, k, v[k])))
        p = model.parent[i]
        if p >= 0:
            data.f[p] = data.f[p] + data.Xup[i].apply_transpose(data.f[i])
    return tau


def add_frame_force(model, frame, wrench, fext):
    """fext[body] += the wrench (Force, frame coordinates) acting on a frame; links fixed to the world feel nothing."""
    body, X = model.frame(frame)
    if body >= 0:
        fext[body] = fext[body] + X.apply_transpose(wrench)


def no_external_forces(model):
    return [Force.Zero() for _ in range(model.n_bodies())]


def gravity(model, data, q):
    zero = [0.0] * model.nv
    return rnea(model, data, q, zero, zero)


def nonlinear_effects(model, data, q, v):
    zero = [0.0] * model.nv
    return rnea(model, data, q, v, zero)
