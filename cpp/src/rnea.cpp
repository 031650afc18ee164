// Recursive Newton-Euler (Featherstone's passes; Craig's classical accelerations).
//
// The body acceleration carried outward, a_i = (angular acceleration, acceleration of the
// body-fixed point at the origin), is the classical one: it differs from the spatial
// acceleration by (0, w_i x v_i). Then only angular velocities are needed:
//   a_i = Xup (a_p + (0, w_p x (w_p x r))) + S qdd + c_J(E w_p, vJ)
//   f_i = I a_i + (w x Io w, w x (w x h))        (= I a_spatial + v x* I v)
// The CasADi twin (pyoptc/symbolic/rnea.py) is the same code.
#include "pyoptc/rnea.hpp"

#include "pyoptc/friction.hpp"
#include "pyoptc/mimic.hpp"

namespace pyoptc {

void rnea(const Model& model, Data& data, const ConstVec& q, const ConstVec& v, const ConstVec& a,
          OutVec tau, const Force* fext) {
  assert(fits(model, data, {{q.size(), model.nq}, {v.size(), model.nv}, {a.size(), model.nv}, {tau.size(), model.nv}}));
  if (model.tree) {  // mimic joints: tau = G^T rnea_tree(q_tree, G v, G a)
    expand_configuration(model, q, data.q_tree), expand_velocity(model, v, data.v_tree), expand_velocity(model, a, data.a_tree);
    rnea(*model.tree, data, data.q_tree, data.v_tree, data.a_tree, data.x_tree, fext);
    reduce_force(model, data.x_tree, tau);
    return;
  }
  const Motion a0(Vec3::Zero(), -model.gravity);  // gravity as a base acceleration
  set_joint_placements(model, q, data.axis_angle, data.Xup);
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int p = model.parent[i];
    const Transform& Xup = data.Xup[i];
    const Motion vJ = joint_velocity(model, i, v);
    // w_i = E w_p + wJ,  a_i = Xup (a_p + (0, w_p x (w_p x r))) + S qdd + c_J
    Vec3 wp = Vec3::Zero();
    Motion ap = a0;
    if (p >= 0) {
      wp = Xup.rotate(data.w[p]);
      ap = data.a[p] + Motion(Vec3::Zero(), centripetal(data.w[p], Xup.r));
    }
    data.a[i] = Xup.apply(ap) + joint_velocity(model, i, a) + joint_velocity_product(wp, vJ);
    data.w[i] = wp + vJ.w;
    // f_i = I a_i + (w x Io w, w x (w x h)) - fext_i
    const Inertia& I = model.I[i];
    data.f[i] = I * data.a[i] + I.bias(data.w[i]);
    if (fext) data.f[i] -= fext[i];
  }
  for (int i = model.n_bodies() - 1; i >= 0; --i) {
    // tau_i = S^T f_i + armature a_i + friction(v_i);  f_p += Xup^T f_i
    for (int k = model.idx_v[i]; k < model.idx_v[i] + model.nv_joint[i]; ++k)
      tau[k] = dot(model.S[k], data.f[i]) + model.armature[k] * a[k] + friction_torque(model, k, v[k]);
    const int p = model.parent[i];
    if (p >= 0) data.f[p] += data.Xup[i].apply_transpose(data.f[i]);
  }
}

void add_frame_force(const Model& model, int frame, const Force& wrench, Force* fext) {
  assert(frame >= 0 && frame < int(model.frames.size()) && fext);
  const Frame& F = model.frames[frame];
  if (F.body >= 0) fext[F.body] += F.X.apply_transpose(wrench);  // links fixed to the world feel nothing
}

void gravity(const Model& model, Data& data, const ConstVec& q, OutVec g) {
  assert(fits(model, data, {{q.size(), model.nq}, {g.size(), model.nv}}));
  rnea(model, data, q, data.zero.head(model.nv), data.zero.head(model.nv), g);
}

void nonlinear_effects(const Model& model, Data& data, const ConstVec& q, const ConstVec& v, OutVec h) {
  assert(fits(model, data, {{q.size(), model.nq}, {v.size(), model.nv}, {h.size(), model.nv}}));
  rnea(model, data, q, v, data.zero.head(model.nv), h);
}

}  // namespace pyoptc
