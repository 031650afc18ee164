#pragma once
// Joint models: XJ(q) and vJ = S qd for each joint type. S is constant in the body frame.
#include <cmath>

#include <Eigen/Geometry>

#include "pyoptc/cos_sin.hpp"
#include "pyoptc/model.hpp"

namespace pyoptc {

using ConstVec = Eigen::Ref<const Eigen::VectorXd>;
using OutVec = Eigen::Ref<Eigen::VectorXd>;

// The unit quaternion of q[iq .. iq + 4) = [qx qy qz qw] (any non-zero length): divided by its
// largest entry before normalizing, so the squared norm neither overflows (entries > 1e154) nor
// underflows (< 1e-154). The CasADi twin is symbolic/joint.py:quaternion_rotation.
inline Eigen::Quaterniond unit_quaternion(const ConstVec& q, int iq) {
  Eigen::Vector4d c = q.segment<4>(iq);  // Eigen's coefficient order is also x y z w
  const double s = c.cwiseAbs().maxCoeff();
  if (s > 0.0) c /= s;
  return Eigen::Quaterniond(c.normalized());
}

// A revolute joint about +-e_k (k = axis_index[i] >= 0).
inline bool about_coordinate_axis(const Model& model, int i) {
  return model.joint_type[i] == JointType::revolute && model.axis_index[i] >= 0;
}

// The angle about +e_k of a revolute joint about +-e_k (k = axis_index[i] >= 0): axis[k] q.
inline double coordinate_axis_angle(const Model& model, int i, const ConstVec& q) {
  return model.axis[i][model.axis_index[i]] * q[model.idx_q[i]];
}

// Xup = XJ Xtree for a revolute joint about +-e_k (k = axis_index[i]) at the angle theta = axis[k] q
// about +e_k, c = cos theta, s = sin theta: E_J mixes two rows of Xtree.E. Written into X in place.
inline void set_axis_joint_placement(const Transform& Xtree, int k, double c, double s, Transform& X) {
  const int r1 = (k + 1) % 3, r2 = (k + 2) % 3;
  X.r = Xtree.r;
  X.E.row(k) = Xtree.E.row(k);
  X.E.row(r1) = c * Xtree.E.row(r1) + s * Xtree.E.row(r2);
  X.E.row(r2) = c * Xtree.E.row(r2) - s * Xtree.E.row(r1);
}

// Xup = XJ(q_i) Xtree_i : parent body frame -> body i at configuration q, written into X in place.
// In place, because a result built row by row in a temporary and then copied stalls the copy:
// its wide loads cannot take their data from the narrow stores still in flight.
inline void set_joint_placement(const Model& model, int i, const ConstVec& q, Transform& X) {
  const Transform& Xtree = model.Xtree[i];
  const int iq = model.idx_q[i];
  switch (model.joint_type[i]) {
    case JointType::revolute: {
      // XJ = (E_J, 0), E_J = rot(axis, q)^T;  Xup = (E_J Xtree.E, Xtree.r)
      const int k = model.axis_index[i];
      if (k >= 0) {  // about +-e_k
        const double theta = coordinate_axis_angle(model, i, q);
        set_axis_joint_placement(Xtree, k, std::cos(theta), std::sin(theta), X);
        return;
      }
      X.r = Xtree.r;
      const double s = std::sin(q[iq]), c = std::cos(q[iq]);
      const Vec3& u = model.axis[i];  // E_J = c 1 - s [u]x + (1 - c) u u^T
      Mat3 EJ = (1.0 - c) * (u * u.transpose()) - s * skew(u);
      EJ.diagonal().array() += c;
      X.E.noalias() = EJ * Xtree.E;
      return;
    }
    case JointType::prismatic:  // XJ = (1, u q)
      X.E = Xtree.E;
      X.r = Xtree.r + Xtree.E.transpose() * (model.axis[i] * q[iq]);
      return;
    case JointType::free_flyer:  // q = [x y z qx qy qz qw]: base pose in the parent (world)
      X = Transform::from_pose(unit_quaternion(q, iq + 3).toRotationMatrix(), q.segment<3>(iq)) * Xtree;
      return;
    case JointType::spherical:  // q = [qx qy qz qw]: XJ = (R^T, 0), Xup = (R^T Xtree.E, Xtree.r)
      X.r = Xtree.r;
      X.E.noalias() = unit_quaternion(q, iq).toRotationMatrix().transpose() * Xtree.E;
      return;
  }
}

// Xup of every body, into X (n_bodies of them): set_joint_placement, with the cos and sin of the
// revolute joints about +-e_k computed in one vectorized loop (cos_sin.hpp; libm's one call per angle
// was 4 % of aba on a 9-dof arm). angle (n_bodies x 3) is scratch: the angles, their cos and sin.
// skip_axis_rotations: roots and bodies with a rotation_axis are left unset (crba never uses their Xup).
inline void set_joint_placements(const Model& model, const ConstVec& q, Eigen::Matrix<double, Eigen::Dynamic, 3>& angle,
                                 std::vector<Transform>& X, bool skip_axis_rotations = false) {
  const int nb = model.n_bodies();
  for (int i = 0; i < nb; ++i) angle(i, 0) = about_coordinate_axis(model, i) ? coordinate_axis_angle(model, i, q) : 0.0;
  cos_sin(nb, angle.col(0).data(), angle.col(1).data(), angle.col(2).data());
  for (int i = 0; i < nb; ++i) {
    if (skip_axis_rotations && (model.parent[i] < 0 || model.rotation_axis[i] >= 0)) continue;
    if (about_coordinate_axis(model, i))
      set_axis_joint_placement(model.Xtree[i], model.axis_index[i], angle(i, 1), angle(i, 2), X[i]);
    else
      set_joint_placement(model, i, q, X[i]);
  }
}

inline Transform joint_placement(const Model& model, int i, const ConstVec& q) {
  Transform X;
  set_joint_placement(model, i, q, X);
  return X;
}

// Velocity-product acceleration of the joint motion, classical form (rnea.cpp):
// ((E w_p) x wJ, (2 E w_p + wJ) x vJ_linear), wp = E w_p the parent's angular velocity in body
// coordinates. Zero linear part for a revolute joint.
inline Motion joint_velocity_product(const Vec3& wp, const Motion& vJ) {
  return {wp.cross(vJ.w), (2.0 * wp + vJ.w).cross(vJ.v)};
}

// w x (w x r): centripetal acceleration of the point r [m/s^2]
inline Vec3 centripetal(const Vec3& w, const Vec3& r) { return w.cross(w.cross(r)); }

// vJ = S qd
inline Motion joint_velocity(const Model& model, int i, const ConstVec& qd) {
  Motion vJ;
  for (int k = model.idx_v[i]; k < model.idx_v[i] + model.nv_joint[i]; ++k) vJ += model.S[k] * qd[k];
  return vJ;
}

}  // namespace pyoptc
