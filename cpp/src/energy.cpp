// Kinetic, potential and mechanical energy, from the joint placements (one outward pass). The CasADi
// twin is pyoptc/symbolic/energy.py.
#include "pyoptc/energy.hpp"

#include "pyoptc/mimic.hpp"

namespace pyoptc {

namespace {

struct Energy {
  double kinetic = 0.0, potential = 0.0;
};

// From the joint placements Xup alone, one outward pass (no world placements):
//   T = 1/2 sum_i v_i . I_i v_i + 1/2 v^T diag(armature) v,  v_i = Xup v_p + S qd
//   U = -g . (sum of the first moments in the world)
//     = -g . h_root - sum_i (g_i . h_i + m_i s_i),  g_i = E g_p (gravity in body i's axes),
//   s_i = g . o_i = s_p + g_p . r (o_i: body i's origin in the world, r: it in the parent's frame).
// Without v, T is not computed.
Energy energy_from_placements(const Model& model, Data& data, const ConstVec* v) {
  Energy e;
  if (v) e.kinetic = 0.5 * v->dot(model.armature.cwiseProduct(*v));  // rotors
  e.potential = -model.gravity.dot(model.root_inertia.h);  // links fixed to the world (root frame = world)
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int p = model.parent[i];
    const Transform& X = data.Xup[i];
    const Inertia& I = model.I[i];
    const Vec3& g_parent = p < 0 ? model.gravity : data.g_body[p];
    data.g_body[i] = X.rotate(g_parent);
    data.g_dot_origin[i] = (p < 0 ? 0.0 : data.g_dot_origin[p]) + g_parent.dot(X.r);
    e.potential -= data.g_body[i].dot(I.h) + I.m * data.g_dot_origin[i];
    if (!v) continue;
    const Motion vJ = joint_velocity(model, i, *v);
    data.v[i] = p < 0 ? vJ : X.apply(data.v[p]) + vJ;
    e.kinetic += 0.5 * dot(data.v[i], I * data.v[i]);
  }
  return e;
}

}  // namespace

double kinetic_energy(const Model& model, Data& data, const ConstVec& q, const ConstVec& v) {
  assert(fits(model, data, {{q.size(), model.nq}, {v.size(), model.nv}}));
  if (model.tree) {  // mimic joints: the tree's (mimic.hpp)
    expand_configuration(model, q, data.q_tree), expand_velocity(model, v, data.v_tree);
    return kinetic_energy(*model.tree, data, data.q_tree, data.v_tree);
  }
  set_joint_placements(model, q, data.axis_angle, data.Xup);
  return energy_from_placements(model, data, &v).kinetic;
}

double potential_energy(const Model& model, Data& data, const ConstVec& q) {
  assert(fits(model, data, {{q.size(), model.nq}}));
  if (model.tree) {
    expand_configuration(model, q, data.q_tree);
    return potential_energy(*model.tree, data, data.q_tree);
  }
  set_joint_placements(model, q, data.axis_angle, data.Xup);
  return energy_from_placements(model, data, nullptr).potential;
}

double mechanical_energy(const Model& model, Data& data, const ConstVec& q, const ConstVec& v) {
  assert(fits(model, data, {{q.size(), model.nq}, {v.size(), model.nv}}));
  if (model.tree) {
    expand_configuration(model, q, data.q_tree), expand_velocity(model, v, data.v_tree);
    return mechanical_energy(*model.tree, data, data.q_tree, data.v_tree);
  }
  set_joint_placements(model, q, data.axis_angle, data.Xup);
  return mechanical_energy_at_placements(model, data, v);
}

double mechanical_energy_at_placements(const Model& model, Data& data, const ConstVec& v) {
  assert(fits(model, data, {{v.size(), model.nv}}));
  if (model.tree) {  // (the placements are the tree's)
    expand_velocity(model, v, data.v_tree);
    return mechanical_energy_at_placements(*model.tree, data, data.v_tree);
  }
  const Energy e = energy_from_placements(model, data, &v);
  return e.kinetic + e.potential;
}

}  // namespace pyoptc
