"""The floating base in collocation: a Lie-group step for the orientation, plain collocation for the rest.

A floating-base configuration is q = [p (3) [m], quaternion [qx qy qz qw] (4), joints] with the
velocity v = [v_lin (3) [m/s], w (3) [rad/s], joint rates], v_lin and w in the base frame (as
in the C++ core). The configuration is integrated on SO(3) x R^3 x R^nj:

- the base position p (world) and the joints are ordinary states with rates
  dp/dt = R(quaternion) v_lin and dq_j/dt = v_j, so the collocation defects of
  :mod:`pyoptc.ocp.collocation` apply to them unchanged (order 2 trapezoidal, 4 Hermite-Simpson);
- the orientation takes a Lie-group step from the start of each interval,
  quat(s) = quat_k (x) Exp(Theta(s)), Theta(s) in R^3 the rotation vector in the base frame: its
  derivative is the body rate w up to the commutator of the Magnus expansion
  (dTheta/dt = w + Theta x w / 2 + O(|Theta|^2 |w|); Iserles & Norsett, "On the solution of linear
  differential equations in Lie groups", Phil. Trans. R. Soc. A 357, 1999), so Theta is w's
  collocation polynomial integrated from Theta_k = 0, plus for Hermite-Simpson the
  fourth-order Magnus commutator term (s h)^2 / 12 w_k x w(s) (Blanes, Casas & Ros,
  "Improved high order integrators based on the Magnus expansion", BIT 40, 2000):

      trapezoidal:     Theta(1) = h/2 (w_k + w_{k+1})                                   (order 2)
      Hermite-Simpson: Theta(1) = h/6 (w_k + 4 w_m + w_{k+1}) + h^2/12 w_k x w_{k+1},
                       Theta(1/2) = Theta_lin(1) / 2 + h/8 (w_k - w_{k+1}) + h^2/48 w_k x w_m (order 4)

  and the knots' (and midpoints') quaternions are constrained to quat_k (x) Exp(Theta).

Why this and not the quaternion kinematics dq/dt = q (x) (w, 0) / 2 with a unit-norm constraint:
the exponential maps unit quaternions to unit quaternions, so the knot quaternions are unit
exactly wherever the defects hold (no extra constraint, which together with 4 kinematic defects
would over-determine the 3 rotational degrees of freedom and make the discrete problem
infeasible), and the orders of the Euclidean methods are kept (tests/test_ocp_legged.py measures
them). The same formulas on numpy arrays sample and verify a solution (:func:`sample_configuration`).
"""
from __future__ import annotations

import casadi as cs
import numpy as np

from . import collocation as col
from .spec import HERMITE_SIMPSON

# --------------------------------------------------------------------------- arithmetic on numpy or CasADi

_SMALL = 1e-8  # Theta^2 below which Exp uses its Taylor series (error < 1e-26)


def _symbolic(x) -> bool:
    return isinstance(x, (cs.SX, cs.MX, cs.DM))


def _parts(x, n: int) -> list:
    """The n components of x: a CasADi column (n,) or a numpy array (..., n)."""
    return [x[i] for i in range(n)] if _symbolic(x) else [x[..., i] for i in range(n)]


def _stack(parts, symbolic: bool):
    return cs.vertcat(*parts) if symbolic else np.stack(np.broadcast_arrays(*parts), axis=-1)


def _where(condition, a, b, symbolic: bool):
    return cs.if_else(condition, a, b) if symbolic else np.where(condition, a, b)


def cross(a, b):
    """a x b for (3,) CasADi columns or (..., 3) numpy arrays."""
    symbolic = _symbolic(a) or _symbolic(b)
    (a1, a2, a3), (b1, b2, b3) = _parts(a, 3), _parts(b, 3)
    return _stack([a2 * b3 - a3 * b2, a3 * b1 - a1 * b3, a1 * b2 - a2 * b1], symbolic)


def quaternion_multiply(p, q):
    """Hamilton product p (x) q of quaternions [x, y, z, w] (the rotation R(p) R(q))."""
    symbolic = _symbolic(p) or _symbolic(q)
    (px, py, pz, pw), (qx, qy, qz, qw) = _parts(p, 4), _parts(q, 4)
    return _stack([pw * qx + px * qw + py * qz - pz * qy,
                   pw * qy - px * qz + py * qw + pz * qx,
                   pw * qz + px * qy - py * qx + pz * qw,
                   pw * qw - px * qx - py * qy - pz * qz], symbolic)


