"""The configuration ODE dq/dt = qdot(q, v), and q (+) d with its inverse (twin of
cpp/src/integrate.cpp). It builds expressions only and must not call the C++ core or import the OCP.

Joints move with v; a free-flyer base moves as dp/dt = R v_linear and dQ/dt = 1/2 Q (x) (w, 0)
(w the body-frame angular velocity), a spherical joint's quaternion as the base's. Linear in v: qdot = T(q) v, and T(q) dq is the first-order
change of q (+) dq, the tangent-space perturbation of the derivatives (derivatives.py).
"""

from __future__ import annotations

from . import algebra as al
from .joint import quaternion_rotation, unit_quaternion


def _orientation(model, i):
    """(q index, v index) of body i's orientation quaternion and angular rows (a free flyer's after its
    position, a spherical joint's at its start), or None for a 1-dof joint."""
    kind, iq, iv = model.joint_type[i], model.idx_q[i], model.idx_v[i]
    if kind == "free_flyer":
        return iq + 3, iv + 3
    if kind == "spherical":
        return iq, iv
    return None


def configuration_rate(model, q, v):
    """qdot (nq scalars) of q (nq scalars), v (nv scalars)."""
    qdot = [0.0] * model.nq
    for i in range(model.n_bodies()):
        iq, iv, at = model.idx_q[i], model.idx_v[i], _orientation(model, i)
        if at is None:
            qdot[iq] = v[iv]
            continue
        k, kv = at
        if model.joint_type[i] == "free_flyer":
            qdot[iq : iq + 3] = al.matvec(quaternion_rotation(q[k : k + 4]), tuple(v[iv : iv + 3]))  # R v
        x, y, z, w = q[k : k + 4]
        u, om = (x, y, z), tuple(v[kv : kv + 3])
        qdot[k : k + 3] = [al.mul(0.5, c) for c in al.vadd(al.vscale(w, om), al.cross(u, om))]  # Q (x) w / 2
        qdot[k + 3] = al.mul(-0.5, al.dot(u, om))
    return qdot


def _product(a, b):
    """a (x) b of quaternions [x, y, z, w]."""
    av, aw, bv, bw = tuple(a[:3]), a[3], tuple(b[:3]), b[3]
    vec = al.vadd(al.vadd(al.vscale(aw, bv), al.vscale(bw, av)), al.cross(av, bv))
    return (*vec, al.sub(al.mul(aw, bw), al.dot(av, bv)))


def rotation_exp(w):
    """exp(w): the unit quaternion [x, y, z, w] of the rotation vector w (3 scalars) [rad], |w| < 1e154
    (|w|^2 is formed; the C++ twin takes a norm that cannot overflow)."""
    angle2 = al.dot(w, w)
    # sin(angle / 2) / angle, by its Taylor series near 0 (as integrate.cpp)
    s = al.below(angle2, 1e-8, lambda: 0.5 - angle2 / 48.0, lambda: al.sin(0.5 * al.sqrt(angle2)) / al.sqrt(angle2))
    c = al.below(angle2, 1e-8, lambda: 1.0 - angle2 / 8.0, lambda: al.cos(0.5 * al.sqrt(angle2)))
    return (*al.vscale(s, tuple(w)), c)


def rotation_log(quat):
    """log(Q): the rotation vector of the unit quaternion Q = [x, y, z, w], the shorter way (angle <= pi)."""
    sign = al.below(quat[3], 0.0, lambda: -1.0, lambda: 1.0)  # (Q and -Q are one rotation)
    u, w = al.vscale(sign, tuple(quat[:3])), al.mul(sign, quat[3])
    s2 = al.dot(u, u)
    # angle = 2 atan2(s, w), and angle / s = 2 / w (1 - s^2 / (3 w^2) + ...) as s -> 0
    scale = al.below(s2, 1e-16, lambda: 2.0 / w, lambda: 2.0 * al.atan2(al.sqrt(s2), w) / al.sqrt(s2))
    return al.vscale(scale, u)


def integrate_configuration(model, q, d):
    """q (+) d (nq scalars) of q (nq scalars) and the tangent d (nv scalars): q_k + d_k on a joint; a free
    flyer p + R d_lin, Q (x) exp(d_ang) (d in the base frame); a spherical joint Q (x) exp(d)."""
    out = list(q)
    for i in range(model.n_bodies()):
        iq, iv, at = model.idx_q[i], model.idx_v[i], _orientation(model, i)
        if at is None:
            out[iq] = al.add(q[iq], d[iv])
            continue
        k, kv = at
        if model.joint_type[i] == "free_flyer":
            out[iq : iq + 3] = al.vadd(tuple(q[iq : iq + 3]), al.matvec(quaternion_rotation(q[k : k + 4]),
                                                                         tuple(d[iv : iv + 3])))
        out[k : k + 4] = _product(unit_quaternion(q[k : k + 4]), rotation_exp(d[kv : kv + 3]))
    return out


def difference_configuration(model, q0, q1):
    """The tangent d (nv scalars) with q0 (+) d = q1: q1_k - q0_k on a joint; a free flyer
    d_lin = R0^T (p1 - p0), d_ang = log(conj(Q0) (x) Q1); a spherical joint log(conj(Q0) (x) Q1)."""
    d = [0.0] * model.nv
    for i in range(model.n_bodies()):
        iq, iv, at = model.idx_q[i], model.idx_v[i], _orientation(model, i)
        if at is None:
            d[iv] = al.sub(q1[iq], q0[iq])
            continue
        k, kv = at
        if model.joint_type[i] == "free_flyer":
            d[iv : iv + 3] = al.tmatvec(quaternion_rotation(q0[k : k + 4]),
                                        al.vsub(tuple(q1[iq : iq + 3]), tuple(q0[iq : iq + 3])))
        Q0 = unit_quaternion(q0[k : k + 4])
        conj = (al.neg(Q0[0]), al.neg(Q0[1]), al.neg(Q0[2]), Q0[3])
        d[kv : kv + 3] = rotation_log(_product(conj, unit_quaternion(q1[k : k + 4])))
    return d
