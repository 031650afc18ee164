// The shooting step with exact contacts (shooting_step.hpp). The position projection solves
//   r(mu) = c(q~ (+) B mu) - c(q) = 0,   rows p - p_ref per frame, and log(R R_ref^T) (world axes) for a surface,
// by Newton with the matrix G(q1) D1 B (D1 = d(q~ (+) w)/dw at w = B mu, integrate_derivatives; at the solution
// the log's Jacobian is 1, so G's world-aligned rows are r's). Its first matrix is the Delassus operator
// G M^-1 G^T at q~: refused when singular (proximal.hpp's pivot rule), the correction being then not unique.
// Jacobians, by the implicit function theorem on r = 0: with D0, D1 the Jacobians of q~ (+) w, K = D1 B,
// G1 = G(q1), G0 = G(q), S = (G1 K)^-1,
//   dq1 = (1 - K S G1) (D0 + D1 dw/dq~) dq~ + K S G0 dq,
// dw/dq~ = d(M^-1 G^T mu)/dq at fixed mu the curvature of the correction (contact_response_derivative,
// contact_derivatives.hpp; it is O(|mu|), the O(h^2) drift, but not negligible: without it the Jacobian is off
// by the drift's relative size). Before the projection, with da of constrained_dynamics_derivatives (or
// aba_derivatives) and E0, E1 the Jacobians of q (+) h v~,
//   dv~ = h da + dv,   dq~ = E0 dq + h E1 dv~;
// after it, dv1 = dvplus_dq dq1 + dvplus_dv dv~ (impulse_dynamics_derivatives at (q1, v~), restitution 0).
// The chain runs on one matrix per stage whose columns are (dq, dv, dtau) of the step's input.
// The rollout (shooting_rollout) chains the steps of a trajectory under the SQP's feedback, interval after interval.
#include "pyoptc/shooting_step.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "pyoptc/aba.hpp"
#include "pyoptc/contact_derivatives.hpp"
#include "pyoptc/derivatives.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/integrate.hpp"
#include "pyoptc/kinematics.hpp"
#include "pyoptc/tree_factorization.hpp"

namespace pyoptc {
namespace {

struct StepData {
  Eigen::VectorXd v_t, q_t, hv, q1, v1, w, mu, r, impulses;  // v~, q~, h v~, q1, v1, w = B mu, mu, c - c_ref
  std::vector<Vec3> p_ref;             // per held frame: its position at the interval's start
  std::vector<Mat3> R_ref;             // and orientation (surface)
  double scale = 1.0;                  // 1 + the largest coordinate of p_ref [m] (the tolerance's scale)
  Eigen::MatrixXd Bt, G, G0;           // (m, nv): B^T = G(q~) M(q~)^-1, G at the iterate, G(q)
  Eigen::MatrixXd D0, D1, K, A;        // (nv, nv) Jacobians of q~ (+) w, (nv, m) K = D1 B, (m, m) A = G K
  Eigen::LLT<Eigen::MatrixXd> llt;     // of G M^-1 G^T at q~ (the regularity test)
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  // derivatives: (nv, 3 nv) per stage, columns (dq, dv, dtau); (m, 3 nv) dlambda
  Eigen::MatrixXd da, dlambda, dv_t, dq_t, dq1, dv1;
  Eigen::MatrixXd E0, E1, C, KS, P, Pt, Iq, Iv, dimpulse;

