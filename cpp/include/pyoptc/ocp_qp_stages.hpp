#pragma once
// The stages of solve_ocp_qp (ocp_qp.hpp) in its solver's form: each stage's rows split into inequalities
// G z <= beta (the general rows, then the bounds, whose barrier stays diagonal) and equalities E z = e, with the
// iterate and the workspace the solver sizes once per solve; prepare checks the problem's data (viewed, in any
// storage order: OcpQpStageView) and builds them, each stage's own copy of what the solver reads. Data and
// checks only: the interior point is in ocp_qp.cpp, and nothing here iterates.
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "pyoptc/ocp_qp.hpp"

namespace pyoptc::ocp_qp {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// One stage's rows, split: inequalities G z <= beta (row[j]: the stage row, sign[j]: +1 upper, -1 lower), the
// general ones first (the rows of G) and then the bounds (one nonzero coefficient, coef[i] on z[col[i]]: kept
// apart, so that their barrier is a diagonal term), and equalities E z = e (eq_row[i]: the stage row).
struct Rows {
  MatrixXd G, E;
  VectorXd beta, e;
  std::vector<int> row, sign, eq_row, col;
  std::vector<double> coef;

  Eigen::Index general() const { return G.rows(); }
  void times(const VectorXd& z, VectorXd& out) const {  // out = G z over every inequality
    out.head(general()).noalias() = G * z;
    for (size_t i = 0; i < col.size(); ++i) out[general() + static_cast<Eigen::Index>(i)] = coef[i] * z[col[i]];
  }
  void add_transpose_times(const VectorXd& v, VectorXd& out) const {  // out += G^T v
    out.noalias() += G.transpose() * v.head(general());
    for (size_t i = 0; i < col.size(); ++i) out[col[i]] += coef[i] * v[general() + static_cast<Eigen::Index>(i)];
  }
  void transpose_row(Eigen::Index j, Eigen::Ref<VectorXd> out) const {  // out = G_j^T, inequality j's coefficients
    if (j < general()) {
      out = G.row(j).transpose();
    } else {
      const size_t i = static_cast<size_t>(j - general());
      out.setZero(), out[col[i]] = coef[i];
    }
  }
  double norm2(Eigen::Index j) const {  // |G_j|^2 of inequality j
    if (j < general()) return G.row(j).squaredNorm();
    const double c = coef[static_cast<size_t>(j - general())];
    return c * c;
  }
  // H += G^T diag(w) G, on H's lower triangle only (the caller mirrors it). (G^T diag(w)) G as one product
  // onto the triangle: twice as fast as the rank update by G^T diag(sqrt w) at a legged stage's 32 x 48 rows.
  void add_gram(const VectorXd& w, MatrixXd& H, MatrixXd& scratch) const {
    if (general() > 0) {
      scratch.noalias() = G.transpose() * w.head(general()).asDiagonal();
      H.triangularView<Eigen::Lower>() += scratch * G;
    }
    for (size_t i = 0; i < col.size(); ++i) H(col[i], col[i]) += coef[i] * coef[i] * w[general() + static_cast<Eigen::Index>(i)];
  }
};

struct Stage {
  int nz = 0;
  MatrixXd A, B;  // the dynamics (none on the last stage)
  VectorXd b;
  VectorXd lg, ug;  // the rows' bounds, as given
  MatrixXd H;  // [Q S^T; S R] (nz, nz), symmetrized
  VectorXd g;  // [q; r]
  MatrixXd F;  // [C D] (ng, nz)
  Rows rows;
  VectorXd z, s, lambda, y;  // the iterate
  VectorXd pi;               // its costate (the multiplier of the dynamics into x_k; Solver::residuals)
  VectorXd dz, ds, dlambda, dy;
  // the factorization of the last Newton system
  Eigen::LLT<MatrixXd> Quu;
  MatrixXd Qux, K, Hbar;
  // the workspace (sized once, in size_workspace): residuals G z + s - beta, E z - e, the complementarity
  // target, the barrier weights, the Lagrangian's gradient, the Newton system's gradient, the feedforward
  VectorXd rp, re, rc, W, grad, gbar, kff;
  MatrixXd GW;    // G^T diag(W), for the Gram matrix
  VectorXd hold;  // each inequality's weight when an active-set solve holds it
};

// The stages in the solver's form, checked (InvalidArgument naming the stage and the field).
std::vector<Stage> prepare(const std::vector<OcpQpStageView>& in, const VectorXd& x_init);

}  // namespace pyoptc::ocp_qp
