#pragma once
#include "pyoptc/data.hpp"
#include "pyoptc/joint.hpp"

namespace pyoptc {

// Articulated-body algorithm, O(n): a = M(q)^-1 (tau - C(q, v) v - g(q) - friction(v) + sum J^T fext).
// Throws InvalidArgument when a joint moves no inertia (singular mass matrix).
void aba(const Model& model, Data& data, const ConstVec& q, const ConstVec& v, const ConstVec& tau,
         OutVec a, const Force* fext = nullptr);

}  // namespace pyoptc
