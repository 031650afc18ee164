#include "pyoptc/energy.hpp"

#include "pyoptc/kinematics.hpp"

namespace pyoptc {

double kinetic_energy(const Model& model, Data& data, const ConstVec& q, const ConstVec& v) {
  double T = 0.5 * v.dot(model.armature.cwiseProduct(v));  // rotors
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int p = model.parent[i];
    data.Xup[i] = joint_placement(model, i, q);
    const Motion vJ = joint_velocity(model, i, v);
    data.v[i] = p < 0 ? vJ : data.Xup[i].apply(data.v[p]) + vJ;
    T += 0.5 * dot(data.v[i], model.I[i] * data.v[i]);
  }
  return T;
}

double potential_energy(const Model& model, Data& data, const ConstVec& q) {
  forward_kinematics(model, data, q);
  return -model.total_mass() * model.gravity.dot(center_of_mass(model, data));  // U = -m g . c
}

}  // namespace pyoptc
