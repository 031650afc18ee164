#pragma once
// The configuration ODE dq/dt = qdot(q, v): joints move with v; a free-flyer base moves as
// dp/dt = R v_linear and dQ/dt = 1/2 Q (x) (w, 0) (body-frame w). Integrating this plain ODE
// with any Runge-Kutta method keeps that method's order; quaternions are renormalized after
// each step.
#include "pyoptc/joint.hpp"

namespace pyoptc {

void configuration_rate(const Model& model, const ConstVec& q, const ConstVec& v, OutVec qdot);

// Rescales each free-flyer quaternion to unit norm.
void normalize_configuration(const Model& model, OutVec q);

}  // namespace pyoptc
