// Derivatives of the constrained dynamics (contact_derivatives.hpp). Per held frame, the world-aligned force
// lambda = R mu (R the body's orientation, mu the same force in body axes, moments alike for a surface); the KKT
// system at fixed tau,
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

  explicit ContactDerivativeData(const Model& model) { resize(model); }
  void resize(const Model& model) {
    fext.resize(size_t(model.n_bodies()));
    dID.resize(model.nv, 2 * model.nv), Minv.resize(model.nv, model.nv);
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
};

std::string redundant_message(const Model& model, const HeldFrames& held) {
  return "constrained_dynamics_derivatives: the held frames " + frame_list(model, held) +
         " are redundant at this state (G = J M^-1 J^T is singular: several points on one body, or more "
         "constraint rows than the joints can move), and the derivatives of their minimum-norm forces are not "
         "computed; hold independent constraints (one surface instead of points on one body, fewer frames), or "
         "differentiate constrained_dynamics by finite differences";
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
  if (!cd.system.regular) throw InvalidArgument(redundant_message(model, held));
  Lent<ContactDerivativeData> w(model);
  Lent<DerivativeData> d(model);

  // dID/dx |body-fixed: rnea_derivatives at (q, v, a) with the contact forces as body-frame external forces
  // (force E f, moment E n + r x E f about the body origin; r the frame origin in body coordinates).
  forward_kinematics(model, data, q);  // (constrained_dynamics leaves crba's scratch in data)
  std::fill(w->fext.begin(), w->fext.end(), Force::Zero());
  for (size_t c = 0; c < held.frames.size(); ++c) {
    const Frame& F = model.frames[size_t(held.frames[c])];
    const Mat3& E = data.X0[size_t(F.body)].E;
    const Vec3 f = E * lambda.segment<3>(r * long(c));
    Vec3 n = F.X.r.cross(f);
    if (r == 6) n += E * lambda.segment<3>(r * long(c) + 3);
    w->fext[size_t(F.body)] += Force(n, f);
  }
  rnea_derivatives(model, *d, q, v, a, w->dID.leftCols(nv), w->dID.rightCols(nv), w->fext.data());

  // Per frame, per dof k on its body's path: dalpha/dq, dalpha/dv, and the turn of the world-aligned forces.
  w->dalpha.setZero(m, 2 * nv), w->turn.setZero(m, nv);
  for (size_t c = 0; c < held.frames.size(); ++c) {
    const Frame& F = model.frames[size_t(held.frames[c])];
    const int i = F.body, row = r * int(c);
    const Transform& X = d->X0[size_t(i)];
    const Motion &vi = d->v[size_t(i)], &ai = d->a[size_t(i)];
    FrameMotion frame{X.r + X.E.transpose() * F.X.r, vi.w, ai.w, Vec3::Zero(), r == 3};
    frame.vp = vi.v + vi.w.cross(frame.p);
    for (int k = model.idx_v[i] + model.nv_joint[i] - 1; k >= 0; k = d->dof_parent[size_t(k)]) {
      const Motion& Jk = d->J[size_t(k)];
      const Motion& psi = d->psi[size_t(k)];
      frame.change(cross(Jk, vi) - psi, cross(Jk, ai) - d->alpha[size_t(k)] - cross(psi, vi),
                   Jk.v + Jk.w.cross(frame.p), w->dalpha.col(k).segment(row, r));
      frame.change(Jk, cross(Jk, vi) - d->chi[size_t(k)], Vec3::Zero(), w->dalpha.col(nv + k).segment(row, r));
      for (int e = 0; e < r; e += 3) w->turn.col(k).segment<3>(row + e) = Jk.w.cross(lambda.segment<3>(row + e));
    }
  }

  // The KKT solve with constrained_dynamics' factors: M = L^T D L in cd.M, G's Cholesky factor in cd.system;
  // x = q and v side by side (one product each).
  const auto& G = cd.system.cholesky();
  inverse_ltdl(model, cd.dof_parent, cd.dof_body, cd.M, w->Minv);
  w->JMinv.noalias() = cd.J * w->Minv;
  w->rhs.noalias() = w->JMinv * w->dID;
  w->rhs -= w->dalpha;
  w->dlambda = G.solve(w->rhs);                      // G R dmu = J M^-1 dID - dalpha
  w->da.noalias() = w->JMinv.transpose() * w->dlambda;
  w->da.noalias() -= w->Minv * w->dID;               // da = M^-1 (J^T R dmu - dID)
  w->dlambda.leftCols(nv) += w->turn;                // dlambda/dq = R dmu/dq + w_k x lambda
  da_dq = w->da.leftCols(nv), da_dv = w->da.rightCols(nv);
  dlambda_dq = w->dlambda.leftCols(nv), dlambda_dv = w->dlambda.rightCols(nv);
  w->rhs = G.solve(w->JMinv);
  w->rhs *= -1.0;                                    // G dlambda = -J M^-1
  w->Minv.noalias() += w->JMinv.transpose() * w->rhs;  // da = M^-1 (1 + J^T dlambda)
  da_dtau = w->Minv;
  dlambda_dtau = w->rhs;
}

}  // namespace pyoptc
