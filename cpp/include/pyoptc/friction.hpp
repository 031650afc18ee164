#pragma once
// Joint friction (Craig, Introduction to Robotics, 3rd ed., sec. 6.12): viscous b v plus Coulomb c sign(v), or the smooth
// Coulomb c tanh(v / eps) when model.coulomb_smoothing = eps > 0 (for optimization).
#include <cmath>

#include "pyoptc/mimic.hpp"
#include "pyoptc/model.hpp"

namespace pyoptc {

// Friction torque of velocity coordinate k at joint velocity vk [N m or N]; 0 when disabled.
inline double friction_torque(const Model& model, int k, double vk) {
  if (!model.joint_friction) return 0.0;
  const double eps = model.coulomb_smoothing;
  const double coulomb = eps > 0 ? std::tanh(vk / eps) : double((vk > 0) - (vk < 0));
  return model.damping[k] * vk + model.friction[k] * coulomb;
}

// The friction torques of every velocity coordinate (nv) at v: with mimic joints G^T f_tree(G v), the
// mimic joints' own friction included (mimic.hpp).
inline void joint_friction_torques(const Model& model, const ConstVec& v, OutVec tau) {
  if (!model.tree) {
    for (int k = 0; k < model.nv; ++k) tau[k] = friction_torque(model, k, v[k]);
    return;
  }
  Eigen::VectorXd v_tree(model.tree->nv), f_tree(model.tree->nv);
  expand_velocity(model, v, v_tree);
  joint_friction_torques(*model.tree, v_tree, f_tree);
  reduce_force(model, f_tree, tau);
}

}  // namespace pyoptc