  explicit StepData(const Model& model) { resize(model); }
  void resize(const Model& model) {
    const int nv = model.nv;
    v_t.resize(nv), q_t.resize(model.nq), hv.resize(nv), q1.resize(model.nq), v1.resize(nv), w.resize(nv);
    D0.resize(nv, nv), D1.resize(nv, nv);
  }
};

std::string number(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2g", x);
  return buf;
}

// out = D X for D of integrate_derivatives, block diagonal per joint (an orientation's or a free flyer's block, 1
// for a 1-dof joint): O(nv cols) instead of a dense product. A model with mimic joints (its maps mix the tree's
// joints) takes the dense one.
void tangent_product(const Model& model, const Eigen::MatrixXd& D, const Eigen::MatrixXd& X, Eigen::MatrixXd& out) {
  if (model.tree) {
    out.noalias() = D * X;
    return;
  }
  out.resize(X.rows(), X.cols());
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int iv = model.idx_v[size_t(i)], n = model.nv_joint[size_t(i)];
    if (n == 1)
      out.row(iv) = D(iv, iv) * X.row(iv);
    else
      out.middleRows(iv, n).noalias() = D.block(iv, iv, n, n) * X.middleRows(iv, n);
  }
}

// s.r = c(q) - c_ref (the file comment) and s.G = G(q), by forward kinematics at q into data.
void constraint_residual(const Model& model, Data& data, ContactData& cd, const ConstVec& q, const HeldFrames& held,
                         StepData& s) {
  const int r = contact_rows(held.kind);
  forward_kinematics(model, data, q);
  s.r.resize(held.rows());
  for (size_t c = 0; c < held.frames.size(); ++c) {
    const Eigen::Matrix4d T = frame_pose(model, data, held.frames[c]);
    s.r.segment<3>(r * long(c)) = T.topRightCorner<3, 1>() - s.p_ref[c];
    if (r == 6)
      s.r.segment<3>(r * long(c) + 3) =
          rotation_log(Eigen::Quaterniond(Mat3(T.topLeftCorner<3, 3>() * s.R_ref[c].transpose())));
  }
  held_jacobian(model, data, cd, held, s.G);
}

// q1 = q~ (+) B mu with c(q1) = c(q) (the file comment) into s.q1, s.mu, s.w; s.Bt, s.G = G(q1), s.G0 = G(q).
void project_positions(const Model& model, Data& data, ContactData& cd, const ConstVec& q, const HeldFrames& held,
                       const ProjectionSettings& settings, StepData& s) {
  const int m = held.rows();
  // the targets: the held frames at the interval's start
  forward_kinematics(model, data, q);
  s.p_ref.resize(held.frames.size()), s.R_ref.resize(held.frames.size());
  s.scale = 1.0;
  for (size_t c = 0; c < held.frames.size(); ++c) {
    const Eigen::Matrix4d T = frame_pose(model, data, held.frames[c]);
    s.p_ref[c] = T.topRightCorner<3, 1>(), s.R_ref[c] = T.topLeftCorner<3, 3>();
    s.scale = std::max(s.scale, 1.0 + s.p_ref[c].cwiseAbs().maxCoeff());
  }
  held_jacobian(model, data, cd, held, s.G0);

  // r and G at q~, B^T = G(q~) M(q~)^-1, and the Delassus operator G B at q~ regular
  constraint_residual(model, data, cd, s.q_t, held, s);
  factor_mass_matrix(model, data, cd, s.q_t);
  s.Bt = s.G;
  solve_ltdl(cd.dof_parent, cd.M, s.Bt);
  s.A.noalias() = s.G * s.Bt.transpose();
  s.llt.compute(s.A);
  bool regular = s.llt.info() == Eigen::Success;
  for (int k = 0; regular && k < m; ++k)
    regular = s.llt.matrixLLT()(k, k) * s.llt.matrixLLT()(k, k) > regular_pivot_ratio * s.A(k, k);
  if (!regular)
    throw InvalidArgument("shooting_step: the held frames " + frame_list(model, held) +
                          " are redundant after the Euler step (G M^-1 G^T is singular: several points on one body, "
                          "or more constraint rows than the joints can move), so their position correction is not "
                          "unique; hold independent constraints (one surface instead of points on one body, fewer "
                          "frames)");

  // Newton on r(mu) = 0 from mu = 0
  const double tolerance = settings.tolerance * s.scale;
  s.mu.setZero(m), s.w.setZero(), s.q1 = s.q_t;
  for (int iteration = 0;; ++iteration) {
    if (iteration > 0) constraint_residual(model, data, cd, s.q1, held, s);
    const double error = s.r.lpNorm<Eigen::Infinity>();
    if (error <= tolerance) return;
    if (iteration == settings.max_iterations || !s.r.allFinite())
      throw InvalidArgument("shooting_step: the position projection of the held frames " + frame_list(model, held) +
                            " did not converge (|c(q1) - c(q)| = " + number(error) + " m | rad after " +
                            std::to_string(iteration) + " Newton iterations): the Euler step moves them too far "
                            "from where the interval began to be brought back along M^-1 G^T; take a smaller h or "
                            "velocities that keep the held frames at rest");
    integrate_derivatives(model, s.q_t, s.w, s.D0, s.D1);
    s.P = s.Bt.transpose();
    tangent_product(model, s.D1, s.P, s.K);
    s.A.noalias() = s.G * s.K;
    s.lu.compute(s.A);
    s.mu -= s.lu.solve(s.r);
    s.w.noalias() = s.Bt.transpose() * s.mu;
    integrate_configuration(model, s.q_t, s.w, s.q1);
  }
}

void check_step(double h) {
  if (!(h > 0.0) || !std::isfinite(h))
    throw InvalidArgument("shooting_step: the step h must be positive and finite [s], got " + number(h));
}

}  // namespace

