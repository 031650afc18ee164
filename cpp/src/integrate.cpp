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
