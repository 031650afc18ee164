// Contact time stepping (time_stepping.hpp): which contacts can touch, their cone problem, the impulses.
#include "pyoptc/time_stepping.hpp"

#include <algorithm>

#include "pyoptc/aba.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/kinematics.hpp"
#include "pyoptc/rnea.hpp"

namespace pyoptc {

ContactStepper::ContactStepper(const Model& model, std::shared_ptr<const ContactGeometry> geometry,
                               ConeSolverSettings settings)
    : model_(model), geometry_(std::move(geometry)), solver_cone_(settings), scratch_(model), cd_(model) {
  if (!geometry_) throw InvalidArgument("no contact geometry given");
  frame_ids_ = contact_frame_ids(model, *geometry_);
  const size_t S = frame_ids_.size();
  impulse_.setZero(long(S), 3), impulse_last_.setZero(long(S), 3), force_.setZero(long(S), 3);
  axis_.resize(size_t(model.nv));
  touching_.assign(S, false), pushed_.assign(S, false), landed_.assign(S, false), landing_speed_.assign(S, 0.0);
  v_free_.resize(model.nv);
}

void ContactStepper::step(Data& data, const ConstVec& q, const ConstVec& v, const ConstVec& tau, double dt, OutVec a) {
  const Model& model = model_;
  // a_free = M^-1 (tau - h): by RNEA and the factor of M when the last step had contacts to solve (the factor
  // serves them too), else by ABA (cheaper alone, and a step without contact is then the free simulator's to
  // the bit); both leave data.Xup at q.
  const bool factored = had_candidates_;
  if (factored) {
    rnea(model, data, q, v, data.zero, cd_.h);
    free_acceleration(model, scratch_, cd_, q, tau);
    a = cd_.a_free;
  } else {
    aba(model, data, q, v, tau, a);
  }
  world_placements(model, data);
  if (!started_) check_start(model, data, *geometry_, frame_ids_, points_), started_ = true;
  geometry_->points(model, data, frame_ids_, points_);
  v_free_ = v + dt * a;
  find_candidates(data, dt);
  solver_ = ConeSolverResult();
  std::fill(pushed_.begin(), pushed_.end(), false);
  force_.setZero(), impulse_last_.swap(impulse_), impulse_.setZero();
  const int m = int(candidates_.size());
  had_candidates_ = m > 0;
  if (m > 0) {
    const Data* motion = &data;  // where rnea(q, v, 0) left the body accelerations at a = 0
    if (!factored) {             // (a contact came closer than the last step foresaw)
      factor_mass_matrix(model, scratch_, cd_, q);
      rnea(model, scratch_, q, v, scratch_.zero, cd_.h);
      motion = &scratch_;
    }
    contact_jacobian(data);
    delassus(cd_);
    u_minus_.noalias() = cd_.J * v;
    set_targets(data, *motion, v, dt);
    solve_contacts();
    // The velocity products at the step's mean velocity v + (v+ - v) / 2, once v+ is known, in a step that turns
    // a body (by more than a microradian): semi-implicit Euler's explicit ones make a spinning body gain
    // O(dt^2 |w x v|^2) energy a step.
    double turn = 0.0;
    for (int i = 0; i < model.n_bodies(); ++i) turn = std::max(turn, dt * data.w[i].norm());
    if (turn > 1e-6) {
      v_mean_ = v + 0.5 * dt * a;  // (v + v+) / 2 = v + dt (a_free + M^-1 J^T lambda / dt) / 2
      add_contact_response(cd_, lambda_, 0.5, v_mean_);
      rnea(model, scratch_, q, v_mean_, scratch_.zero, cd_.h);
      free_acceleration_from_factor(cd_, tau);
      a = cd_.a_free;
      v_free_ = v + dt * a;
      solve_contacts();
    }
    add_contact_response(cd_, lambda_, 1.0 / dt, a);
    for (int k = 0; k < m; ++k) record_impulse(candidates_[size_t(k)], k, dt);
  }
  for (size_t s = 0; s < pushed_.size(); ++s) landed_[s] = pushed_[s] && !touching_[s], touching_[s] = pushed_[s];
}

// The candidates' cone problem: normals, friction and normal velocity targets, the last step's impulses as
// the warm start. `motion`: rnea(q, v, 0)'s body accelerations (for kappa).
void ContactStepper::set_targets(const Data& data, const Data& motion, const ConstVec& v, double dt) {
  const Model& model = model_;
  const int m = int(candidates_.size());
  cone_.resize(size_t(m)), lambda_.resize(3 * m), u_.resize(3 * m);
  Vec3 base_drift = Vec3::Zero();  // the base's w x v_lin in world axes (a free flyer's velocity is in its frame)
  if (model.floating_base) base_drift = data.X0[0].E.transpose() * motion.w[0].cross(v.head<3>());
  for (int k = 0; k < m; ++k) {
    const int s = candidates_[size_t(k)];
    const ContactPoint& c = points_[size_t(s)];
    // The end-of-step gap phi + dt u_n + dt^2 / 2 kappa_n >= 0: kappa, the second-order motion of the sphere's
    // centre along q (+) t v, is the frame origin's acceleration at a = 0 without the base's w x v_lin, which
    // q (+) t v does not follow (without it a point of a spinning body lifts off by dt^2 |w|^2 r / 2 a step,
    // and chatters).
    const Vec3 kappa = origin_drift(model, data, motion, frame_ids_[size_t(s)]) - base_drift;
    cone_[size_t(k)] = {c.normal, c.friction, -c.gap / dt - 0.5 * dt * c.normal.dot(kappa)};
    lambda_.segment<3>(3 * k) = impulse_last_.row(s).transpose();  // warm start
  }
}

// lambda_ from the cone problem at the free velocity v_free_; the step after landing, Newton's impact at its
// start followed by the step's free motion: u_n >= e (landing speed) + (u_free - u_minus)_n.
void ContactStepper::solve_contacts() {
  u_free_.noalias() = cd_.J * v_free_;
  restitution_targets_.resize(cone_.size());
  for (size_t k = 0; k < cone_.size(); ++k) {
    const int s = candidates_[k];
    const ContactPoint& c = points_[size_t(s)];
    restitution_targets_[k] = cone_[k];
    if (landed_[size_t(s)] && c.restitution > 0.0)
      restitution_targets_[k].target =
          std::max(cone_[k].target, c.restitution * landing_speed_[size_t(s)] +
                                        c.normal.dot(u_free_.segment<3>(3 * long(k)) - u_minus_.segment<3>(3 * long(k))));
  }
  solver_ = solver_cone_.solve(cd_.G, u_free_, restitution_targets_, lambda_, u_);
}

// Candidates: the slots whose gap closes within the step at the free velocity, phi + dt u_n <= 0 (body
// velocities at v_free, v_i = Xup v_p + S v_free, into data.v).
void ContactStepper::find_candidates(Data& data, double dt) {
  const Model& model = model_;
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int p = model.parent[i];
    const Motion vJ = joint_velocity(model, i, v_free_);
    data.v[i] = p < 0 ? vJ : data.Xup[i].apply(data.v[p]) + vJ;
  }
  candidates_.clear();
  for (int s = 0; s < slots(); ++s) {
    const ContactPoint& c = points_[size_t(s)];
    const int b = model.frames[size_t(frame_ids_[size_t(s)])].body;
    const Transform& X0 = data.X0[size_t(b)];
    const Motion& vb = data.v[size_t(b)];
    const Vec3 r = X0.E * (c.point - X0.r);  // the contact point in body coordinates
    if (c.gap + dt * c.normal.dot(X0.E.transpose() * (vb.v + vb.w.cross(r))) <= 0.0) candidates_.push_back(s);
  }
}