void shooting_step(const Model& model, Data& data, ContactData& cd, const ConstVec& q, const ConstVec& v,
                   const ConstVec& tau, double h, const HeldFrames& held, const HeldFrames& touching, OutVec q1,
                   OutVec v1, OutVec a, OutVec lambda, const ProjectionSettings& settings) {
  assert(fits(model, data, {{q1.size(), model.nq}, {v1.size(), model.nv}, {lambda.size(), held.rows()}}));
  check_step(h);
  Lent<StepData> s(model);
  if (held.frames.empty())
    aba(model, data, q, v, tau, a);
  else
    constrained_dynamics(model, data, cd, q, v, tau, held, a, lambda);
  s->v_t = v + h * a;
  s->hv = h * s->v_t;
  integrate_configuration(model, q, s->hv, s->q_t);
  if (held.frames.empty())
    s->q1 = s->q_t;
  else
    project_positions(model, data, cd, q, held, settings, *s);
  if (touching.frames.empty()) {
    s->v1 = s->v_t;
  } else {
    Lent<ContactData> ct(model);
    s->impulses.resize(touching.rows());
    impulse_dynamics(model, data, *ct, s->q1, s->v_t, touching, 0.0, s->v1, s->impulses);
  }
  q1 = s->q1, v1 = s->v1;
}

