#include "pyoptc/energy.hpp"

#include "pyoptc/kinematics.hpp"

namespace pyoptc {

// After forward_kinematics: T = 1/2 sum_i v_i . I_i v_i + 1/2 v^T diag(armature) v
static double kinetic(const Model& model, Data& data, const ConstVec& v) {
  assert(fits(model, data, {{v.size(), model.nv}}));
  double T = 0.5 * v.dot(model.armature.cwiseProduct(v));  // rotors
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int p = model.parent[i];
    const Motion vJ = joint_velocity(model, i, v);
    data.v[i] = p < 0 ? vJ : data.Xup[i].apply(data.v[p]) + vJ;
    T += 0.5 * dot(data.v[i], model.I[i] * data.v[i]);
  }
  return T;
}

// After forward_kinematics: U = -m g . c
static double potential(const Model& model, const Data& data) {
  assert(data.fits(model));
  return -model.total_mass() * model.gravity.dot(center_of_mass(model, data));
}

double kinetic_energy(const Model& model, Data& data, const ConstVec& q, const ConstVec& v) {
  assert(fits(model, data, {{q.size(), model.nq}, {v.size(), model.nv}}));
  forward_kinematics(model, data, q);
  return kinetic(model, data, v);
}

double potential_energy(const Model& model, Data& data, const ConstVec& q) {
  assert(fits(model, data, {{q.size(), model.nq}}));
  forward_kinematics(model, data, q);
  return potential(model, data);
}

double mechanical_energy(const Model& model, Data& data, const ConstVec& q, const ConstVec& v) {
  assert(fits(model, data, {{q.size(), model.nq}, {v.size(), model.nv}}));
  forward_kinematics(model, data, q);
  return kinetic(model, data, v) + potential(model, data);
}

double mechanical_energy_at_placements(const Model& model, Data& data, const ConstVec& v) {
  assert(fits(model, data, {{v.size(), model.nv}}));
  world_placements(model, data);
  return kinetic(model, data, v) + potential(model, data);
}

}  // namespace pyoptc
