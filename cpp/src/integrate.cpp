// The configuration manifold: rates, q (+) d, its inverse and their derivatives, joint by joint. A
// 1-dof joint is a line; an orientation (a free flyer's, whose position moves along its body axes too,
// or a spherical joint's) a unit quaternion Q = [qx qy qz qw] turned by the body-frame angular velocity
// or tangent vector w: dQ/dt = Q (x) (w, 0) / 2, Q (+) w = Q (x) exp(w). A model with mimic joints moves
// only its independent coordinates: each map is the tree's, restricted to them (mimic.hpp).
#include "pyoptc/integrate.hpp"

#include <cassert>
#include <cmath>

#include "pyoptc/data.hpp"
#include "pyoptc/mimic.hpp"

namespace pyoptc {
namespace {

// exp(w): the unit quaternion of the rotation vector w [rad] (the angle |w| about w / |w|).
Eigen::Quaterniond rotation_exp(const Vec3& w) {
  const double angle = w.stableNorm();  // (no overflow for entries beyond 1e154)
  // sin(angle / 2) / angle and cos(angle / 2) by their Taylor series near 0 (truncation below 1e-18
  // relative there; the CasADi twin needs them for finite derivatives at 0)
  const bool small = angle < 1e-4;
  const double s = small ? 0.5 - angle * angle / 48.0 : std::sin(0.5 * angle) / angle;
  Eigen::Quaterniond Q;
  Q.w() = small ? 1.0 - angle * angle / 8.0 : std::cos(0.5 * angle);
  Q.vec() = s * w;
  return Q;
}

// The right Jacobian of SO(3), Exp(w + dw) = Exp(w) Exp(Jr(w) dw) to first order (Sola, Deray &
// Atchuthan, "A micro Lie theory", 2018, eq. 143): Jr(w) = I - (1 - cos t) / t^2 [w]x + (t - sin t) / t^3 [w]x^2,
// t = |w|, formed with the unit axis n = w / t as I - (2 sin^2(t/2) / t) [n]x + (1 - sin t / t) [n]x^2 (no
// cancellation in 1 - cos t, no overflow of t^3 for huge |w|); series below t = 1e-4 (truncation below 1e-20).
Mat3 rotation_right_jacobian(const Vec3& w) {
  const double t = w.stableNorm();
  if (t < 1e-4) {
    const Mat3 W = skew(w);
    return Mat3::Identity() - (0.5 - t * t / 24.0) * W + (1.0 / 6.0 - t * t / 120.0) * W * W;
  }
  const Mat3 N = skew(w / t);
  const double s = std::sin(0.5 * t);
  return Mat3::Identity() - (2.0 * s * s / t) * N + (1.0 - std::sin(t) / t) * N * N;
}

// Its inverse (eq. 144), Log(Exp(w) Exp(dw)) = w + Jr(w)^-1 dw to first order, for t = |w| <= pi:
// Jr(w)^-1 = I + [w]x / 2 + (1 / t^2 - (1 + cos t) / (2 t sin t)) [w]x^2, (1 + cos t) / sin t = cot(t / 2);
// series below t = 1e-4. Jl(w)^-1 = Jr(-w)^-1 is its transpose.
Mat3 rotation_right_jacobian_inverse(const Vec3& w) {
  const double t = w.stableNorm();
  const double c = t < 1e-4 ? 1.0 / 12.0 + t * t / 720.0 : 1.0 / (t * t) - 0.5 / (t * std::tan(0.5 * t));
  const Mat3 W = skew(w);
  return Mat3::Identity() + 0.5 * W + (c * W) * W;
}

// Columns of d(Q (x) (w, 0)) / dw = [s I + [u]x; -u^T] (rows x y z w) for Q = (u, s).
Eigen::Matrix<double, 4, 3> left_product_of_vector(const Eigen::Quaterniond& Q) {
  Eigen::Matrix<double, 4, 3> L;
  const Vec3 u = Q.vec();
  L.topRows<3>() = Q.w() * Mat3::Identity() + skew(u);
  L.row(3) = -u.transpose();
  return L;
}

// The quaternion at q[k .. k + 4) as it is (not normalized).
Eigen::Quaterniond raw_quaternion(const ConstVec& q, int k) { return {q[k + 3], q[k], q[k + 1], q[k + 2]}; }

// d_ang = 2 vec(conj(Q) (x) dQ) / |Q|^2 = 2 [s I - [u]x, -u] dQ / |Q|^2 (3, 4), for Q = (u, s).
Eigen::Matrix<double, 3, 4> angular_tangent(const Eigen::Quaterniond& Q) {
  Eigen::Matrix<double, 3, 4> T;
  const Vec3 u = Q.vec();
  const double scale = 2.0 / Q.squaredNorm();
  T.leftCols<3>() = scale * (Q.w() * Mat3::Identity() - skew(u));
  T.col(3) = -scale * u;
  return T;
}

// Where body i's orientation is in q and v (a free flyer's after its position, a spherical joint's
// at its start), or -1 for a 1-dof joint.
int orientation_q(const Model& model, int i) {
  switch (model.joint_type[i]) {
    case JointType::free_flyer: return model.idx_q[i] + 3;
    case JointType::spherical: return model.idx_q[i];
    default: return -1;
  }
}
int orientation_v(const Model& model, int i) { return model.idx_v[i] + (model.joint_type[i] == JointType::free_flyer ? 3 : 0); }

// The rows of difference_configuration of an orientation at q[k .. k + 4) (log(conj(Q0) (x) Q1), in the
// q0 body's frame) and of a free flyer's position at q[iq .. iq + 3) (R0^T (p1 - p0)).
Vec3 orientation_difference(const ConstVec& q0, const ConstVec& q1, int k) {
  return rotation_log(unit_quaternion(q0, k).conjugate() * unit_quaternion(q1, k));
}
Vec3 position_difference(const ConstVec& q0, const ConstVec& q1, int iq, int k) {
  return unit_quaternion(q0, k).toRotationMatrix().transpose() * (q1.segment<3>(iq) - q0.segment<3>(iq));
}

// Runs f on the tree of a model with mimic joints, with a workspace for the expanded arguments.
template <class F>
void on_tree(const Model& model, F f) {
  Workspace w(model);
  f(*model.tree, *w);
}

// The pair of tangent-space Jacobians (nv, nv) of a model with mimic joints, R A_tree G and R B_tree G:
// f(tree, w, A_tree, B_tree) fills the tree's (after expanding its arguments into w).
template <class F>
void on_tree_tangent_pair(const Model& model, OutMat A, OutMat B, F f) {
  on_tree(model, [&](const Model& tree, Data& w) {
    w.A_tree.resize(tree.nv, 2 * tree.nv);
    f(tree, w, w.A_tree.leftCols(tree.nv), w.A_tree.rightCols(tree.nv));
    reduce_configuration_map(model, w.A_tree.leftCols(tree.nv), false, false, A);
    reduce_configuration_map(model, w.A_tree.rightCols(tree.nv), false, false, B);
  });
}

}  // namespace

Vec3 rotation_log(Eigen::Quaterniond Q) {
  if (Q.w() < 0.0) Q.coeffs() = -Q.coeffs();  // (Q and -Q are one rotation)
  const double s = Q.vec().norm();
  // angle = 2 atan2(s, w), and angle / s = 2 / w (1 - s^2 / (3 w^2) + ...) as s -> 0
  return (s < 1e-8 ? 2.0 / Q.w() : 2.0 * std::atan2(s, Q.w()) / s) * Q.vec();
}


void configuration_rate(const Model& model, const ConstVec& q, const ConstVec& v, OutVec qdot) {
  assert(q.size() == model.nq && v.size() == model.nv && qdot.size() == model.nq);
  if (model.tree)
    return on_tree(model, [&](const Model& tree, Data& w) {
      expand_configuration(model, q, w.q_tree), expand_velocity(model, v, w.v_tree);
      configuration_rate(tree, w.q_tree, w.v_tree, w.q1_tree);
      restrict_configuration(model, w.q1_tree, qdot);
    });
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int iq = model.idx_q[i], iv = model.idx_v[i], k = orientation_q(model, i), kv = orientation_v(model, i);
    if (k < 0) {
      qdot[iq] = v[iv];
      continue;
    }
    if (model.joint_type[i] == JointType::free_flyer)  // dp/dt = R v
      qdot.segment<3>(iq) = unit_quaternion(q, k).toRotationMatrix() * v.segment<3>(iv);
    const Eigen::Quaterniond Q = raw_quaternion(q, k);
    const Vec3 u = Q.vec(), w = v.segment<3>(kv);
    qdot.segment<3>(k) = 0.5 * (Q.w() * w + u.cross(w));  // dQ/dt = Q (x) w / 2
    qdot[k + 3] = -0.5 * u.dot(w);
  }
}