void shooting_step_derivatives(const Model& model, Data& data, ContactData& cd, const ConstVec& q, const ConstVec& v,
                               const ConstVec& tau, double h, const HeldFrames& held, const HeldFrames& touching,
                               OutVec q1, OutVec v1, OutVec a, OutVec lambda, OutMat dx1_dx, OutMat dx1_dtau,
                               OutMat da_dx, OutMat da_dtau, OutMat dlambda_dx, OutMat dlambda_dtau,
                               const ProjectionSettings& settings) {
  const int nv = model.nv, m = held.rows();
  assert(fits(model, data, {{q1.size(), model.nq}, {v1.size(), nv}, {lambda.size(), m}, {dx1_dx.rows(), 2 * nv},
                            {dx1_dx.cols(), 2 * nv}, {dx1_dtau.rows(), 2 * nv}, {dx1_dtau.cols(), nv},
                            {da_dx.rows(), nv}, {da_dx.cols(), 2 * nv}, {da_dtau.rows(), nv}, {da_dtau.cols(), nv},
                            {dlambda_dx.rows(), m}, {dlambda_dx.cols(), 2 * nv}, {dlambda_dtau.rows(), m},
                            {dlambda_dtau.cols(), nv}}));
  check_step(h);
  Lent<StepData> s(model);
  StepData& S = *s;
  // da, dlambda: columns (dq, dv, dtau)
  S.da.resize(nv, 3 * nv), S.dlambda.resize(m, 3 * nv);
  if (held.frames.empty()) {
    aba(model, data, q, v, tau, a);
    aba_derivatives(model, data, q, v, tau, S.da.leftCols(nv), S.da.middleCols(nv, nv), S.da.rightCols(nv));
  } else {
    constrained_dynamics_derivatives(model, data, cd, q, v, tau, held, a, lambda, S.da.leftCols(nv),
                                     S.da.middleCols(nv, nv), S.da.rightCols(nv), S.dlambda.leftCols(nv),
                                     S.dlambda.middleCols(nv, nv), S.dlambda.rightCols(nv));
  }
  // dv~ = h da + dv,  dq~ = E0 dq + h E1 dv~
  S.v_t = v + h * a;
  S.hv = h * S.v_t;
  integrate_configuration(model, q, S.hv, S.q_t);
  S.dv_t = h * S.da;
  S.dv_t.middleCols(nv, nv).diagonal().array() += 1.0;
  S.E0.resize(nv, nv), S.E1.resize(nv, nv);
  integrate_derivatives(model, q, S.hv, S.E0, S.E1);
  tangent_product(model, S.E1, S.dv_t, S.dq_t);
  S.dq_t *= h;
  S.dq_t.leftCols(nv) += S.E0;

  // dq1 = (1 - K S G1) (D0 + D1 dw/dq~) dq~ + K S G0 dq
  if (held.frames.empty()) {
    S.q1 = S.q_t;
    S.dq1 = S.dq_t;
  } else {
    project_positions(model, data, cd, q, held, settings, S);  // (S.G = G(q1))
    S.C.resize(nv, nv);
    contact_response_derivative(model, data, cd, S.q_t, held, S.mu, S.C);
    integrate_derivatives(model, S.q_t, S.w, S.D0, S.D1);
    S.P = S.Bt.transpose();
    tangent_product(model, S.D1, S.P, S.K);
    S.A.noalias() = S.G * S.K;
    S.lu.compute(S.A);
    S.KS.noalias() = S.K * S.lu.inverse();
    S.P.noalias() = -S.KS * S.G;
    S.P.diagonal().array() += 1.0;
    tangent_product(model, S.D1, S.C, S.Pt);
    S.Pt += S.D0;
    S.D0.noalias() = S.P * S.Pt;  // (D0 is free: the product's destination)
    S.dq1.noalias() = S.D0 * S.dq_t;
    S.dq1.leftCols(nv).noalias() += S.KS * S.G0;
  }

  // dv1 = dvplus_dq dq1 + dvplus_dv dv~
  if (touching.frames.empty()) {
    S.v1 = S.v_t;
    S.dv1 = S.dv_t;
  } else {
    Lent<ContactData> ct(model);
    const int mt = touching.rows();
    S.impulses.resize(mt), S.Iq.resize(nv, nv), S.Iv.resize(nv, nv), S.dimpulse.resize(mt, 2 * nv);
    impulse_dynamics_derivatives(model, data, *ct, S.q1, S.v_t, touching, 0.0, S.v1, S.impulses, S.Iq, S.Iv,
                                 S.dimpulse.leftCols(nv), S.dimpulse.rightCols(nv));
    S.dv1.noalias() = S.Iq * S.dq1;
    S.dv1.noalias() += S.Iv * S.dv_t;
  }

  q1 = S.q1, v1 = S.v1;
  dx1_dx.topRows(nv) = S.dq1.leftCols(2 * nv), dx1_dx.bottomRows(nv) = S.dv1.leftCols(2 * nv);
  dx1_dtau.topRows(nv) = S.dq1.rightCols(nv), dx1_dtau.bottomRows(nv) = S.dv1.rightCols(nv);
  da_dx = S.da.leftCols(2 * nv), da_dtau = S.da.rightCols(nv);
  dlambda_dx = S.dlambda.leftCols(2 * nv), dlambda_dtau = S.dlambda.rightCols(nv);
}

