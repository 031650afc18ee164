#pragma once
#include "pyoptc/data.hpp"
#include "pyoptc/joint.hpp"

namespace pyoptc {

// T = 1/2 sum_i v_i . (I_i v_i) + 1/2 v^T diag(armature) v  [J]
double kinetic_energy(const Model& model, Data& data, const ConstVec& q, const ConstVec& v);

// U = - sum_links m g . c  [J] (all links, including those fixed to the world)
double potential_energy(const Model& model, Data& data, const ConstVec& q);

// T + U with one kinematics pass [J]
double mechanical_energy(const Model& model, Data& data, const ConstVec& q, const ConstVec& v);

// The same, from the joint placements data.Xup that aba, rnea or forward_kinematics just set at q
// (no new sin/cos): the simulator records each knot's energy after the ABA of its first stage.
double mechanical_energy_at_placements(const Model& model, Data& data, const ConstVec& v);

}  // namespace pyoptc
