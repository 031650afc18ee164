#pragma once
#include "pyoptc/data.hpp"
#include "pyoptc/joint.hpp"
#include "pyoptc/outputs.hpp"

namespace pyoptc {

// Composite-rigid-body algorithm: the joint-space mass matrix M(q), full and symmetric. data is its
// workspace only (data.Xup is not kept: bodies turning about a coordinate axis never form it).
void crba(const Model& model, Data& data, const ConstVec& q, OutMat M);

}  // namespace pyoptc