namespace {

// b (-) a for states x = (q, v) (nq + nv): difference_configuration on q, v_b - v_a.
void state_difference(const Model& model, const ConstVec& xa, const ConstVec& xb, OutVec d) {
  const int nq = model.nq, nv = model.nv;
  difference_configuration(model, xa.head(nq), xb.head(nq), d.head(nv));
  d.tail(nv) = xb.tail(nv) - xa.tail(nv);
}

// x (+) d (d (2 nv)) into out.
void state_sum(const Model& model, const ConstVec& x, const ConstVec& d, OutVec out) {
  const int nq = model.nq, nv = model.nv;
  integrate_configuration(model, x.head(nq), d.head(nv), out.head(nq));
  out.tail(nv) = x.tail(nv) + d.tail(nv);
}

}  // namespace

void shooting_rollout(const Model& model, Data& data, ContactData& cd, const ShootingSchedule& schedule,
                      const std::vector<int>& actuated, const ConstVec& tau_max, const ConstVec& x_start,
                      const ConstRows& x, const ConstRows& u, const ConstRows& dx, const ConstRows& du,
                      const ConstRows& gains, const ConstRows& gaps, double alpha, ShootingRollout& out) {
  const int nq = model.nq, nv = model.nv, nu = int(actuated.size());
  const long K = x.rows(), N = K - 1;
  assert(K >= 1 && long(schedule.held.size()) == K && long(schedule.touching.size()) == N);
  check_step(schedule.h);
  int m = 0;
  for (const HeldFrames& held : schedule.held) m = std::max(m, held.rows());
  out.x.resize(K, nq + nv), out.u.resize(K, nu), out.a.resize(K, nv), out.gaps.resize(K, 2 * nv);
  out.forces.setZero(K, m);
  Eigen::VectorXd x_bar(nq + nv), x1(nq + nv), dev(2 * nv), tau = Eigen::VectorXd::Zero(nv), ui(nu);
  for (long k = 0; k < K; ++k) {
    state_sum(model, x.row(k).transpose(), alpha * dx.row(k).transpose(), x_bar);  // x-_k
    if (k == 0) {
      out.x.row(0) = x_bar.transpose();
      state_difference(model, x_start, out.x.row(0).transpose(), out.gaps.row(0).transpose());
    }
    if (!out.x.row(k).allFinite())
      throw InvalidArgument("shooting_rollout: the state of knot " + std::to_string(k) + " is not finite");
    state_difference(model, x_bar, out.x.row(k).transpose(), dev);
    ui = u.row(k).transpose() + alpha * du.row(k).transpose() +
         Eigen::Map<const RowMatrix>(gains.row(k).data(), nu, 2 * nv) * dev;
    out.u.row(k) = ui.cwiseMax(-tau_max).cwiseMin(tau_max).transpose();
    for (int i = 0; i < nu; ++i) tau[actuated[size_t(i)]] = out.u(k, i);
    const HeldFrames& held = schedule.held[size_t(k)];
    const auto q = out.x.row(k).head(nq).transpose(), v = out.x.row(k).tail(nv).transpose();
    auto a = out.a.row(k).transpose();
    auto lambda = out.forces.row(k).head(held.rows()).transpose();
    if (k == N) {
      if (held.frames.empty())
        aba(model, data, q, v, tau, a);
      else
        constrained_dynamics(model, data, cd, q, v, tau, held, a, lambda);
      break;
    }
    shooting_step(model, data, cd, q, v, tau, schedule.h, held, schedule.touching[size_t(k)], x1.head(nq),
                  x1.tail(nv), a, lambda);
    if (alpha < 1.0)
      state_sum(model, x1, (1.0 - alpha) * gaps.row(k + 1).transpose(), out.x.row(k + 1).transpose());
    else
      out.x.row(k + 1) = x1.transpose();
    state_difference(model, x1, out.x.row(k + 1).transpose(), out.gaps.row(k + 1).transpose());
  }
}

}  // namespace pyoptc
