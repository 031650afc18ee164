// Derivatives of the constrained and impulse dynamics (contact_derivatives.hpp). Per held frame, the world-aligned
// force lambda = R mu (R the body's orientation, mu the same force in body axes, moments alike for a surface); the
// KKT system at fixed tau,
//   ID(q, v, a, mu) = rnea(q, v, a, fext(mu)) = tau,   alpha(q, v, a) = J a + Jdot v = 0,
// ID the inverse dynamics with the contact forces held fixed in the bodies' frames (as rnea_derivatives
// differentiates fext) and alpha the frames' constraint acceleration (point: the classical acceleration of the
// origin; surface: its spatial acceleration, world-aligned), differentiated along x = q (tangent space) or v at
// the solution (a, lambda), with G = J M^-1 J^T (Budhiraja et al. 2018; Featherstone, RBDA sec. 8.1):
//   dID/dx + M da/dx - J^T R dmu/dx = 0,  dalpha/dx|_a + J da/dx = 0
//   =>  G R dmu/dx = J M^-1 dID/dx - dalpha/dx,   da/dx = M^-1 (J^T R dmu/dx - dID/dx),
//   G dlambda/dtau = -J M^-1,                      da/dtau = M^-1 (1 + J^T dlambda/dtau).
// The world-aligned forces also turn with their body: a perturbation of q_k on the frame's path turns the body by
// w_k (derivatives.cpp: the subtree moves rigidly by the twist J_k = (w_k, v_k)), so
//   dlambda/dq_k = R dmu/dq_k + w_k x lambda   (force and, for a surface, moment; 0 off the path).
// (Holding lambda fixed in world axes instead adds J^T (w_k x lambda) terms to dID/dq: in the range of J^T, they
// leave da/dq unchanged and give the same dlambda/dq.)
// dalpha/dx|_a: with the body's world velocity (w, v_o) and acceleration (wdot, a_o) and v_p = v_o + w x p,
//   alpha_lin = a_o + wdot x p (+ w x v_p for a point),  alpha_ang = wdot (surface),
// and derivatives.cpp's perturbations: q_k changes the body's velocity by J_k x v - psi_k, its acceleration by
// J_k x a - alpha_k - psi_k x v and p by dp = v_k + w_k x p; v_k changes them by J_k and J_k x v - chi_k (dp = 0).
//
// Impulse dynamics (impulse_dynamics_derivatives) is the same KKT system with the jump Dv = v_plus - v_minus in
// place of a and the constraint c = J (v_plus + e v_minus) = 0 on velocities:
//   ID(q, Dv, mu) = M Dv - J^T R mu = 0,   c(q, v_plus) = 0,
// where, rnea being affine in a, M Dv - J^T R mu = rnea(q, u, Dv, fext(mu)) - rnea(q, u, 0) at any u, and dID/dq
// is the difference of their rnea_derivatives (gravity and velocity terms cancel). With u = v_plus + e v_minus
// the second pass leaves the velocities that dc/dq|_v_plus needs: the frame's velocity rows (v_p, and w for a
// surface) change by those of the body velocity J_k x u - psi_k and of p as above. d/dv_minus: dID = -M,
// dc = e J, so G dLambda/dv_minus = -(1 + e) J and dv_plus/dv_minus = 1 + M^-1 J^T dLambda/dv_minus.
// The contact response w = M^-1 J^T lambda to a given lambda (contact_response_derivative) is that system's first
// row at zero velocities: M dw/dq = -d(M w - J^T lambda)/dq, one rnea pass without gravity at (v = 0, a = w),
// plus J^T (w_k x lambda) for lambda fixed in world axes.
#include "pyoptc/contact_derivatives.hpp"

#include <algorithm>
#include <string>

#include "pyoptc/derivatives_pass.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/kinematics.hpp"
#include "pyoptc/tree_factorization.hpp"

namespace pyoptc {
namespace {

struct ContactDerivativeData {
  std::vector<Force> fext;                  // per body: the contact forces, body frame
  Eigen::MatrixXd dID;                      // (nv, 2 nv) [dID/dq  dID/dv]
  Eigen::MatrixXd dalpha;                   // (m, 2 nv) [dalpha/dq  dalpha/dv]
  Eigen::MatrixXd turn;                     // (m, nv) w_k x lambda
  Eigen::MatrixXd Minv, JMinv;              // (nv, nv) M^-1, (m, nv) J M^-1
  Eigen::MatrixXd rhs, dlambda, da;         // (m, 2 nv), (m, 2 nv), (nv, 2 nv): products formed here, then copied
  Eigen::MatrixXd dtau0;                    // (nv, nv) the impulse's rnea_derivatives dtau/dq at a = 0
  Eigen::VectorXd u, jump;                  // (nv) the impulse's v_plus + e v_minus and v_plus - v_minus