void normalize_configuration(const Model& model, OutVec q) {
  assert(q.size() == model.nq);
  for (const int k : model.quaternion_q) q.segment<4>(k) = unit_quaternion(q, k).coeffs();
}

void integrate_configuration(const Model& model, const ConstVec& q, const ConstVec& d, OutVec out) {
  assert(q.size() == model.nq && d.size() == model.nv && out.size() == model.nq);
  if (model.tree)
    return on_tree(model, [&](const Model& tree, Data& w) {
      expand_configuration(model, q, w.q_tree), expand_velocity(model, d, w.v_tree);
      integrate_configuration(tree, w.q_tree, w.v_tree, w.q1_tree);
      restrict_configuration(model, w.q1_tree, out);
    });
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int iq = model.idx_q[i], iv = model.idx_v[i], k = orientation_q(model, i);
    if (k < 0) {
      out[iq] = q[iq] + d[iv];
      continue;
    }
    const Eigen::Quaterniond Q = unit_quaternion(q, k);
    if (model.joint_type[i] == JointType::free_flyer)
      out.segment<3>(iq) = q.segment<3>(iq) + Q.toRotationMatrix() * d.segment<3>(iv);
    out.segment<4>(k) = (Q * rotation_exp(d.segment<3>(orientation_v(model, i)))).coeffs();  // (x y z w, as q)
  }
}

