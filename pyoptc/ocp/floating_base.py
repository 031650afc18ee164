"""The floating base in collocation: a Lie-group step for the orientation, plain collocation for the rest.

A floating-base configuration is q = [p (3) [m], quaternion [qx qy qz qw] (4), joints] with the
velocity v = [v_lin (3) [m/s], w (3) [rad/s], joint rates], v_lin and w in the base frame (as
in the C++ core). The configuration is integrated on SO(3) x R^3 x R^nj:

- the base position p (world) and the joints are ordinary states with rates
  dp/dt = R(quaternion) v_lin and dq_j/dt = v_j, so the collocation defects of
  the methods (:mod:`pyoptc.ocp.methods`) apply to them unchanged (order 2 trapezoidal, 4 Hermite-Simpson);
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
infeasible), and the orders of the Euclidean methods are kept (tests/ocp/test_floating_base.py measures
them). The same formulas on numpy arrays sample and verify a solution (:meth:`Layout.sample_configuration`).

Theta(s) itself is the method's (:meth:`pyoptc.ocp.methods.Discretization.rotation_increment`): this module
composes it with the quaternion arithmetic of :mod:`pyoptc.ocp.rotations`; it must not import the problem,
the transcription, the solution or a particular method.
"""
from __future__ import annotations

import casadi as cs
import numpy as np

from .rotations import (is_symbolic, quaternion_conjugate, quaternion_exp, quaternion_log, quaternion_multiply,
                        quaternion_rotation, slerp)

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
        symbolic = is_symbolic(q) or is_symbolic(v)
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
        return v[3:6] if is_symbolic(v) else v[..., 3:6]

    def assemble(self, euclidean, quaternion):
        """q-ordered vector from its Euclidean part and its quaternion part (CasADi)."""
        if not self.floating:
            return euclidean
        return cs.vertcat(euclidean[0:3], quaternion, euclidean[3:])

    def sample_configuration(self, method, s, q: list, v: list, v_s, h, slack=None):
        """q at normalized times s (k, 1) of the intervals' interpolation (numpy), from the values q, v at
        each sample's interval points (lists of (k, nq), (k, nv) arrays, see Discretization.interval_values)
        and the sampled v_s = v(s) (k, nv): the Euclidean part on the method's polynomial with rates
        euclidean_rate, the quaternion by the Lie-group step to w(s); slack (k, nv) or None: the contacts'
        velocity slack of each sample's interval (see Discretization.rotation_increment)."""
        if not self.floating:
            return method.state_at(s, q, v, h)
        E, W = self.euclidean, self.angular
        out = np.empty_like(q[0])
        out[:, E] = method.state_at(s, [qj[:, E] for qj in q], [self.euclidean_rate(qj, vj) for qj, vj in zip(q, v)], h)
        theta = method.rotation_increment(s, [W(vj) for vj in v], W(v_s), h, None if slack is None else W(slack))
        out[:, 3:7] = quaternion_multiply(q[0][:, 3:7], quaternion_exp(theta))
        return out


def rotation_defects(method, layout: Layout, q: list, v: list, h, slack=None) -> list:
    """The quaternion's defects of one interval (CasADi), one per point after the first (as the method's
    defects): quat_j - quat_k (x) Exp(Theta(s_j)), Theta from the body rates at the interval's points (q, v:
    lists over them) and w(s_j) = w_j; slack (nv,) or None: the velocity slack of the interval (see
    Discretization.rotation_increment)."""
    W = layout.angular
    w = [W(vj) for vj in v]
    w_slack = None if slack is None else W(slack)
    ends = [s for _, s in method.interior] + [1.0]
    return [qj[3:7] - quaternion_multiply(q[0][3:7], quaternion_exp(method.rotation_increment(s, w, W(vj), h, w_slack)))
            for s, qj, vj in zip(ends, q[1:], v[1:])]


#: Names of the base coordinates of q and of v (the joints follow).
BASE_Q_NAMES = ("base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw")
BASE_V_NAMES = ("base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz")


def coordinate_names(joint_names, floating: bool) -> tuple[list[str], list[str]]:
    """(names of q's entries, names of v's entries): the joints, after the base coordinates if floating."""
    joints = list(joint_names)
    if not floating:
        return joints, joints
    return list(BASE_Q_NAMES) + joints, list(BASE_V_NAMES) + joints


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
