#include "pyoptc/integrate.hpp"

#include <cassert>

namespace pyoptc {

void configuration_rate(const Model& model, const ConstVec& q, const ConstVec& v, OutVec qdot) {
  assert(q.size() == model.nq && v.size() == model.nv && qdot.size() == model.nq);
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int iq = model.idx_q[i], iv = model.idx_v[i];
    if (model.joint_type[i] != JointType::free_flyer) {
      qdot[iq] = v[iv];
      continue;
    }
    const Eigen::Quaterniond Q(q[iq + 6], q[iq + 3], q[iq + 4], q[iq + 5]);
    const Vec3 u = Q.vec(), w = v.segment<3>(iv + 3);
    qdot.segment<3>(iq) = unit_quaternion(q, iq + 3).toRotationMatrix() * v.segment<3>(iv);  // dp/dt = R v
    qdot.segment<3>(iq + 3) = 0.5 * (Q.w() * w + u.cross(w));                    // dQ/dt = Q (x) w / 2
    qdot[iq + 6] = -0.5 * u.dot(w);
  }
}

void normalize_configuration(const Model& model, OutVec q) {
  assert(q.size() == model.nq);
  for (int i = 0; i < model.n_bodies(); ++i)
    if (model.joint_type[i] == JointType::free_flyer) q.segment<4>(model.idx_q[i] + 3) = unit_quaternion(q, model.idx_q[i] + 3).coeffs();
}

}  // namespace pyoptc

namespace pyoptc {
namespace {

// Columns of d(Q (x) (w, 0)) / dw = [s I + [u]x; -u^T] (rows x y z w) for Q = (u, s).
Eigen::Matrix<double, 4, 3> left_product_of_vector(const Eigen::Quaterniond& Q) {
  Eigen::Matrix<double, 4, 3> L;
  const Vec3 u = Q.vec();
  L.topRows<3>() = Q.w() * Mat3::Identity() + skew(u);
  L.row(3) = -u.transpose();
  return L;
}

Eigen::Quaterniond raw_quaternion(const ConstVec& q, int iq) { return {q[iq + 6], q[iq + 3], q[iq + 4], q[iq + 5]}; }

// d_ang = 2 vec(conj(Q) (x) dQ) / |Q|^2 = 2 [s I - [u]x, -u] dQ / |Q|^2 (3, 4), for Q = (u, s).
Eigen::Matrix<double, 3, 4> angular_tangent(const Eigen::Quaterniond& Q) {
  Eigen::Matrix<double, 3, 4> T;
  const Vec3 u = Q.vec();
  const double scale = 2.0 / Q.squaredNorm();
  T.leftCols<3>() = scale * (Q.w() * Mat3::Identity() - skew(u));
  T.col(3) = -scale * u;
  return T;
}

}  // namespace

void tangent_to_configuration(const Model& model, const ConstVec& q, OutMat E) {
  assert(q.size() == model.nq && E.rows() == model.nq && E.cols() == model.nv);
  E.setZero();
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int iq = model.idx_q[i], iv = model.idx_v[i];
    if (model.joint_type[i] != JointType::free_flyer) {
      E(iq, iv) = 1.0;
      continue;
    }
    const Eigen::Quaterniond Q = unit_quaternion(q, iq + 3);
    E.block<3, 3>(iq, iv) = Q.toRotationMatrix();                      // dp = R d_lin
    E.block<4, 3>(iq + 3, iv + 3) = 0.5 * left_product_of_vector(Q);  // dQ = Q (x) (d_ang, 0) / 2
  }
}

void configuration_to_tangent(const Model& model, const ConstVec& q, OutMat T) {
  assert(q.size() == model.nq && T.rows() == model.nv && T.cols() == model.nq);
  T.setZero();
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int iq = model.idx_q[i], iv = model.idx_v[i];
    if (model.joint_type[i] != JointType::free_flyer) {
      T(iv, iq) = 1.0;
      continue;
    }
    T.block<3, 3>(iv, iq) = unit_quaternion(q, iq + 3).toRotationMatrix().transpose();  // d_lin = R^T dp
    T.block<3, 4>(iv + 3, iq + 3) = angular_tangent(raw_quaternion(q, iq));
  }
}

void configuration_rate_derivatives(const Model& model, const ConstVec& q, const ConstVec& v, OutMat dqdot_dq,
                                    OutMat dqdot_dv) {
  assert(q.size() == model.nq && v.size() == model.nv && dqdot_dq.rows() == model.nq &&
         dqdot_dq.cols() == model.nq && dqdot_dv.rows() == model.nq && dqdot_dv.cols() == model.nv);
  dqdot_dq.setZero();
  dqdot_dv.setZero();
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int iq = model.idx_q[i], iv = model.idx_v[i];
    if (model.joint_type[i] != JointType::free_flyer) {
      dqdot_dv(iq, iv) = 1.0;
      continue;
    }
    const Mat3 R = unit_quaternion(q, iq + 3).toRotationMatrix();
    const Vec3 vl = v.segment<3>(iv), w = v.segment<3>(iv + 3);
    // dp/dt = R(Q) v_lin: d(R v_lin) = R [d_ang]x v_lin = -R [v_lin]x T_ang dQ
    dqdot_dq.block<3, 4>(iq, iq + 3) = -R * skew(vl) * angular_tangent(raw_quaternion(q, iq));
    dqdot_dv.block<3, 3>(iq, iv) = R;
    // dQ/dt = Q (x) (w, 0) / 2 = ((s w + u x w), -u . w) / 2: linear in Q and in w
    dqdot_dq.block<3, 3>(iq + 3, iq + 3) = -0.5 * skew(w);
    dqdot_dq.block<3, 1>(iq + 3, iq + 6) = 0.5 * w;
    dqdot_dq.block<1, 3>(iq + 6, iq + 3) = -0.5 * w.transpose();
    dqdot_dv.block<4, 3>(iq + 3, iv + 3) = 0.5 * left_product_of_vector(raw_quaternion(q, iq));
  }
}

void normalize_configuration_jacobian(const Model& model, const ConstVec& q, OutMat N) {
  assert(q.size() == model.nq && N.rows() == model.nq && N.cols() == model.nq);
  N.setIdentity();
  for (int i = 0; i < model.n_bodies(); ++i)
    if (model.joint_type[i] == JointType::free_flyer) {
      const Eigen::Vector4d Q = q.segment<4>(model.idx_q[i] + 3);
      const double norm = Q.norm();
      const Eigen::Vector4d Qh = Q / norm;
      N.block<4, 4>(model.idx_q[i] + 3, model.idx_q[i] + 3) = (Eigen::Matrix4d::Identity() - Qh * Qh.transpose()) / norm;
    }
}

}  // namespace pyoptc
