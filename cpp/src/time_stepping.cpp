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
  impulse_.setZero(long(S), 3), force_.setZero(long(S), 3);
  touching_.assign(S, false), pushed_.assign(S, false), landed_.assign(S, false), landing_speed_.assign(S, 0.0);
  v_free_.resize(model.nv);
}

void ContactStepper::step(Data& data, const ConstVec& q, const ConstVec& v, const ConstVec& tau, double dt, OutVec a) {
  const Model& model = model_;
  // a_free = M^-1 (tau - h): by RNEA and the factor of M when the last step had contacts to solve (the factor
  // serves them too), else by ABA (cheaper alone); both leave data.Xup at q.
  const bool factored = !started_ || had_candidates_;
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
  // Candidates: the slots whose gap closes within the step at the free velocity, phi + dt u_n <= 0
  // (body velocities at v_free, v_i = Xup v_p + S v_free, into data.v).
  v_free_ = v + dt * a;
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
  solver_ = ConeSolverResult();
  std::fill(pushed_.begin(), pushed_.end(), false);
  force_.setZero();
  const int m = int(candidates_.size());
  had_candidates_ = m > 0;
  if (m > 0) {
    if (!factored) factor_mass_matrix(model, scratch_, cd_, q);
    // J: the velocity of each contact point, v_p = v_o + w x (p - o) from the frame Jacobian at its origin o
    cd_.J.resize(3 * m, model.nv);
    for (int k = 0; k < m; ++k) {
      const int s = candidates_[size_t(k)], frame = frame_ids_[size_t(s)];
      frame_jacobian(model, data, frame, Reference::world_aligned, cd_.J6);
      const Frame& F = model.frames[size_t(frame)];
      const Transform& X0 = data.X0[size_t(F.body)];
      const Vec3 d = points_[size_t(s)].point - (X0.r + X0.E.transpose() * F.X.r);
      cd_.J.middleRows(3 * k, 3) = cd_.J6.topRows(3) - skew(d) * cd_.J6.bottomRows(3);
    }
    delassus(cd_);
    u_free_.noalias() = cd_.J * v_free_;
    u_minus_.noalias() = cd_.J * v;
    cone_.resize(size_t(m)), lambda_.resize(3 * m), u_.resize(3 * m);
    for (int k = 0; k < m; ++k) {
      const int s = candidates_[size_t(k)];
      const ContactPoint& c = points_[size_t(s)];
      // the end-of-step gap phi + dt u_n >= 0; the step after landing, u_n >= e (speed before landing)
      double target = -c.gap / dt;
      if (landed_[size_t(s)] && c.restitution > 0.0) target = std::max(target, c.restitution * landing_speed_[size_t(s)]);
      cone_[size_t(k)] = {c.normal, c.friction, target};
      lambda_.segment<3>(3 * k) = impulse_.row(s).transpose();  // warm start
    }
    solver_ = solver_cone_.solve(cd_.G, u_free_, cone_, lambda_, u_);
    add_contact_response(cd_, lambda_, 1.0 / dt, a);
    impulse_.setZero();
    for (int k = 0; k < m; ++k) {
      const int s = candidates_[size_t(k)];
      const Vec3 lambda = lambda_.segment<3>(3 * k);
      impulse_.row(s) = lambda.transpose(), force_.row(s) = lambda.transpose() / dt;
      pushed_[size_t(s)] = points_[size_t(s)].normal.dot(lambda) > 0.0;
      if (pushed_[size_t(s)] && !touching_[size_t(s)])
        landing_speed_[size_t(s)] = std::max(0.0, -points_[size_t(s)].normal.dot(u_minus_.segment<3>(3 * k)));
    }
  } else {
    impulse_.setZero();
  }
  for (size_t s = 0; s < pushed_.size(); ++s) landed_[s] = pushed_[s] && !touching_[s], touching_[s] = pushed_[s];
}

}  // namespace pyoptc