void difference_configuration(const Model& model, const ConstVec& q0, const ConstVec& q1, OutVec d) {
  assert(q0.size() == model.nq && q1.size() == model.nq && d.size() == model.nv);
  if (model.tree)
    return on_tree(model, [&](const Model& tree, Data& w) {
      expand_configuration(model, q0, w.q_tree), expand_configuration(model, q1, w.q1_tree);
      difference_configuration(tree, w.q_tree, w.q1_tree, w.v_tree);
      restrict_velocity(model, w.v_tree, d);
    });
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int iq = model.idx_q[i], iv = model.idx_v[i], k = orientation_q(model, i);
    if (k < 0) {
      d[iv] = q1[iq] - q0[iq];
      continue;
    }
    if (model.joint_type[i] == JointType::free_flyer) d.segment<3>(iv) = position_difference(q0, q1, iq, k);
    d.segment<3>(orientation_v(model, i)) = orientation_difference(q0, q1, k);
  }
}

void integrate_derivatives(const Model& model, const ConstVec& q, const ConstVec& d, OutMat dq_dq, OutMat dq_dd) {
  assert(q.size() == model.nq && d.size() == model.nv && dq_dq.rows() == model.nv && dq_dq.cols() == model.nv &&
         dq_dd.rows() == model.nv && dq_dd.cols() == model.nv);
  if (model.tree)
    return on_tree_tangent_pair(model, dq_dq, dq_dd, [&](const Model& tree, Data& w, OutMat A, OutMat B) {
      expand_configuration(model, q, w.q_tree), expand_velocity(model, d, w.v_tree);
      integrate_derivatives(tree, w.q_tree, w.v_tree, A, B);
    });
  set_zero(dq_dq);
  set_zero(dq_dd);
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int iv = model.idx_v[i], kv = orientation_v(model, i);
    if (orientation_q(model, i) < 0) {
      dq_dq(iv, iv) = dq_dd(iv, iv) = 1.0;
      continue;
    }
    const Vec3 w = d.segment<3>(kv);
    const Mat3 Et = rotation_exp(w).toRotationMatrix().transpose();  // Exp(w)^T, R'^T R for R' = R Exp(w)
    if (model.joint_type[i] == JointType::free_flyer) {
      // p' = p + R d_lin read in the frame R': from q (+) e, p + R e_lin + R Exp(e_ang) d_lin gives
      // R'^T R (e_lin - [d_lin]x e_ang); from d_lin + e_lin, R'^T R e_lin
      dq_dq.block<3, 3>(iv, iv) = Et;
      dq_dq.block<3, 3>(iv, kv) = -Et * skew(d.segment<3>(iv));
      dq_dd.block<3, 3>(iv, iv) = Et;
    }
    // R Exp(e) Exp(w) = R Exp(w) Exp(Exp(w)^T e) (the adjoint of SO(3) is R); R Exp(w + e) = R' Exp(Jr(w) e)
    dq_dq.block<3, 3>(kv, kv) = Et;
    dq_dd.block<3, 3>(kv, kv) = rotation_right_jacobian(w);
  }
}

