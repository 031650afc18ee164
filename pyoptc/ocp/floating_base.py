"""The floating base (and ball joints) in collocation: a Lie-group step for each orientation, plain
collocation for the rest.

A floating-base configuration is q = [p (3) [m], quaternion [qx qy qz qw] (4), joints] with the
velocity v = [v_lin (3) [m/s], w (3) [rad/s], joint rates], v_lin and w in the base frame (as
in the C++ core); a ball joint has a quaternion in q and the child's angular velocity (its frame)
in v, integrated exactly as the base's orientation below. The configuration is integrated on
SO(3)^k x R^3 x R^nj:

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
    """Where the parts of q (nq,) and v (nv,) are: the unit quaternions (a floating base's orientation at
    q[3:7], each ball joint's; 4 entries of q, 3 of v: the angular velocity in the child's frame) and the
    Euclidean rest (the base position, 1-dof joints), integrated as ordinary states. quaternions: the q
    index of each ball joint's quaternion (the floating base's is added)."""

    def __init__(self, nq: int, nv: int, floating: bool, quaternions=()):
        self.nq, self.nv, self.floating = int(nq), int(nv), bool(floating)
        starts = sorted({int(k) for k in quaternions} | ({3} if floating else set()))
        if nq != nv + len(starts):
            raise ValueError(f"{len(starts)} unit quaternion(s) need nq = nv + {len(starts)}, got nq = {nq}, nv = {nv}")
        #: (q index, v index) of each quaternion and its angular velocity: each earlier quaternion has one
        #: entry more in q than its rates in v
        self.rotations = [(k, k - b) for b, k in enumerate(starts)]
        blocks = lambda n, m: np.concatenate([np.arange(k[m], k[m] + n) for k in self.rotations]) \
            if self.rotations else np.arange(0)
        self.quaternion, self.angular_v = blocks(4, 0), blocks(3, 1)
        #: indices of q integrated as ordinary states, and of the v entries that are their rates (a floating
        #: base's first three: its linear velocity in the base frame, rotated)
        self.euclidean = np.setdiff1d(np.arange(nq), self.quaternion)
        self.euclidean_v = np.setdiff1d(np.arange(nv), self.angular_v)
        self._order = np.argsort(np.r_[self.euclidean, self.quaternion]).tolist()

    def deviation(self, q, q_ref):
        """q's deviation from q_ref in the tangent space (nv,) (CasADi), in pyoptc.difference(q_ref, q)'s order:
        1-dof coordinates q - q_ref, a floating base's position R_ref^T (p - p_ref), each rotation
        2 vec(quat_ref^-1 (x) quat): 2 sin(angle / 2) axis, the rotation vector to third order in the angle,
        smooth, its squared norm 2 (1 - cos angle); either sign of a quaternion flips the block's sign only (a
        turn beyond pi, as pyoptc.difference measures it, too), which squares per axis do not see."""
        e = [None] * self.nv
        for i, j in self.rotations:
            r = q_ref[i:i + 4]
            vec = 2 * quaternion_multiply(cs.vertcat(-r[0:3], r[3]), q[i:i + 4])[0:3]
            for a in range(3):
                e[j + a] = vec[a]
        if self.floating:
            lin = cs.mtimes(quaternion_rotation(q_ref[3:7]).T, q[0:3] - q_ref[0:3])
            for a in range(3):
                e[a] = lin[a]
        for i, j in zip(self.euclidean, self.euclidean_v):
            if e[j] is None:
                e[j] = q[int(i)] - q_ref[int(i)]
        return cs.vertcat(*e)

    def euclidean_rate(self, q, v):
        """d/dt of q[euclidean]: [R(quaternion) v_lin, the other rates] (floating) or v[euclidean_v]; numpy
        (..., n) or CasADi."""
        if not self.rotations:
            return v
        symbolic = is_symbolic(q) or is_symbolic(v)
        Ev = self.euclidean_v.tolist()
        if not self.floating:
            return v[Ev] if symbolic else v[..., Ev]
        quat = q[3:7] if symbolic else q[..., 3:7]
        R = quaternion_rotation(quat)
        if symbolic:
            return cs.vertcat(cs.mtimes(R, v[0:3]), v[Ev[3:]])
        return np.concatenate([np.einsum("...ij,...j->...i", R, v[..., 0:3]), v[..., Ev[3:]]], axis=-1)

    def configuration_rate(self, q, v):
        """dq/dt (nq,) (CasADi): the Euclidean rates and each quaternion's quat (x) (w, 0) / 2."""
        if not self.rotations:
            return v
        rates = [0.5 * quaternion_multiply(q[i:i + 4], cs.vertcat(v[j:j + 3], 0.0)) for i, j in self.rotations]
        return self.assemble(self.euclidean_rate(q, v), cs.vertcat(*rates))

    def angular(self, v, j: int):
        """The angular velocity (3,) of the quaternion that starts at v index j (numpy (..., nv) or CasADi)."""
        return v[j:j + 3] if is_symbolic(v) else v[..., j:j + 3]

    def quaternion_of(self, q, i: int):
        """The quaternion (4,) that starts at q index i (numpy (..., nq) or CasADi)."""
        return q[i:i + 4] if is_symbolic(q) else q[..., i:i + 4]

    def assemble(self, euclidean, quaternion):
        """q-ordered vector from its Euclidean part and its quaternions (in self.quaternion's order; CasADi)."""
        if not self.rotations:
            return euclidean
        return cs.vertcat(euclidean, quaternion)[self._order]

    def sample_configuration(self, method, s, q: list, v: list, v_s, h, slack=None):
        """q at normalized times s (k, 1) of the intervals' interpolation (numpy), from the values q, v at
        each sample's interval points (lists of (k, nq), (k, nv) arrays, see Discretization.interval_values)
        and the sampled v_s = v(s) (k, nv): the Euclidean part on the method's polynomial with rates
        euclidean_rate, each quaternion by the Lie-group step to w(s); slack (k, nv) or None: the contacts'
        velocity slack of each sample's interval (see Discretization.rotation_increment)."""
        if not self.rotations:
            return method.state_at(s, q, v, h)
        E, W = self.euclidean, self.angular
        out = np.empty_like(q[0])
        out[:, E] = method.state_at(s, [qj[:, E] for qj in q], [self.euclidean_rate(qj, vj) for qj, vj in zip(q, v)], h)
        for i, j in self.rotations:
            theta = method.rotation_increment(s, [W(vk, j) for vk in v], W(v_s, j), h,
                                              None if slack is None else W(slack, j))
            out[:, i:i + 4] = quaternion_multiply(q[0][:, i:i + 4], quaternion_exp(theta))
        return out


