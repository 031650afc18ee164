#pragma once
// Forward-dynamics simulation in C++: x = (q, v), dx/dt = (qdot(q, v), aba(q, v, tau)).
#include "pyoptc/control.hpp"

namespace pyoptc {

enum class Method {
  euler,                // explicit Euler: q += dt qdot(q, v), v += dt a(q, v)
  semi_implicit_euler,  // symplectic: v += dt a(q, v), then q += dt qdot(q, v_new)
  rk4,                  // classical 4th-order Runge-Kutta
  dopri5,               // adaptive Dormand-Prince 5(4) with error control inside each step
};

struct SimulationOptions {
  Method method = Method::rk4;
  double dt = 1e-3;      // step (and control period) [s]
  int steps = 1000;
  bool saturate = false;  // clip tau to +-saturation_limits(model)
  double rtol = 1e-8, atol = 1e-10;  // dopri5 error tolerances
  int max_substeps = 100000;         // dopri5, per step
  bool record_energy = true;         // fill SimulationResult::energy (else NaN)
};

// Knot k = 0..steps at t = k dt; tau[k] is what acted during step k (the last row: the
// source at the final state); a[k] = aba(q_k, v_k, tau_k).
struct SimulationResult {
  Eigen::VectorXd t, energy;  // energy = kinetic + potential [J]
  Eigen::MatrixXd q, v, a, tau;
  long substeps = 0;           // dopri5: accepted substeps (others: steps)
};

// What saturate=true clips tau to, per velocity coordinate: +-effort_limit on an actuated joint
// (inf, and 0 — a URDF effort attribute left out, as pyoptc.ocp reads it — mean no limit), 0 on a
// passive joint (no motor), no limit on a floating base's 6 coordinates (a wrench, not a motor).
Eigen::VectorXd saturation_limits(const Model& model);

// Throws InvalidArgument if the state stops being finite (diverged; step too large?).
void simulate(const Model& model, const ConstVec& q0, const ConstVec& v0, const TorqueSource& source,
              const SimulationOptions& options, SimulationResult& result);

}  // namespace pyoptc