void difference_derivatives(const Model& model, const ConstVec& q0, const ConstVec& q1, OutMat dd_dq0,
                            OutMat dd_dq1) {
  assert(q0.size() == model.nq && q1.size() == model.nq && dd_dq0.rows() == model.nv &&
         dd_dq0.cols() == model.nv && dd_dq1.rows() == model.nv && dd_dq1.cols() == model.nv);
  if (model.tree)
    return on_tree_tangent_pair(model, dd_dq0, dd_dq1, [&](const Model& tree, Data& w, OutMat A, OutMat B) {
      expand_configuration(model, q0, w.q_tree), expand_configuration(model, q1, w.q1_tree);
      difference_derivatives(tree, w.q_tree, w.q1_tree, A, B);
    });
  set_zero(dd_dq0);
  set_zero(dd_dq1);
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int iq = model.idx_q[i], iv = model.idx_v[i], k = orientation_q(model, i), kv = orientation_v(model, i);
    if (k < 0) {
      dd_dq0(iv, iv) = -1.0;
      dd_dq1(iv, iv) = 1.0;
      continue;
    }
    const Vec3 w = orientation_difference(q0, q1, k);
    const Mat3 Jr_inverse = rotation_right_jacobian_inverse(w);
    if (model.joint_type[i] == JointType::free_flyer) {
      // d_lin = R0^T (p1 - p0): from q0 (+) e, Exp(-e_ang) (d_lin - e_lin) = d_lin - e_lin + [d_lin]x e_ang;
      // from q1 (+) e, d_lin + R0^T R1 e_lin with R0^T R1 = Exp(w)
      dd_dq0.block<3, 3>(iv, iv) = -Mat3::Identity();
      dd_dq0.block<3, 3>(iv, kv) = skew(position_difference(q0, q1, iq, k));
      dd_dq1.block<3, 3>(iv, iv) = rotation_exp(w).toRotationMatrix();
    }
    // Log(Exp(-e) Exp(w)) = w - Jl(w)^-1 e, Log(Exp(w) Exp(e)) = w + Jr(w)^-1 e
    dd_dq0.block<3, 3>(kv, kv) = -Jr_inverse.transpose();
    dd_dq1.block<3, 3>(kv, kv) = Jr_inverse;
  }
}

void tangent_to_configuration(const Model& model, const ConstVec& q, OutMat E) {
  assert(q.size() == model.nq && E.rows() == model.nq && E.cols() == model.nv);
  if (model.tree)  // R E_tree G
    return on_tree(model, [&](const Model& tree, Data& w) {
      expand_configuration(model, q, w.q_tree);
      w.A_tree.resize(tree.nq, tree.nv);
      tangent_to_configuration(tree, w.q_tree, w.A_tree);
      reduce_configuration_map(model, w.A_tree, true, false, E);
    });
  set_zero(E);
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int iq = model.idx_q[i], iv = model.idx_v[i], k = orientation_q(model, i);
    if (k < 0) {
      E(iq, iv) = 1.0;
      continue;
    }
    const Eigen::Quaterniond Q = unit_quaternion(q, k);
    if (model.joint_type[i] == JointType::free_flyer) E.block<3, 3>(iq, iv) = Q.toRotationMatrix();  // dp = R d_lin
    E.block<4, 3>(k, orientation_v(model, i)) = 0.5 * left_product_of_vector(Q);  // dQ = Q (x) (d_ang, 0) / 2
  }
}