def rotation_defects(method, layout: Layout, q: list, v: list, h, slack=None) -> list:
    """The quaternions' defects of one interval, one per point after the first (as the method's defects):
    each quaternion's quat_j - quat_k (x) Exp(Theta(s_j)) in layout.quaternion's order, Theta from the
    angular velocities at the interval's points (q, v: lists over them, CasADi columns, or numpy (..., n)
    arrays for many intervals at once) and w(s_j) = w_j; slack (nv,) or None: the velocity slack of the
    interval (see Discretization.rotation_increment)."""
    W, Q = layout.angular, layout.quaternion_of
    ends = [s for _, s in method.interior] + [1.0]
    out = []
    for s, qj, vj in zip(ends, q[1:], v[1:]):
        parts = [Q(qj, i) - quaternion_multiply(Q(q[0], i), quaternion_exp(method.rotation_increment(
                     s, [W(vk, j) for vk in v], W(vj, j), h, None if slack is None else W(slack, j))))
                 for i, j in layout.rotations]
        out.append(cs.vertcat(*parts) if is_symbolic(qj) else np.concatenate(parts, axis=-1))
    return out


#: Names of the base coordinates of q and of v (the joints follow).
BASE_Q_NAMES = ("base_x", "base_y", "base_z", "base_qx", "base_qy", "base_qz", "base_qw")
BASE_V_NAMES = ("base_vx", "base_vy", "base_vz", "base_wx", "base_wy", "base_wz")


def coordinate_names(joint_names, floating: bool, ball_joints=()) -> tuple[list[str], list[str]]:
    """(names of q's entries, names of v's entries): the joints, after the base coordinates if floating; a
    ball joint j has the four q entries j_qx, j_qy, j_qz, j_qw and the three v entries j_wx, j_wy, j_wz."""
    balls = set(ball_joints)
    q, v = ([*BASE_Q_NAMES], [*BASE_V_NAMES]) if floating else ([], [])
    for j in joint_names:
        q += [f"{j}_q{c}" for c in "xyzw"] if j in balls else [j]
        v += [f"{j}_w{c}" for c in "xyz"] if j in balls else [j]
    return q, v


def interpolate_configurations(layout: Layout, fractions, configurations, s, T: float):
    """The default guess through anchors (fractions (m,), configurations (m, nq)) at times s * T (s (k,)):
    q (k, nq), piecewise linear (each quaternion by slerp) and v (k, nv), its rate on each piece (the base's
    linear velocity in the base frame, an angular velocity constant: Log(quat_a^-1 quat_b) / duration)."""
    fr, qs = np.asarray(fractions, float), np.asarray(configurations, float)
    piece = np.clip(np.searchsorted(fr, s, side="right") - 1, 0, len(fr) - 2)
    duration = np.maximum(np.diff(fr), 1e-12) * T
    local = np.clip((s - fr[piece]) / np.maximum(np.diff(fr)[piece], 1e-12), 0.0, 1.0)
    E = layout.euclidean
    q = np.empty((len(s), layout.nq))
    q[:, E] = qs[piece][:, E] + local[:, None] * (qs[piece + 1][:, E] - qs[piece][:, E])
    rate = (qs[piece + 1][:, E] - qs[piece][:, E]) / duration[piece][:, None]
    if not layout.rotations:
        return q, rate
    v = np.empty((len(s), layout.nv))
    for i, j in layout.rotations:
        for n, (k, u) in enumerate(zip(piece, local)):
            a, b = qs[k, i:i + 4], qs[k + 1, i:i + 4]
            q[n, i:i + 4] = slerp(a, b, [u])[0]
            b = b if a @ b >= 0 else -b
            v[n, j:j + 3] = quaternion_log(quaternion_multiply(quaternion_conjugate(a), b)) / duration[k]
    v[:, layout.euclidean_v] = rate
    if layout.floating:
        R = quaternion_rotation(q[:, 3:7])
        v[:, 0:3] = np.einsum("kji,kj->ki", R, rate[:, 0:3])  # R^T dp/dt: the base frame
    return q, v