def quaternion_exp(theta):
    """Unit quaternion [x, y, z, w] of the rotation vector theta (3,) [rad]:
    [sin(|theta|/2) theta / |theta|, cos(|theta|/2)] (Lynch & Park, Modern Robotics, 3.2.3.3), with the
    Taylor series below |theta|^2 = 1e-8 so that it is smooth (and differentiable) at theta = 0."""
    symbolic = _symbolic(theta)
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
    symbolic = _symbolic(quat)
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


# --------------------------------------------------------------------------- the configuration layout


class Layout:
    """Where the parts of q (nq,) and v (nv,) are: a fixed base (q and v alike, nq == nv) or a floating
    one (q = [p, quaternion, joints], v = [v_lin, w, joints])."""

    def __init__(self, nq: int, nv: int, floating: bool):
        self.nq, self.nv, self.floating = int(nq), int(nv), bool(floating)
        if floating and nq != nv + 1:
            raise ValueError(f"a floating base has nq = nv + 1, got nq = {nq}, nv = {nv}")
        #: indices of q integrated as ordinary states (all but the quaternion)
        self.euclidean = np.r_[0:3, 7:nq] if floating else np.arange(nq)
        self.quaternion = np.arange(3, 7) if floating else np.arange(0)

    def euclidean_rate(self, q, v):
        """d/dt of q[euclidean]: [R(quaternion) v_lin, v_joints] (floating) or v (fixed); numpy (..., n) or CasADi."""
        if not self.floating:
            return v
        symbolic = _symbolic(q) or _symbolic(v)
        quat = q[3:7] if symbolic else q[..., 3:7]
        R = quaternion_rotation(quat)
        if symbolic:
            return cs.vertcat(cs.mtimes(R, v[0:3]), v[6:])
        return np.concatenate([np.einsum("...ij,...j->...i", R, v[..., 0:3]), v[..., 6:]], axis=-1)

    def configuration_rate(self, q, v):
        """dq/dt (nq,) (CasADi): [R v_lin, quat (x) (w, 0) / 2, v_joints] (floating) or v (fixed)."""
        if not self.floating:
            return v
        quat_rate = 0.5 * quaternion_multiply(q[3:7], cs.vertcat(v[3:6], 0.0))
        return self.assemble(self.euclidean_rate(q, v), quat_rate)

    def angular(self, v):
        return v[3:6] if _symbolic(v) else v[..., 3:6]

    def assemble(self, euclidean, quaternion):
        """q-ordered vector from its Euclidean part and its quaternion part (CasADi)."""
        if not self.floating:
            return euclidean
        return cs.vertcat(euclidean[0:3], quaternion, euclidean[3:])


def rotation_increment(method: str, s, w_k, a_k, w_m, w_k1, a_k1, w_s, h, slack=None):
    """Theta(s) (3,): the base rotation vector from the start of the interval to normalized time s
    (module docstring), from the body rates w and their rates a (the angular rows of v and a) at the
    knots, w_m at the midpoint (Hermite-Simpson) and w_s = w(s). numpy (..., 3) or CasADi.

    slack (3,) or None: Hermite-Simpson only, added to w_m in the Simpson quadrature Theta_lin(1) (not in
    the commutator): the angular rows of the contacts' velocity slack (pyoptc.ocp.transcription, DIRCON)."""
    if method == HERMITE_SIMPSON:
        w_quadrature = w_m if slack is None else w_m + slack
        total = h / 6.0 * (w_k + 4.0 * w_quadrature + w_k1)  # Simpson: Theta_lin(1)
    else:
        total = 0.5 * h * (w_k + w_k1)
    linear = col.state_at(method, s, 0.0 * w_k, w_k, w_m, total, w_k1, h)
    if method != HERMITE_SIMPSON:
        return linear
    return linear + (s * h) ** 2 / 12.0 * cross(w_k, w_s)


def rotation_defects(layout: Layout, method: str, q_k, v_k, a_k, q_m, v_m, q_k1, v_k1, a_k1, h, slack=None):
    """(midpoint defect or None, knot defect) of the quaternion: quat - quat_k (x) Exp(Theta) (4,) each;
    slack (nv,) or None: the velocity slack at the midpoint (see rotation_increment)."""
    W = layout.angular
    quat = lambda q: q[3:7]  # noqa: E731
    w_slack = None if slack is None else W(slack)
    end = rotation_increment(method, 1.0, W(v_k), W(a_k), None if v_m is None else W(v_m), W(v_k1), W(a_k1),
                             W(v_k1), h, w_slack)
    knot = quat(q_k1) - quaternion_multiply(quat(q_k), quaternion_exp(end))
    if q_m is None:
        return None, knot
    mid = rotation_increment(method, 0.5, W(v_k), W(a_k), W(v_m), W(v_k1), W(a_k1), W(v_m), h, w_slack)
    return quat(q_m) - quaternion_multiply(quat(q_k), quaternion_exp(mid)), knot