// cd_.J, 3 rows per candidate: the velocity of its contact point p, sum over the dofs j on its body's path to
// the root of s_j.v + s_j.w x p, s_j = X0^-1 S_j the dof's motion axis in the world (each computed once).
void ContactStepper::contact_jacobian(const Data& data) {
  const Model& model = model_;
  cd_.J.setZero(3 * long(candidates_.size()), model.nv);
  for (int i = 0; i < model.n_bodies(); ++i)
    for (int k = model.idx_v[i]; k < model.idx_v[i] + model.nv_joint[i]; ++k) axis_[size_t(k)] = data.X0[i].apply_inverse(model.S[k]);
  for (size_t c = 0; c < candidates_.size(); ++c) {
    const int s = candidates_[c];
    const Vec3& p = points_[size_t(s)].point;
    for (int j = model.frames[size_t(frame_ids_[size_t(s)])].body; j >= 0; j = model.parent[j])
      for (int k = model.idx_v[j]; k < model.idx_v[j] + model.nv_joint[j]; ++k)
        cd_.J.block<3, 1>(3 * long(c), k) = axis_[size_t(k)].v + axis_[size_t(k)].w.cross(p);
  }
}

// The impulse of candidate k (slot s): its force, whether it pushed, and the speed it landed with.
void ContactStepper::record_impulse(int s, int k, double dt) {
  const Vec3 lambda = lambda_.segment<3>(3 * k);
  impulse_.row(s) = lambda.transpose(), force_.row(s) = lambda.transpose() / dt;
  const Vec3& n = points_[size_t(s)].normal;
  pushed_[size_t(s)] = n.dot(lambda) > 0.0;
  if (pushed_[size_t(s)] && !touching_[size_t(s)]) {  // landing: the speed at the touch, a fraction f into the
    const double un = n.dot(u_minus_.segment<3>(3 * k)), un_free = n.dot(u_free_.segment<3>(3 * k));  // step
    const double f = un < 0.0 ? std::clamp(points_[size_t(s)].gap / (-un * dt), 0.0, 1.0) : 0.0;  // (gap = f dt |u_n|)
    landing_speed_[size_t(s)] = std::max(0.0, -(un + f * (un_free - un)));  // (the free velocity interpolated)
  }
}

}  // namespace pyoptc
