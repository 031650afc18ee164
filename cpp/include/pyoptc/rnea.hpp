#pragma once
#include "pyoptc/data.hpp"
#include "pyoptc/joint.hpp"

namespace pyoptc {

// Recursive Newton-Euler: tau = M(q) a + C(q, v) v + g(q) + friction(v) - sum J^T fext,
// M including the rotor inertias (armature).
// fext: n_bodies external forces in body frames, or nullptr.
void rnea(const Model& model, Data& data, const ConstVec& q, const ConstVec& v, const ConstVec& a,
          OutVec tau, const Force* fext = nullptr);

// Adds a wrench given in frame `frame` (at its origin, frame axes) to the per-body forces fext.
void add_frame_force(const Model& model, int frame, const Force& wrench, Force* fext);

// g(q) = rnea(q, 0, 0)
void gravity(const Model& model, Data& data, const ConstVec& q, OutVec g);

// C(q, v) v + g(q) = rnea(q, v, 0)
void nonlinear_effects(const Model& model, Data& data, const ConstVec& q, const ConstVec& v, OutVec h);

}  // namespace pyoptc
