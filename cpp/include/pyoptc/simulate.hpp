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
  bool saturate = false;  // clip tau to the effort limits (see saturate())
  double rtol = 1e-8, atol = 1e-10;  // dopri5 error tolerances
  int max_substeps = 100000;         // dopri5, per step
  bool record_energy = true;         // fill the energy column (else NaN)
};

// Throws InvalidArgument unless dt > 0 is finite, steps >= 1, rtol, atol > 0.
void check_options(const SimulationOptions& options);

// tau clipped to +-effort_limit on an actuated joint (an infinite limit, or 0 — a URDF effort
// attribute left out, as pyoptc.ocp reads it — clips nothing), to 0 on a passive joint (no
// motor); a floating base's 6 coordinates (a wrench, not a motor) are not clipped.
void saturate(const Model& model, OutVec tau);

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Where one rollout is written, steps + 1 rows each (views into caller-owned memory, e.g. the
// arrays returned to Python). Knot k = 0..steps at t = k dt; tau[k] is what acted during step k
// (the last row: the source at the final state); a[k] = aba(q_k, v_k, tau_k); energy = kinetic
// + potential [J].
struct Trajectory {
  Eigen::Map<RowMatrix> q, v, a, tau;
  Eigen::Map<Eigen::VectorXd> energy;
};

// Owning storage for one rollout (for C++ callers).
struct SimulationResult {
  Eigen::VectorXd t, energy;
  RowMatrix q, v, a, tau;
  long substeps = 0;  // dopri5: accepted substeps (others: steps)
  Trajectory view();  // sized for the last simulate()
};

// Simulates into `out` (sized (steps + 1, n)); returns the number of (sub)steps taken.
// Throws InvalidArgument on bad options or source, or if the state stops being finite
// (diverged; step too large?).
long simulate(const Model& model, const ConstVec& q0, const ConstVec& v0, const TorqueSource& source,
              const SimulationOptions& options, Trajectory out);
void simulate(const Model& model, const ConstVec& q0, const ConstVec& v0, const TorqueSource& source,
              const SimulationOptions& options, SimulationResult& result);

// B rollouts stored one after the other: q (B, steps + 1, nq), v, a, tau (B, steps + 1, nv),
// energy (B, steps + 1), all row-major.
struct Trajectories {
  double *q, *v, *a, *tau, *energy;
  Trajectory rollout(const Model& model, int steps, long b) const;
};

// Rollout b starts at row b of q0 / v0 (a table of one row is shared) and is driven by
// sources[b] (or sources[0] for all). Runs on up to `threads` threads (0: all cores; fewer
// when the system cannot start more; one when a source is not thread-safe). B = 0 does nothing.
// Throws the error of the first failing rollout, prefixed with "rollout b: ".
void simulate_batch(const Model& model, long B, const Eigen::Ref<const RowMatrix>& q0,
                    const Eigen::Ref<const RowMatrix>& v0,
                    const std::vector<std::shared_ptr<const TorqueSource>>& sources,
                    const SimulationOptions& options, const Trajectories& out, int threads);

}  // namespace pyoptc