void configuration_to_tangent(const Model& model, const ConstVec& q, OutMat T) {
  assert(q.size() == model.nq && T.rows() == model.nv && T.cols() == model.nq);
  if (model.tree)  // R T_tree Gq
    return on_tree(model, [&](const Model& tree, Data& w) {
      expand_configuration(model, q, w.q_tree);
      w.A_tree.resize(tree.nv, tree.nq);
      configuration_to_tangent(tree, w.q_tree, w.A_tree);
      reduce_configuration_map(model, w.A_tree, false, true, T);
    });
  set_zero(T);
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int iq = model.idx_q[i], iv = model.idx_v[i], k = orientation_q(model, i);
    if (k < 0) {
      T(iv, iq) = 1.0;
      continue;
    }
    if (model.joint_type[i] == JointType::free_flyer)  // d_lin = R^T dp
      T.block<3, 3>(iv, iq) = unit_quaternion(q, k).toRotationMatrix().transpose();
    T.block<3, 4>(orientation_v(model, i), k) = angular_tangent(raw_quaternion(q, k));
  }
}

void configuration_rate_derivatives(const Model& model, const ConstVec& q, const ConstVec& v, OutMat dqdot_dq,
                                    OutMat dqdot_dv) {
  assert(q.size() == model.nq && v.size() == model.nv && dqdot_dq.rows() == model.nq &&
         dqdot_dq.cols() == model.nq && dqdot_dv.rows() == model.nq && dqdot_dv.cols() == model.nv);
  if (model.tree)  // R D_tree Gq, R Dv_tree G
    return on_tree(model, [&](const Model& tree, Data& w) {
      expand_configuration(model, q, w.q_tree), expand_velocity(model, v, w.v_tree);
      w.A_tree.resize(tree.nq, tree.nq + tree.nv);
      configuration_rate_derivatives(tree, w.q_tree, w.v_tree, w.A_tree.leftCols(tree.nq), w.A_tree.rightCols(tree.nv));
      reduce_configuration_map(model, w.A_tree.leftCols(tree.nq), true, true, dqdot_dq);
      reduce_configuration_map(model, w.A_tree.rightCols(tree.nv), true, false, dqdot_dv);
    });
  set_zero(dqdot_dq);
  set_zero(dqdot_dv);
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int iq = model.idx_q[i], iv = model.idx_v[i], k = orientation_q(model, i), kv = orientation_v(model, i);
    if (k < 0) {
      dqdot_dv(iq, iv) = 1.0;
      continue;
    }
    const Vec3 w = v.segment<3>(kv);
    if (model.joint_type[i] == JointType::free_flyer) {
      const Mat3 R = unit_quaternion(q, k).toRotationMatrix();
      // dp/dt = R(Q) v_lin: d(R v_lin) = R [d_ang]x v_lin = -R [v_lin]x T_ang dQ
      dqdot_dq.block<3, 4>(iq, k) = -R * skew(v.segment<3>(iv)) * angular_tangent(raw_quaternion(q, k));
      dqdot_dv.block<3, 3>(iq, iv) = R;
    }
    // dQ/dt = Q (x) (w, 0) / 2 = ((s w + u x w), -u . w) / 2: linear in Q and in w
    dqdot_dq.block<3, 3>(k, k) = -0.5 * skew(w);
    dqdot_dq.block<3, 1>(k, k + 3) = 0.5 * w;
    dqdot_dq.block<1, 3>(k + 3, k) = -0.5 * w.transpose();
    dqdot_dv.block<4, 3>(k, kv) = 0.5 * left_product_of_vector(raw_quaternion(q, k));
  }
}

void normalize_configuration_jacobian(const Model& model, const ConstVec& q, OutMat N) {
  assert(q.size() == model.nq && N.rows() == model.nq && N.cols() == model.nq);
  N.setIdentity();
  for (const int k : model.quaternion_q) {
    const Eigen::Vector4d Q = q.segment<4>(k);
    const double norm = Q.norm();
    const Eigen::Vector4d Qh = Q / norm;
    N.block<4, 4>(k, k) = (Eigen::Matrix4d::Identity() - Qh * Qh.transpose()) / norm;
  }
}

}  // namespace pyoptc
