// Operational-space dynamics. With J the task Jacobian, xdd = J a + Jdot_v, and
// M a + C v + g = tau = J^T F (Khatib 1987):
//   Lambda^-1 = J M^-1 J^T,  Jbar^T = Lambda J M^-1,
//   Mx = Lambda,  Vx = Jbar^T C v - Lambda Jdot_v,  Gx = Jbar^T g.
// For a square nonsingular J, Jbar^T = J^-T and these are Craig's Mx = J^-T M J^-1,
// Vx = J^-T (C v - M J^-1 Jdot_v), Gx = J^-T g (Craig 3rd ed. sec. 6.9). Damped form:
// Lambda = (J M^-1 J^T + lambda^2 1)^-1, the damped least-squares inverse (Nakamura & Hanafusa
// 1986), which stays bounded at singular configurations at the price of F = Mx xdd + ... being
// approximate there. M^-1 is applied through the Cholesky factor M = L L^T: X = L^-1 J^T,
// J M^-1 J^T = X^T X. Joint friction is not included (a joint-space term: add Jbar^T friction).
#include "pyoptc/operational_space.hpp"

#include <cstdio>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "pyoptc/aba.hpp"
#include "pyoptc/crba.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/rnea.hpp"

namespace pyoptc {

void operational_space(const Model& model, Data& data, CoriolisData& cd, const ConstVec& q, const ConstVec& v,
                       int frame, Reference reference, const std::vector<int>& rows, double damping,
                       OperationalSpace& out) {
  assert(fits(model, data, {{q.size(), model.nq}, {v.size(), model.nv}}) && frame >= 0 &&
         frame < int(model.frames.size()));
  if (reference == Reference::world)
    throw InvalidArgument("operational_space: reference must be world_aligned or local (the task acceleration "
                          "is the classical acceleration of the frame origin)");
  if (!(damping >= 0.0) || !std::isfinite(damping))
    throw InvalidArgument("operational_space: damping must be finite and >= 0");
  const int n = model.nv, m = static_cast<int>(rows.size());
  // M^-1 is needed: a singular M is refused by the one rule of the package (aba's pivots against
  // singular_pivot_ratio, naming the joint), by an O(n) ABA at rest; then a Cholesky factor.
  {
    Eigen::VectorXd a(n);
    aba(model, data, q, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), a);
  }
  Eigen::MatrixXd M(n, n), Cm(n, n);
  Eigen::VectorXd g(n);
  crba(model, data, q, M);
  gravity(model, data, q, g);
  coriolis_matrix(model, data, cd, q, v, Cm);  // also fills data.X0 and cd.adot = dJ/dt v
  const Eigen::VectorXd Cv = Cm * v;

  Eigen::Matrix<double, 6, Eigen::Dynamic> J6(6, n);
  frame_jacobian(model, data, frame, reference, J6);
  // Jdot_v: classical acceleration of the frame origin p at a = 0, from the spatial one (world):
  //   pdd = adot.v + adot.w x p + w x (vo + w x p),  wd = adot.w
  const Frame& F = model.frames[frame];
  const Eigen::Matrix4d T = frame_pose(model, data, frame);
  const Vec3 p = T.topRightCorner<3, 1>();
  Vec6 a6 = Vec6::Zero();
  if (F.body >= 0) {
    const Motion& ad = cd.adot[F.body];
    const Motion& vb = cd.v[F.body];
    a6 << ad.v + ad.w.cross(p) + vb.w.cross(vb.v + vb.w.cross(p)), ad.w;
  }
  if (reference == Reference::local) {
    const Mat3 Rt = T.topLeftCorner<3, 3>().transpose();
    a6.head<3>() = Rt * a6.head<3>().eval();
    a6.tail<3>() = Rt * a6.tail<3>().eval();
  }
  out.J.resize(m, n);
  out.Jdot_v.resize(m);
  for (int r = 0; r < m; ++r) out.J.row(r) = J6.row(rows[r]), out.Jdot_v[r] = a6[rows[r]];

  const Eigen::LLT<Eigen::MatrixXd> L(M);
  if (L.info() != Eigen::Success)
    throw InvalidArgument("operational_space: the mass matrix is not positive definite at this configuration");
  const Eigen::MatrixXd X = L.matrixL().solve(out.J.transpose());  // L^-1 J^T
  Eigen::MatrixXd Linv = X.transpose() * X;                         // J M^-1 J^T
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Linv, Eigen::EigenvaluesOnly);
  const double lo = eig.eigenvalues().minCoeff(), hi = eig.eigenvalues().maxCoeff();
  out.condition = lo > 0 ? hi / lo : std::numeric_limits<double>::infinity();
  if (damping == 0.0 && !(out.condition <= max_condition)) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3g", out.condition);
    throw InvalidArgument("operational_space: frame '" + F.name + "' is at a singular configuration (condition number of "
                          "J M^-1 J^T = " + buf + " > 1e12" + (m > n ? ", more task rows than joints" : "") +
                          "); pass damping=lambda > 0 for (J M^-1 J^T + lambda^2 I)^-1, or choose fewer task rows");
  }
  Linv.diagonal().array() += damping * damping;
  const Eigen::LLT<Eigen::MatrixXd> LL(Linv);
  out.Mx = LL.solve(Eigen::MatrixXd::Identity(m, m));
  out.Mx = 0.5 * (out.Mx + out.Mx.transpose()).eval();
  // Jbar^T = Lambda J M^-1 = Lambda (M^-1 J^T)^T,  M^-1 J^T = L^-T X
  const Eigen::MatrixXd JbarT = out.Mx * L.matrixU().solve(X).transpose();
  out.Vx = JbarT * Cv - out.Mx * out.Jdot_v;
  out.Gx = JbarT * g;
}

}  // namespace pyoptc