  explicit ContactDerivativeData(const Model& model) { resize(model); }
  void resize(const Model& model) {
    fext.resize(size_t(model.n_bodies()));
    dID.resize(model.nv, 2 * model.nv), Minv.resize(model.nv, model.nv), dtau0.resize(model.nv, model.nv);
    u.resize(model.nv), jump.resize(model.nv);
  }
};

// The change of one frame's constraint acceleration (rows: 3 point, 6 surface; see the file comment) when its
// body's world velocity changes by dv, its acceleration by da and the origin p moves by dp.
struct FrameMotion {
  Vec3 p, w, wdot, vp;  // origin, angular velocity and acceleration, velocity of the origin (world)
  bool point;

  void change(const Motion& dv, const Motion& da, const Vec3& dp, Eigen::Ref<Eigen::VectorXd> out) const {
    Vec3 lin = da.v + da.w.cross(p) + wdot.cross(dp);
    if (point) lin += dv.w.cross(vp) + w.cross(dv.v + dv.w.cross(p) + w.cross(dp));
    out.head(3) = lin;
    if (!point) out.tail(3) = da.w;
  }
  // The change of its velocity rows (v_p, and w for a surface) for a body velocity change dv and a move dp.
  void velocity_change(const Motion& dv, const Vec3& dp, Eigen::Ref<Eigen::VectorXd> out) const {
    out.head(3) = dv.v + dv.w.cross(p) + w.cross(dp);
    if (!point) out.tail(3) = dv.w;
  }
};

std::string redundant_message(const Model& model, const HeldFrames& held, const std::string& algorithm) {
  return algorithm + "_derivatives: the held frames " + frame_list(model, held) +
         " are redundant at this state (G = J M^-1 J^T is singular: several points on one body, or more "
         "constraint rows than the joints can move), and the derivatives of their minimum-norm " +
         (algorithm == "impulse_dynamics" ? "impulses" : "forces") +
         " are not computed; hold independent constraints (one surface instead of points on one body, fewer "
         "frames), or differentiate " + algorithm + " by finite differences";
}

// w.fext: the contact forces (or impulses) lambda (world-aligned) as body-frame external forces: force E f,
// moment E n + r x E f about the body origin (r the frame origin in body coordinates), after forward_kinematics.
void body_forces(const Model& model, const Data& data, const HeldFrames& held, const ConstVec& lambda,
                 ContactDerivativeData& w) {
  const int r = contact_rows(held.kind);
  std::fill(w.fext.begin(), w.fext.end(), Force::Zero());
  for (size_t c = 0; c < held.frames.size(); ++c) {
    const Frame& F = model.frames[size_t(held.frames[c])];
    const Mat3& E = data.X0[size_t(F.body)].E;
    const Vec3 f = E * lambda.segment<3>(r * long(c));
    Vec3 n = F.X.r.cross(f);
    if (r == 6) n += E * lambda.segment<3>(r * long(c) + 3);
    w.fext[size_t(F.body)] += Force(n, f);
  }
}

// Runs change(frame, i, k, row) for every held frame (on body i, rows row .. row + r of lambda) and every dof k
// on its body's path, with the frame's motion from the passes in d, and fills w.turn = w_k x lambda there (the
// file comment).
template <class Change>
void on_frame_paths(const Model& model, const DerivativeData& d, const HeldFrames& held, const ConstVec& lambda,
                    ContactDerivativeData& w, Change change) {
  const int r = contact_rows(held.kind);
  w.turn.setZero(held.rows(), model.nv);
  for (size_t c = 0; c < held.frames.size(); ++c) {
    const Frame& F = model.frames[size_t(held.frames[c])];
    const int i = F.body, row = r * int(c);
    const Transform& X = d.X0[size_t(i)];
    const Motion &vi = d.v[size_t(i)], &ai = d.a[size_t(i)];
    FrameMotion frame{X.r + X.E.transpose() * F.X.r, vi.w, ai.w, Vec3::Zero(), r == 3};
    frame.vp = vi.v + vi.w.cross(frame.p);
    for (int k = model.idx_v[i] + model.nv_joint[i] - 1; k >= 0; k = d.dof_parent[size_t(k)]) {
      change(frame, i, k, row);
      const Vec3& wk = d.J[size_t(k)].w;
      for (int e = 0; e < r; e += 3) w.turn.col(k).segment<3>(row + e) = wk.cross(lambda.segment<3>(row + e));
    }
  }
}

// The KKT solve of the first `cols` columns of w.dID and w.dalpha with the factors the dynamics left in cd
// (M = L^T D L in cd.M, G's Cholesky factor in cd.system): G R dmu = J M^-1 dID - dalpha into w.dlambda,
// da = M^-1 (J^T R dmu - dID) into w.da; w.Minv = M^-1, w.JMinv = J M^-1.
void solve_kkt_derivatives(const Model& model, ContactData& cd, ContactDerivativeData& w, int cols) {
  inverse_ltdl(model, cd.dof_parent, cd.dof_body, cd.M, w.Minv);
  w.JMinv.noalias() = cd.J * w.Minv;
  w.rhs.noalias() = w.JMinv * w.dID.leftCols(cols);
  w.rhs -= w.dalpha.leftCols(cols);
  w.dlambda = cd.system.cholesky().solve(w.rhs);
  w.da.noalias() = w.JMinv.transpose() * w.dlambda;
  w.da.noalias() -= w.Minv * w.dID.leftCols(cols);
}

}  // namespace

void constrained_dynamics_derivatives(const Model& model, Data& data, ContactData& cd, const ConstVec& q,
                                      const ConstVec& v, const ConstVec& tau, const HeldFrames& held, OutVec a,
                                      OutVec lambda, OutMat da_dq, OutMat da_dv, OutMat da_dtau, OutMat dlambda_dq,
                                      OutMat dlambda_dv, OutMat dlambda_dtau) {
  const int nv = model.nv, m = held.rows(), r = contact_rows(held.kind);
  assert(fits(model, data, {{da_dq.rows(), nv}, {da_dq.cols(), nv}, {da_dv.rows(), nv}, {da_dv.cols(), nv},
                            {da_dtau.rows(), nv}, {da_dtau.cols(), nv}, {dlambda_dq.rows(), m}, {dlambda_dq.cols(), nv},
                            {dlambda_dv.rows(), m}, {dlambda_dv.cols(), nv}, {dlambda_dtau.rows(), m},
                            {dlambda_dtau.cols(), nv}}));
  constrained_dynamics(model, data, cd, q, v, tau, held, a, lambda);  // (refuses mimic models, bad frames)
  if (!cd.system.regular) throw InvalidArgument(redundant_message(model, held, "constrained_dynamics"));
  Lent<ContactDerivativeData> w(model);
  Lent<DerivativeData> d(model);

  // dID/dx |body-fixed: rnea_derivatives at (q, v, a) with the contact forces as body-frame external forces
  forward_kinematics(model, data, q);  // (constrained_dynamics leaves crba's scratch in data)
  body_forces(model, data, held, lambda, *w);
  rnea_derivatives(model, *d, q, v, a, w->dID.leftCols(nv), w->dID.rightCols(nv), w->fext.data());

  // Per frame, per dof k on its body's path: dalpha/dq, dalpha/dv (and the turn of the world-aligned forces).
  w->dalpha.setZero(m, 2 * nv);
  on_frame_paths(model, *d, held, lambda, *w, [&](const FrameMotion& frame, int i, int k, int row) {
    const Motion &Jk = d->J[size_t(k)], &psi = d->psi[size_t(k)], &vi = d->v[size_t(i)], &ai = d->a[size_t(i)];
    frame.change(cross(Jk, vi) - psi, cross(Jk, ai) - d->alpha[size_t(k)] - cross(psi, vi),
                 Jk.v + Jk.w.cross(frame.p), w->dalpha.col(k).segment(row, r));
    frame.change(Jk, cross(Jk, vi) - d->chi[size_t(k)], Vec3::Zero(), w->dalpha.col(nv + k).segment(row, r));
  });

  // x = q and v side by side (one product each)
  solve_kkt_derivatives(model, cd, *w, 2 * nv);
  w->dlambda.leftCols(nv) += w->turn;                // dlambda/dq = R dmu/dq + w_k x lambda
  da_dq = w->da.leftCols(nv), da_dv = w->da.rightCols(nv);
  dlambda_dq = w->dlambda.leftCols(nv), dlambda_dv = w->dlambda.rightCols(nv);
  w->rhs = cd.system.cholesky().solve(w->JMinv);
  w->rhs *= -1.0;                                    // G dlambda = -J M^-1
  w->Minv.noalias() += w->JMinv.transpose() * w->rhs;  // da = M^-1 (1 + J^T dlambda)
  da_dtau = w->Minv;
  dlambda_dtau = w->rhs;
}

void impulse_dynamics_derivatives(const Model& model, Data& data, ContactData& cd, const ConstVec& q,
                                  const ConstVec& v_minus, const HeldFrames& held, double restitution, OutVec v_plus,
                                  OutVec impulses, OutMat dvplus_dq, OutMat dvplus_dv, OutMat dimpulse_dq,
                                  OutMat dimpulse_dv) {
  const int nv = model.nv, m = held.rows(), r = contact_rows(held.kind);
  assert(fits(model, data, {{dvplus_dq.rows(), nv}, {dvplus_dq.cols(), nv}, {dvplus_dv.rows(), nv},
                            {dvplus_dv.cols(), nv}, {dimpulse_dq.rows(), m}, {dimpulse_dq.cols(), nv},
                            {dimpulse_dv.rows(), m}, {dimpulse_dv.cols(), nv}}));
  impulse_dynamics(model, data, cd, q, v_minus, held, restitution, v_plus, impulses);  // (refuses bad input)
  if (!cd.system.regular) throw InvalidArgument(redundant_message(model, held, "impulse_dynamics"));
  Lent<ContactDerivativeData> w(model);
  Lent<DerivativeData> d(model);

  // dID/dq = d(M Dv - J^T R mu)/dq = drnea(q, u, Dv, fext(mu))/dq - drnea(q, u, 0)/dq (dtau/dv: scratch)
  forward_kinematics(model, data, q);  // (impulse_dynamics leaves crba's scratch in data)
  body_forces(model, data, held, impulses, *w);
  w->u = v_plus + restitution * v_minus, w->jump = v_plus - v_minus;
  rnea_derivatives(model, *d, q, w->u, w->jump, w->dID.leftCols(nv), w->dID.rightCols(nv), w->fext.data());
  rnea_derivatives(model, *d, q, w->u, data.zero, w->dtau0, w->dID.rightCols(nv), nullptr);
  w->dID.leftCols(nv) -= w->dtau0;

  // Per frame, per dof k on its body's path: dc/dq at fixed v_plus, the frame's velocity rows of J u (the
  // passes' velocities are u's), and the turn of the world-aligned impulses.
  w->dalpha.setZero(m, nv);
  on_frame_paths(model, *d, held, impulses, *w, [&](const FrameMotion& frame, int i, int k, int row) {
    const Motion& Jk = d->J[size_t(k)];
    frame.velocity_change(cross(Jk, d->v[size_t(i)]) - d->psi[size_t(k)], Jk.v + Jk.w.cross(frame.p),
                          w->dalpha.col(k).segment(row, r));
  });

  solve_kkt_derivatives(model, cd, *w, nv);
  dvplus_dq = w->da;
  dimpulse_dq = w->dlambda + w->turn;                // dLambda/dq = R dmu/dq + w_k x Lambda
  dimpulse_dv = cd.system.cholesky().solve(cd.J);
  dimpulse_dv *= -(1.0 + restitution);               // G dLambda/dv_minus = -(1 + e) J
  dvplus_dv.setIdentity();
  dvplus_dv.noalias() += w->JMinv.transpose() * dimpulse_dv;  // 1 + M^-1 J^T dLambda/dv_minus
}

void contact_response_derivative(const Model& model, Data& data, ContactData& cd, const ConstVec& q,
                                 const HeldFrames& held, const ConstVec& lambda, OutMat dw_dq) {
  const int nv = model.nv;
  assert(fits(model, data, {{q.size(), model.nq}, {lambda.size(), held.rows()}, {dw_dq.rows(), nv},
                            {dw_dq.cols(), nv}}));
  Lent<ContactDerivativeData> w(model);
  Lent<DerivativeData> d(model);
  forward_kinematics(model, data, q);
  body_forces(model, data, held, lambda, *w);
  held_jacobian(model, data, cd, held, cd.J);
  factor_mass_matrix(model, data, cd, q);
  w->jump.noalias() = cd.J.transpose() * lambda;  // w = M^-1 J^T lambda
  solve_ltdl(cd.dof_parent, cd.M, Eigen::Map<Eigen::MatrixXd>(w->jump.data(), 1, nv));

  // d(M w - J^T R mu)/dq, mu = R^T lambda fixed in the bodies: rnea(q, 0, w, fext(mu)) without gravity
  rnea_derivatives(model, *d, q, data.zero, w->jump, w->dID.leftCols(nv), w->dID.rightCols(nv), w->fext.data(),
                   false);
  // lambda fixed in world axes instead: + J^T (w_k x lambda) (the file comment)
  on_frame_paths(model, *d, held, lambda, *w, [](const FrameMotion&, int, int, int) {});
  w->dID.leftCols(nv).noalias() += cd.J.transpose() * w->turn;
  // dw/dq = -M^-1 d(M w - J^T lambda)/dq (solve_ltdl works on the rows of the transpose)
  w->rhs = w->dID.leftCols(nv).transpose();
  solve_ltdl(cd.dof_parent, cd.M, w->rhs);
  dw_dq = -w->rhs.transpose();
}

}  // namespace pyoptc
