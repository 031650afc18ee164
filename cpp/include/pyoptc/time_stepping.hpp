#pragma once
// Time stepping with unilateral contacts and Coulomb friction: semi-implicit Euler with contact impulses
// (Moreau's time stepping, as MuJoCo, Drake's SAP and the Simple simulator do). Per step of dt, with
// a_free = M^-1 (tau - h) (RNEA's h, CRBA's M factored with the tree's sparsity: contact_dynamics.hpp; or ABA
// while no contact is near),
//   v+ = v + dt a_free + M^-1 J^T lambda,    q+ = q (+) dt v+,
// with, in a step where a contact can touch and a body turns, the velocity products of h taken at the step's
// mean velocity (v + v+) / 2 (one more solve; explicit ones make a spinning body gain energy),
// lambda the impulses of the contact points that can touch within the step, from the cone problem
// (cone_solver.hpp) on their velocities u = J v+ (Delassus operator G = J M^-1 J^T from the same factor),
// warm started from the previous step. Position stabilization by the
// normal velocity target: the gap phi at the end of the step, phi + dt u_n, is kept >= 0 (a contact closes
// exactly, a penetration is removed in one step). Restitution: the step after a contact lands, its normal
// velocity is driven to e times its speed before landing. simulate() calls step() at the start of every
// step and integrates the steps without contact by its own method; this class decides nothing about
// integration beyond that.
#include <memory>
#include <vector>

#include "pyoptc/cone_solver.hpp"
#include "pyoptc/contact.hpp"
#include "pyoptc/contact_dynamics.hpp"

namespace pyoptc {

class ContactStepper {
 public:
  // Throws InvalidArgument naming an unknown frame or one fixed to the world.
  ContactStepper(const Model& model, std::shared_ptr<const ContactGeometry> geometry, ConeSolverSettings settings = {});

  int slots() const { return int(frame_ids_.size()); }
  // Whether the last step had contacts that could touch (then its v+ came from their impulses: the step must
  // be taken as semi-implicit Euler, v+ = v + dt a, q+ = q (+) dt v+); otherwise a is dx/dt at (q, v).
  bool touches() const { return had_candidates_; }

  // The step's acceleration a = a_free + M^-1 J^T lambda / dt at (q, v, tau); leaves data.Xup at q (as aba
  // does: the simulator's energy reads them). Throws InvalidArgument for a singular M (naming the joint), and
  // on the first call for a start with a contact point deeper than start_penetration_tolerance (naming the
  // frame and the depth).
  void step(Data& data, const ConstVec& q, const ConstVec& v, const ConstVec& tau, double dt, OutVec a);

  // Of the last step, per slot: the mean contact force lambda / dt [N] (world axes, on the robot), and
  // whether the contact pushed (normal force > 0); the cone solver's sweeps and residual (0 without contact).
  const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>& forces() const { return force_; }
  bool active(int slot) const { return touching_[size_t(slot)]; }
  const ConeSolverResult& solver() const { return solver_; }

 private:
  void find_candidates(Data& data, double dt);
  void set_targets(const Data& data, const Data& motion, const ConstVec& v, double dt);
  void solve_contacts();
  void contact_jacobian(const Data& data);
  void record_impulse(int slot, int candidate, double dt);
  const Model& model_;
  std::shared_ptr<const ContactGeometry> geometry_;
  std::vector<int> frame_ids_;
  ConeSolver solver_cone_;
  Data scratch_;  // crba's workspace (the caller's data keeps the step's placements)
  ContactData cd_;
  bool started_ = false, had_candidates_ = false;
  std::vector<ContactPoint> points_;
  std::vector<int> candidates_;         // slots that can touch within this step
  std::vector<ConeContact> cone_, restitution_targets_;  // (the latter: with a landing's restitution)
  Eigen::VectorXd v_free_, v_mean_, u_free_, u_minus_, u_, lambda_;
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> impulse_, impulse_last_, force_;  // per slot
  std::vector<Motion> axis_;            // per dof: its motion axis in the world (contact_jacobian)
  std::vector<bool> touching_, pushed_; // per slot: pushed in the last step (pushed_: in this one)
  std::vector<bool> landed_;            // per slot: the last step was its first with a push
  std::vector<double> landing_speed_;   // per slot: its approach speed before that step [m/s]
  ConeSolverResult solver_;
};

}  // namespace pyoptc
