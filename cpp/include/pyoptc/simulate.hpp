#pragma once
// Forward-dynamics simulation in C++: x = (q, v), dx/dt = (qdot(q, v), aba(q, v, tau)).
#include <algorithm>

#include "pyoptc/contact.hpp"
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
  int record_every = 1;              // record knots 0, k, 2k, ... and the last (see Trajectory)
  // What the robot can touch (nullptr: free space). A step in which a contact can touch is semi-implicit
  // Euler with impulses (velocity-level time stepping, time_stepping.hpp), whatever the method; the method
  // (euler, semi_implicit_euler, rk4) integrates the steps without contact. dopri5 and sensitivities are
  // refused with contacts.
  std::shared_ptr<const ContactGeometry> contacts;
};

// Throws InvalidArgument unless dt > 0 is finite, steps >= 1, rtol, atol > 0, record_every >= 1.
void check_options(const SimulationOptions& options);

// Rows of a recorded rollout: knots 0, k, 2k, ... (k = record_every) and the final knot `steps`
// (once, also when steps is not a multiple of k): ceil(steps / k) + 1.
long recorded_knots(const SimulationOptions& options);

// The step index of recorded row j: min(j k, steps).
inline long recorded_step(const SimulationOptions& options, long j) {
  return std::min(j * long(options.record_every), long(options.steps));
}

// Jacobians of the final state x_N = (q_N, v_N) of an open-loop rollout, by the chain rule
// through every integrator step (euler, semi_implicit_euler, rk4). q is differentiated in the
// tangent space (integrate.hpp: q (+) d, d in R^nv), so x has 2 nv coordinates (d_q, d_v).
// dx_dtau's column block r (nv columns) is d x_N / d (row r of the torque table), R rows as given
// (a step uses row min(k, R - 1), or rows k and k + 1 when interpolated linearly; a one-row table
// is a constant torque). Saturation: slope 1 inside the limits, 0 where clipped or passive.
// Friction and armature enter through aba_derivatives (derivatives.hpp).
struct Sensitivities {
  Eigen::MatrixXd dx_dx0;   // (2 nv, 2 nv)
  Eigen::MatrixXd dx_dtau;  // (2 nv, R nv)
};

// tau clipped to +-effort_limit on an actuated joint (an infinite limit, or 0 — a URDF effort
// attribute left out, as pyoptc.ocp reads it — clips nothing), to 0 on a passive joint (no
// motor); a floating base's 6 coordinates (a wrench, not a motor) are not clipped.
void saturate(const Model& model, OutVec tau);

// d saturate(tau) / d tau, diagonal: 1 where tau passes unclipped (strictly inside the limits, or
// no limit), 0 where it is clipped or the joint is passive.
Eigen::VectorXd saturation_slope(const Model& model, const ConstVec& tau);

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Where one rollout is written, recorded_knots(options) rows each (views into caller-owned
// memory, e.g. the arrays returned to Python). Row j holds knot k = recorded_step(j) at t = k dt;
// tau[j] is what acted during step k (the last row: the source at the final state);
// a[j] = aba(q_k, v_k, tau_k); energy = kinetic + potential [J]. (record_every = 1: row k = knot k.)
// With contacts, also per row and contact slot: its mean force over the step [N] (world axes, on the robot;
// contact_forces: rows x 3 slots) and whether it pushed (contact_active: rows x slots); a[j] then includes
// the contact impulses, (v_{k+1} - v_k) / dt. The last row: the step that would follow the final state.
struct Trajectory {
  Eigen::Map<RowMatrix> q, v, a, tau;
  Eigen::Map<Eigen::VectorXd> energy;
  double* contact_forces = nullptr;
  bool* contact_active = nullptr;
};

// Owning storage for one rollout (for C++ callers).
struct SimulationResult {
  Eigen::VectorXd t, energy;  // t: the recorded knots' times [s]
  RowMatrix q, v, a, tau;
  RowMatrix contact_forces;                                    // (rows, 3 slots), with contacts
  Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> contact_active;  // (rows, slots)
  long substeps = 0;  // dopri5: accepted substeps (others: steps)
  Trajectory view();  // sized for the last simulate()
};

// Simulates into `out` (sized (recorded_knots(options), n)); returns the number of (sub)steps taken.
// With `sensitivities`, also fills them (memory: steps (nq + nv) (nq + 3 nv) doubles); then the
// source must be an OpenLoop table and the method not dopri5.
// Throws InvalidArgument on bad options or source, or if the state stops being finite
// (diverged; step too large?).
long simulate(const Model& model, const ConstVec& q0, const ConstVec& v0, const TorqueSource& source,
              const SimulationOptions& options, Trajectory out, Sensitivities* sensitivities = nullptr);
void simulate(const Model& model, const ConstVec& q0, const ConstVec& v0, const TorqueSource& source,
              const SimulationOptions& options, SimulationResult& result);

// B rollouts stored one after the other: q (B, rows, nq), v, a, tau (B, rows, nv), energy
// (B, rows), all row-major, rows = recorded_knots(options).
struct Trajectories {
  double *q, *v, *a, *tau, *energy;
  double* contact_forces = nullptr;  // (B, rows, 3 slots), with contacts
  bool* contact_active = nullptr;    // (B, rows, slots)
  long contact_slots = 0;
  Trajectory rollout(const Model& model, long rows, long b) const;
};

// Rollout b starts at row b of q0 / v0 (a table of one row is shared) and is driven by
// sources[b] (or sources[0] for all). Runs on up to `threads` threads (0: all cores; fewer
// when the system cannot start more; one when a source is not thread-safe). B = 0 does nothing.
// With `sensitivities` (B of them), rollout b fills sensitivities[b], as simulate does.
// Throws the error of the first failing rollout, prefixed with "rollout b: ".
void simulate_batch(const Model& model, long B, const Eigen::Ref<const RowMatrix>& q0,
                    const Eigen::Ref<const RowMatrix>& v0,
                    const std::vector<std::shared_ptr<const TorqueSource>>& sources,
                    const SimulationOptions& options, const Trajectories& out, int threads,
                    Sensitivities* sensitivities = nullptr);

}  // namespace pyoptc
