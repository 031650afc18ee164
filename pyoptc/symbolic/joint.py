"""Joint models: XJ(q) and vJ = S qd for each joint type (twin of cpp/include/pyoptc/joint.hpp). It
builds expressions only and must not call the C++ core.

q, qd are sequences of scalars (casadi.SX 1x1 or floats), indexed like the C++ vectors.
"""

from __future__ import annotations

import casadi as cs

from . import algebra as al
from .spatial import Motion, Transform, compose


def joint_transform(model, i, q):
    """XJ: joint frame -> body frame of body i at configuration q (a Transform)."""
    iq = model.idx_q[i]
    kind = model.joint_type[i]
    if kind == "revolute":
        # E = rot(axis, q)^T = c 1 - s [u]x + (1 - c) u u^T
        u = model.axis[i]
        s, c = cs.sin(q[iq]), cs.cos(q[iq])
        k = _coordinate_axis(u)
        if k is not None:  # u = +-e_k: c and +-s placed directly, 1 on the axis
            E = [[0.0] * 3 for _ in range(3)]
            for a in range(3):
                E[a][a] = 1.0 if a == k else c
            su = al.vscale(s, u)
            E[(k + 1) % 3][(k + 2) % 3] = su[k]
            E[(k + 2) % 3][(k + 1) % 3] = al.neg(su[k])
            return Transform(E, al.ZERO3)
        ux, omc = al.skew(u), 1.0 - c
        E = tuple(
            tuple(al.add(al.sub(al.mul(omc, u[a] * u[b]), al.mul(s, ux[a][b])), c if a == b else 0.0) for b in range(3))
            for a in range(3)
        )
        return Transform(E, al.ZERO3)
    if kind == "prismatic":
        return Transform(al.IDENTITY3, al.vscale(q[iq], model.axis[i]))
    if kind == "free_flyer":
        # q = [x y z qx qy qz qw]: base position and orientation in the world.
        return Transform.from_pose(quaternion_rotation(q[iq + 3 : iq + 7]), tuple(q[iq : iq + 3]))
    if kind == "spherical":
        # q = [qx qy qz qw]: the body's orientation in the joint frame, E = R^T
        return Transform.from_pose(quaternion_rotation(q[iq : iq + 4]), al.ZERO3)
    raise ValueError(f"unknown joint type '{kind}' of body {i}")


def joint_placement(model, i, q):
    """Xup = XJ(q_i) Xtree_i: parent body frame -> body i at configuration q.

    A Transform, or a Product applying Xtree then XJ when that costs fewer operations (see
    spatial.compose): e.g. XJ about a coordinate axis after a general numeric Xtree rotation."""
    return compose(joint_transform(model, i, q), model.Xtree[i])


def scaled_quaternion(quat):
    """The quaternion [x, y, z, w] divided by its largest entry (|q|^2 of the result is in [1, 4])."""
    if all(al.is_number(c) for c in quat):
        big = max(abs(c) for c in quat)
        return tuple(c / big for c in quat) if big > 0.0 else tuple(quat)
    big = cs.fmax(cs.fmax(cs.fabs(quat[0]), cs.fabs(quat[1])), cs.fmax(cs.fabs(quat[2]), cs.fabs(quat[3])))
    return tuple(c / big for c in quat)


def unit_quaternion(quat):
    """The quaternion [x, y, z, w] of length 1 (as joint.hpp:unit_quaternion: scaled first)."""
    x = scaled_quaternion(quat)
    n = al.sqrt(al.dot(x, x))
    return tuple(al.div(c, n) for c in x)


def quaternion_rotation(quat):
    """Rotation matrix of the quaternion [x, y, z, w], normalized (as joint.hpp:unit_quaternion):
    the unit-quaternion formula with 2 replaced by 2 / |q|^2 (no square root), after dividing q
    by its largest entry so that |q|^2 neither overflows (entries > 1e154) nor underflows. R is
    homogeneous of degree 0 in q, so the division changes neither R nor its derivatives."""
    x, y, z, w = scaled_quaternion(quat)
    s = 2.0 / (x * x + y * y + z * z + w * w)
    xs, ys, zs = x * s, y * s, z * s
    wx, wy, wz = w * xs, w * ys, w * zs
    xx, xy, xz = x * xs, x * ys, x * zs
    yy, yz, zz = y * ys, y * zs, z * zs
    return (
        (1.0 - (yy + zz), xy - wz, xz + wy),
        (xy + wz, 1.0 - (xx + zz), yz - wx),
        (xz - wy, yz + wx, 1.0 - (xx + yy)),
    )


def joint_velocity(model, i, qd):
    """vJ = S qd (Motion) for the coordinates of body i."""
    vJ = Motion.Zero()
    for k in range(model.idx_v[i], model.idx_v[i] + model.nv_joint[i]):
        vJ = vJ + model.S[k] * qd[k]
    return vJ


def _coordinate_axis(u):
    """k if u = +-e_k exactly, else None."""
    nonzero = [k for k in range(3) if u[k] != 0.0]
    if len(nonzero) == 1 and abs(u[nonzero[0]]) == 1.0:
        return nonzero[0]
    return None


def joint_velocity_product(wp, vJ):
    """Velocity-product (Coriolis) acceleration added by the joint motion vJ, classical form:
    ((E w_p) x wJ, (2 E w_p + wJ) x vJ_lin) with E w_p the parent's angular velocity in body
    coordinates (so that w = E w_p + wJ). Zero for a revolute joint's linear part."""
    return Motion(al.cross(wp, vJ.w), al.cross(al.vadd(al.vadd(wp, wp), vJ.w), vJ.v))