def sample_configuration(layout: Layout, method: str, s, q_k, v_k, a_k, v_m, a_m, q_k1, v_k1, a_k1, w_s, h,
                         slack=None):
    """q at normalized times s (k, 1) of the intervals' collocation interpolation (numpy (k, nq) arrays
    of the values at each sample's interval start/end): the Euclidean part on its polynomial with
    rates euclidean_rate, the quaternion by the Lie-group step to w_s = w(s) (k, 3); slack (k, nv) or
    None: the midpoint velocity slack of each sample's interval (see rotation_increment)."""
    E = layout.euclidean
    f_k, f_k1 = layout.euclidean_rate(q_k, v_k), layout.euclidean_rate(q_k1, v_k1)
    out = np.empty_like(q_k)
    out[:, E] = col.state_at(method, s, q_k[:, E], f_k, None, q_k1[:, E], f_k1, h)
    if layout.floating:
        W = layout.angular
        theta = rotation_increment(method, s, W(v_k), W(a_k), None if v_m is None else W(v_m), W(v_k1), W(a_k1),
                                   w_s, h, None if slack is None else W(slack))
        out[:, 3:7] = quaternion_multiply(q_k[:, 3:7], quaternion_exp(theta))
    return out


#: Names of the base coordinates of q and of v (the joints follow).
BASE_Q_NAMES = ("base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw")
BASE_V_NAMES = ("base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz")


def coordinate_names(joint_names, floating: bool) -> tuple[list[str], list[str]]:
    """(names of q's entries, names of v's entries): the joints, after the base coordinates if floating."""
    joints = list(joint_names)
    if not floating:
        return joints, joints
    return list(BASE_Q_NAMES) + joints, list(BASE_V_NAMES) + joints


def quaternion_log(quat) -> np.ndarray:
    """Rotation vector (3,) [rad] of a unit quaternion [x, y, z, w] (numpy), angle in [0, pi]."""
    quat = np.asarray(quat, dtype=float)
    quat = -quat if quat[3] < 0 else quat
    s = np.linalg.norm(quat[:3])
    angle = 2.0 * np.arctan2(s, quat[3])
    return quat[:3] * (angle / s if s > 1e-12 else 2.0)


def quaternion_conjugate(quat) -> np.ndarray:
    quat = np.asarray(quat, dtype=float)
    return np.concatenate([-quat[..., :3], quat[..., 3:]], axis=-1)


def interpolate_configurations(layout: Layout, fractions, configurations, s, T: float):
    """The default guess through anchors (fractions (m,), configurations (m, nq)) at times s * T (s (k,)):
    q (k, nq), piecewise linear (the quaternion by slerp) and v (k, nv), its rate on each piece (the base's
    linear velocity in the base frame, its angular velocity constant: Log(quat_a^-1 quat_b) / duration)."""
    fr, qs = np.asarray(fractions, float), np.asarray(configurations, float)
    piece = np.clip(np.searchsorted(fr, s, side="right") - 1, 0, len(fr) - 2)
    duration = np.maximum(np.diff(fr), 1e-12) * T
    local = np.clip((s - fr[piece]) / np.maximum(np.diff(fr)[piece], 1e-12), 0.0, 1.0)
    E = layout.euclidean
    q = np.empty((len(s), layout.nq))
    q[:, E] = qs[piece][:, E] + local[:, None] * (qs[piece + 1][:, E] - qs[piece][:, E])
    rate = (qs[piece + 1][:, E] - qs[piece][:, E]) / duration[piece][:, None]
    if not layout.floating:
        return q, rate
    v = np.empty((len(s), layout.nv))
    for i, (j, u) in enumerate(zip(piece, local)):
        q[i, 3:7] = slerp(qs[j, 3:7], qs[j + 1, 3:7], [u])[0]
        b = qs[j + 1, 3:7] if qs[j, 3:7] @ qs[j + 1, 3:7] >= 0 else -qs[j + 1, 3:7]
        v[i, 3:6] = quaternion_log(quaternion_multiply(quaternion_conjugate(qs[j, 3:7]), b)) / duration[j]
    R = quaternion_rotation(q[:, 3:7])
    v[:, 0:3] = np.einsum("kji,kj->ki", R, rate[:, 0:3])  # R^T dp/dt: the base frame
    v[:, 6:] = rate[:, 3:]
    return q, v
