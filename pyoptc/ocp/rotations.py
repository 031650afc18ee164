"""Rotations as arithmetic that runs on numpy arrays and on CasADi symbols alike: the cross product,
unit quaternions [x, y, z, w] (Hamilton product, exponential and logarithm, rotation matrix), slerp.

A leaf of :mod:`pyoptc.ocp`: it must not import anything else of the package, and knows no robot,
problem or discretization (the floating base, :mod:`pyoptc.ocp.floating_base`, and the methods' Lie-group step,
:mod:`pyoptc.ocp.methods`, are built on it). Quaternions follow the C++ core's order [qx qy qz qw].
"""
from __future__ import annotations

import casadi as cs
import numpy as np

_SMALL = 1e-8  # Theta^2 below which Exp uses its Taylor series (error < 1e-26)


def is_symbolic(x) -> bool:
    """True for CasADi values (SX, MX, DM), False for numpy arrays and numbers."""
    return isinstance(x, (cs.SX, cs.MX, cs.DM))


def _parts(x, n: int) -> list:
    """The n components of x: a CasADi column (n,) or a numpy array (..., n)."""
    return [x[i] for i in range(n)] if is_symbolic(x) else [x[..., i] for i in range(n)]


def _stack(parts, symbolic: bool):
    return cs.vertcat(*parts) if symbolic else np.stack(np.broadcast_arrays(*parts), axis=-1)


def _where(condition, a, b, symbolic: bool):
    return cs.if_else(condition, a, b) if symbolic else np.where(condition, a, b)


def cross(a, b):
    """a x b for (3,) CasADi columns or (..., 3) numpy arrays."""
    symbolic = is_symbolic(a) or is_symbolic(b)
    (a1, a2, a3), (b1, b2, b3) = _parts(a, 3), _parts(b, 3)
    return _stack([a2 * b3 - a3 * b2, a3 * b1 - a1 * b3, a1 * b2 - a2 * b1], symbolic)


def quaternion_multiply(p, q):
    """Hamilton product p (x) q of quaternions [x, y, z, w] (the rotation R(p) R(q))."""
    symbolic = is_symbolic(p) or is_symbolic(q)
    (px, py, pz, pw), (qx, qy, qz, qw) = _parts(p, 4), _parts(q, 4)
    return _stack([pw * qx + px * qw + py * qz - pz * qy,
                   pw * qy - px * qz + py * qw + pz * qx,
                   pw * qz + px * qy - py * qx + pz * qw,
                   pw * qw - px * qx - py * qy - pz * qz], symbolic)


def quaternion_exp(theta):
    """Unit quaternion [x, y, z, w] of the rotation vector theta (3,) [rad]:
    [sin(|theta|/2) theta / |theta|, cos(|theta|/2)] (Lynch & Park, Modern Robotics, 3.2.3.3), with the
    Taylor series below |theta|^2 = 1e-8 so that it is smooth (and differentiable) at theta = 0."""
    symbolic = is_symbolic(theta)
    t = _parts(theta, 3)
    x = t[0] * t[0] + t[1] * t[1] + t[2] * t[2]
    small = x < _SMALL
    safe = _where(small, 1.0, x, symbolic)  # the branch not taken stays finite (no 0/0 in its derivative)
    angle = (cs.sqrt if symbolic else np.sqrt)(safe)
    sin, cos = (cs.sin, cs.cos) if symbolic else (np.sin, np.cos)
    s = _where(small, 0.5 - x / 48.0 + x * x / 3840.0, sin(0.5 * angle) / angle, symbolic)  # sin(a/2) / a
    c = _where(small, 1.0 - x / 8.0 + x * x / 384.0, cos(0.5 * angle), symbolic)
    return _stack([s * t[0], s * t[1], s * t[2], c], symbolic)


def quaternion_rotation(quat):
    """Rotation matrix of a unit quaternion [x, y, z, w]: (3, 3) CasADi, or (..., 3, 3) numpy."""
    symbolic = is_symbolic(quat)
    x, y, z, w = _parts(quat, 4)
    rows = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    if symbolic:
        return cs.vertcat(*[cs.horzcat(*row) for row in rows])
    return np.stack([np.stack(np.broadcast_arrays(*row), axis=-1) for row in rows], axis=-2)


def slerp(q0, q1, s):
    """Spherical linear interpolation of unit quaternions (numpy, (4,)) at s in [0, 1] (array (k,)):
    (k, 4), along the shorter arc."""
    q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
    if q0 @ q1 < 0:
        q1 = -q1
    angle = np.arccos(np.clip(q0 @ q1, -1.0, 1.0))
    s = np.asarray(s, float)[:, None]
    if angle < 1e-9:
        out = (1 - s) * q0 + s * q1
    else:
        out = (np.sin((1 - s) * angle) * q0 + np.sin(s * angle) * q1) / np.sin(angle)
    return out / np.linalg.norm(out, axis=1, keepdims=True)


def quaternion_angle(q0, q1):
    """Rotation angle [rad] between unit quaternions (numpy, (..., 4))."""
    d = np.abs(np.sum(np.asarray(q0) * np.asarray(q1), axis=-1)) / (
        np.linalg.norm(q0, axis=-1) * np.linalg.norm(q1, axis=-1))
    return 2.0 * np.arccos(np.clip(d, -1.0, 1.0))


def quaternion_log(quat) -> np.ndarray:
    """Rotation vector (3,) [rad] of a unit quaternion [x, y, z, w] (numpy), angle in [0, pi]: 2 atan2(|u|, w)
    u / |u| for the quaternion [u, w] with w >= 0 (2 u below |u| = 1e-12); (..., 3) of quaternions (..., 4)."""
    quat = np.asarray(quat, dtype=float)
    quat = np.where(quat[..., 3:] < 0, -quat, quat)
    u, w = quat[..., :3], quat[..., 3:]
    s = np.sqrt(np.sum(u * u, axis=-1, keepdims=True))
    angle = 2.0 * np.arctan2(s, w)
    return u * np.where(s > 1e-12, angle / np.where(s > 1e-12, s, 1.0), 2.0)


def quaternion_conjugate(quat) -> np.ndarray:
    quat = np.asarray(quat, dtype=float)
    return np.concatenate([-quat[..., :3], quat[..., 3:]], axis=-1)
