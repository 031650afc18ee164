#include "pyoptc/rnea.hpp"

namespace pyoptc {

void rnea(const Model& model, Data& data, const ConstVec& q, const ConstVec& v, const ConstVec& a,
          OutVec tau, const Force* fext) {
  const Motion a0(Vec3::Zero(), -model.gravity);  // gravity as a base acceleration
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int p = model.parent[i];
    data.Xup[i] = joint_placement(model, i, q);
    const Motion vJ = joint_velocity(model, i, v);
    // v_i = Xup v_p + vJ,  a_i = Xup a_p + S qdd + v_i x vJ
    if (p < 0) {
      data.v[i] = vJ;
      data.a[i] = data.Xup[i].apply(a0) + joint_velocity(model, i, a);
    } else {
      data.v[i] = data.Xup[i].apply(data.v[p]) + vJ;
      data.a[i] = data.Xup[i].apply(data.a[p]) + joint_velocity(model, i, a) + cross(data.v[i], vJ);
    }
    // f_i = I a_i + v_i x* I v_i - fext_i
    const Inertia& I = model.I[i];
    data.f[i] = I * data.a[i] + cross(data.v[i], I * data.v[i]);
    if (fext) data.f[i] -= fext[i];
  }
  for (int i = model.n_bodies() - 1; i >= 0; --i) {
    // tau_i = S^T f_i;  f_p += Xup^T f_i
    for (int k = model.idx_v[i]; k < model.idx_v[i] + model.nv_joint[i]; ++k) tau[k] = dot(model.S[k], data.f[i]);
    const int p = model.parent[i];
    if (p >= 0) data.f[p] += data.Xup[i].apply_transpose(data.f[i]);
  }
}

void add_frame_force(const Model& model, int frame, const Force& wrench, Force* fext) {
  const Frame& F = model.frames[frame];
  if (F.body >= 0) fext[F.body] += F.X.apply_transpose(wrench);  // links fixed to the world feel nothing
}

void gravity(const Model& model, Data& data, const ConstVec& q, OutVec g) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nv);
  rnea(model, data, q, zero, zero, g);
}

void nonlinear_effects(const Model& model, Data& data, const ConstVec& q, const ConstVec& v, OutVec h) {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nv);
  rnea(model, data, q, v, zero, h);
}

}  // namespace pyoptc
