#pragma once
// Joint models: XJ(q) and vJ = S qd for each joint type. S is constant in the body frame.
#include <cmath>

#include <Eigen/Geometry>

#include "pyoptc/model.hpp"

namespace pyoptc {

using ConstVec = Eigen::Ref<const Eigen::VectorXd>;
using OutVec = Eigen::Ref<Eigen::VectorXd>;

// XJ: joint frame -> body frame at configuration q.
inline Transform joint_transform(const Model& model, int i, const ConstVec& q) {
  const int iq = model.idx_q[i];
  switch (model.joint_type[i]) {
    case JointType::revolute: {
      // E = rot(axis, q)^T = c 1 - s [u]x + (1 - c) u u^T
      const Vec3& u = model.axis[i];
      const double s = std::sin(q[iq]), c = std::cos(q[iq]);
      Mat3 E = (1.0 - c) * (u * u.transpose()) - s * skew(u);
      E.diagonal().array() += c;
      return {E, Vec3::Zero()};
    }
    case JointType::prismatic:
      return {Mat3::Identity(), model.axis[i] * q[iq]};
    case JointType::free_flyer: {
      // q = [x y z qx qy qz qw]: base position and orientation in the world.
      const Eigen::Quaterniond quat(q[iq + 6], q[iq + 3], q[iq + 4], q[iq + 5]);
      return Transform::from_pose(quat.normalized().toRotationMatrix(), q.segment<3>(iq));
    }
  }
  return {};
}

// vJ = S qd
inline Motion joint_velocity(const Model& model, int i, const ConstVec& qd) {
  Motion vJ;
  for (int k = model.idx_v[i]; k < model.idx_v[i] + model.nv_joint[i]; ++k) vJ += model.S[k] * qd[k];
  return vJ;
}

}  // namespace pyoptc
