// Constrained and impulse dynamics (contact_dynamics.hpp). With a_free = M^-1 (tau - h) and G = J M^-1 J^T,
// M = L^T D L factored with the tree's sparsity (tree_factorization.hpp), the KKT system
//   [M  J^T] [ a     ]   [tau - h]
//   [J   0 ] [-lambda] = [-Jdot v]
// reduces to G lambda = -(J a_free + Jdot v), a = a_free + M^-1 J^T lambda (Featherstone, RBDA sec. 8.1).
// h and Jdot v come from one RNEA at a = 0: Jdot v from the classical body accelerations it carries
// (rnea.cpp), gravity taken out again. The CasADi twin (pyoptc/symbolic/contact_dynamics.py) is the same code.
#include "pyoptc/contact_dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "pyoptc/crba.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/kinematics.hpp"
#include "pyoptc/rnea.hpp"
#include "pyoptc/tree_factorization.hpp"

namespace pyoptc {

std::string frame_list(const Model& model, const HeldFrames& held) {
  std::string s;
  for (int f : held.frames) s += (s.empty() ? "'" : ", '") + model.frames[size_t(f)].name + "'";
  return s;
}

namespace {

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

// The rows of b for one frame: its acceleration at a = 0 (see constrained_dynamics), world axes, after
// rnea(q, v, 0) and world_placements. Jf: the frame's rows of J, for the velocity of its origin.
void frame_drift(const Model& model, const Data& data, int frame, ContactKind kind, const Eigen::Ref<const Eigen::MatrixXd>& Jf,
                 const ConstVec& v, Eigen::Ref<Eigen::VectorXd> b) {
  const Vec3 pdd = origin_drift(model, data, data, frame);
  if (kind == ContactKind::point) {
    b = pdd;
    return;
  }
  // the frame's spatial acceleration at its origin: (pdd - omega x pd, alpha), world axes
  const int body = model.frames[size_t(frame)].body;
  const Mat3 Et = data.X0[size_t(body)].E.transpose();
  const Vec3 omega = Et * data.w[size_t(body)], pd = Jf.topRows(3) * v;
  b.head(3) = pdd - omega.cross(pd);
  b.tail(3) = Et * data.a[size_t(body)].w;
}

// cd.lambda = the solution of G lambda = -b, or InvalidArgument naming the frames and the constraint.
void solve_or_throw(const Model& model, ContactData& cd, const HeldFrames& held, const ProximalSettings& settings,
                    const char* constraint) {
  if (cd.system.solve(cd.G, cd.b, cd.lambda, settings)) return;
  throw InvalidArgument("the held frames " + frame_list(model, held) + " cannot all satisfy " + constraint +
                        " at this state: the contact constraints are redundant and inconsistent (|G lambda + b| = " +
                        number(cd.system.residual) + " after " + std::to_string(settings.max_iterations) +
                        " proximal iterations; several point contacts on one body, or more constraint rows than the "
                        "joints can satisfy, need velocities that keep every held frame at rest)");
}

}  // namespace

Vec3 origin_drift(const Model& model, const Data& placements, const Data& motion, int frame) {
  const Frame& F = model.frames[size_t(frame)];
  const Vec3& r = F.X.r;  // the frame origin in body coordinates
  const Vec3& w = motion.w[size_t(F.body)];
  const Motion& ab = motion.a[size_t(F.body)];
  // pdd = E^T (a_o + alpha x r + w x (w x r)) + g: the classical acceleration of the origin, world axes
  return placements.X0[size_t(F.body)].E.transpose() * (ab.v + ab.w.cross(r) + centripetal(w, r)) + model.gravity;
}

void check_held_frames(const Model& model, const HeldFrames& held) {
  if (held.frames.empty()) throw InvalidArgument("no frames to hold: give at least one contact frame");
  if (model.tree) throw InvalidArgument(mimic_not_supported);
  for (size_t k = 0; k < held.frames.size(); ++k) {
    const int f = held.frames[k];
    if (f < 0 || f >= int(model.frames.size())) throw InvalidArgument("contact frame index out of range");
    const std::string& name = model.frames[size_t(f)].name;
    if (model.frames[size_t(f)].body < 0)
      throw InvalidArgument("contact frame '" + name + "' is fixed to the world (no joint moves it): holding it "
                            "constrains nothing; give frames of moving links");
    if (std::find(held.frames.begin(), held.frames.begin() + long(k), f) != held.frames.begin() + long(k))
      throw InvalidArgument("contact frame '" + name + "' is listed twice");
  }
}

void held_frame_jacobian(const Model& model, Data& data, ContactData& cd, int frame, ContactKind kind,
                         Eigen::Ref<Eigen::MatrixXd> J) {
  frame_jacobian(model, data, frame, Reference::world_aligned, cd.J6);
  J = cd.J6.topRows(contact_rows(kind));
}

void held_jacobian(const Model& model, Data& data, ContactData& cd, const HeldFrames& held, Eigen::MatrixXd& J) {
  const int r = contact_rows(held.kind);
  J.resize(held.rows(), model.nv);
  for (size_t k = 0; k < held.frames.size(); ++k)
    held_frame_jacobian(model, data, cd, held.frames[k], held.kind, J.middleRows(r * long(k), r));
}

void ContactData::resize(const Model& model) {
  M.resize(model.nv, model.nv), rigid.resize(model.nv), h.resize(model.nv), a_free.resize(model.nv);
  J6.resize(6, model.nv), response.resize(model.nv);
  dof_tree(model, dof_parent, dof_body);
}

void factor_mass_matrix(const Model& model, Data& data, ContactData& cd, const ConstVec& q) {
  crba(model, data, q, cd.M);
  cd.rigid = cd.M.diagonal();
  factor_ltdl(model, cd.dof_parent, cd.dof_body, cd.rigid, cd.M);
}

void free_acceleration(const Model& model, Data& data, ContactData& cd, const ConstVec& q, const ConstVec& tau) {
  factor_mass_matrix(model, data, cd, q);
  free_acceleration_from_factor(cd, tau);
}

void free_acceleration_from_factor(ContactData& cd, const ConstVec& tau) {
  cd.a_free = tau - cd.h;
  solve_ltdl(cd.dof_parent, cd.M, Eigen::Map<Eigen::MatrixXd>(cd.a_free.data(), 1, cd.a_free.size()));
}

void delassus(ContactData& cd) {
  // G = J L^-1 D^-1 L^-T J^T = W W^T,  W = J L^-1 D^-1/2
  cd.W = cd.J;
  solve_lt(cd.dof_parent, cd.M, cd.W);
  const long m = cd.W.rows();
  for (long k = 0; k < cd.W.cols(); ++k) {
    const double s = 1.0 / std::sqrt(cd.M(k, k));
    double* w = cd.W.data() + k * m;
    for (long r = 0; r < m; ++r) w[r] *= s;
  }
  cd.G.noalias() = cd.W.lazyProduct(cd.W.transpose());  // (coefficient-wise: a GEMM's packing costs more here)
}

void add_contact_response(ContactData& cd, const Eigen::Ref<const Eigen::VectorXd>& lambda, double scale, OutVec out) {
  cd.response.noalias() = cd.W.transpose() * lambda;
  for (long k = 0; k < cd.response.size(); ++k) cd.response[k] /= std::sqrt(cd.M(k, k));
  solve_l(cd.dof_parent, cd.M, Eigen::Map<Eigen::MatrixXd>(cd.response.data(), 1, cd.response.size()));
  out += scale * cd.response;
}

void constrained_dynamics(const Model& model, Data& data, ContactData& cd, const ConstVec& q, const ConstVec& v,
                          const ConstVec& tau, const HeldFrames& held, OutVec a, OutVec lambda,
                          const ProximalSettings& settings) {
  assert(fits(model, data, {{q.size(), model.nq}, {v.size(), model.nv}, {tau.size(), model.nv}, {a.size(), model.nv},
                            {lambda.size(), held.rows()}}));
  check_held_frames(model, held);
  rnea(model, data, q, v, data.zero, cd.h);  // h, and the body accelerations at a = 0 and angular velocities
  world_placements(model, data);
  held_jacobian(model, data, cd, held, cd.J);
  const int r = contact_rows(held.kind);
  cd.b.resize(held.rows());
  for (size_t k = 0; k < held.frames.size(); ++k)
    frame_drift(model, data, held.frames[k], held.kind, cd.J.middleRows(r * long(k), r), v, cd.b.segment(r * long(k), r));
  free_acceleration(model, data, cd, q, tau);  // (crba's scratch: data's placements are no longer needed)
  cd.b.noalias() += cd.J * cd.a_free;  // b = J a_free + Jdot v
  delassus(cd);
  solve_or_throw(model, cd, held, settings, "J a = -Jdot v");
  a = cd.a_free;
  add_contact_response(cd, cd.lambda, 1.0, a);
  lambda = cd.lambda;
}

void impulse_dynamics(const Model& model, Data& data, ContactData& cd, const ConstVec& q, const ConstVec& v_minus,
                      const HeldFrames& held, double restitution, OutVec v_plus, OutVec impulses,
                      const ProximalSettings& settings) {
  assert(fits(model, data, {{q.size(), model.nq}, {v_minus.size(), model.nv}, {v_plus.size(), model.nv},
                            {impulses.size(), held.rows()}}));
  check_held_frames(model, held);
  if (!(restitution >= 0.0 && restitution <= 1.0))
    throw InvalidArgument("restitution must be in [0, 1], got " + number(restitution));
  forward_kinematics(model, data, q);
  held_jacobian(model, data, cd, held, cd.J);
  cd.b.noalias() = (1.0 + restitution) * (cd.J * v_minus);  // J v_plus = -e J v_minus
  factor_mass_matrix(model, data, cd, q);
  delassus(cd);
  solve_or_throw(model, cd, held, settings, "J v_plus = -restitution J v_minus");
  v_plus = v_minus;
  add_contact_response(cd, cd.lambda, 1.0, v_plus);
  impulses = cd.lambda;
}

}  // namespace pyoptc
