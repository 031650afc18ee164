// The checks of solve_ocp_qp's data and its stages in the solver's form (ocp_qp_stages.hpp).
#include "pyoptc/ocp_qp_stages.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "pyoptc/errors.hpp"

namespace pyoptc::ocp_qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// (x - x is 0 for a finite x and NaN otherwise, and a sum of zeros stays 0: one vectorized pass, where Eigen's
// allFinite tests entry by entry and was half of prepare's time on a legged SQP's QP)
void check_finite(const MatrixXd& M, const char* what, int k) {
  if (!((M.array() - M.array()).sum() == 0.0)) throw InvalidArgument(std::string("solve_ocp_qp: ") + what + " of stage " + std::to_string(k) +
                                            " has non-finite entries");
}

void check_shape(const MatrixXd& M, Eigen::Index rows, Eigen::Index cols, const char* what, int k) {
  if (M.rows() != rows || M.cols() != cols)
    throw InvalidArgument(std::string("solve_ocp_qp: ") + what + " of stage " + std::to_string(k) + " must be (" +
                          std::to_string(rows) + ", " + std::to_string(cols) + "), got (" +
                          std::to_string(M.rows()) + ", " + std::to_string(M.cols()) + ")");
}

Rows split_rows(const MatrixXd& F, const VectorXd& lg, const VectorXd& ug, int k) {
  Rows r;
  std::vector<int> general, bound, bound_col;  // stage rows (and a bound's column)
  for (int i = 0; i < lg.size(); ++i) {
    if (std::isnan(lg[i]) || std::isnan(ug[i]) || lg[i] > ug[i] || lg[i] == kInf || ug[i] == -kInf)
      throw InvalidArgument("solve_ocp_qp: row " + std::to_string(i) + " of stage " + std::to_string(k) +
                            " has bounds [" + std::to_string(lg[i]) + ", " + std::to_string(ug[i]) +
                            "]: need lg <= ug, not NaN, lg < inf, ug > -inf");
    if (lg[i] == ug[i]) {
      r.eq_row.push_back(i);
      continue;
    }
    Eigen::Index nonzero = 0, at = 0;
    for (Eigen::Index c = 0; c < F.cols(); ++c)
      if (F(i, c) != 0.0) ++nonzero, at = c;
    if (nonzero == 1)
      bound.push_back(i), bound_col.push_back(static_cast<int>(at));
    else
      general.push_back(i);
  }
  auto sides = [&](int i, auto&& add) {
    if (std::isfinite(ug[i])) add(1);
    if (std::isfinite(lg[i])) add(-1);
  };
  for (int i : general) sides(i, [&](int sign) { r.row.push_back(i), r.sign.push_back(sign); });
  r.G.resize(static_cast<Eigen::Index>(r.row.size()), F.cols());
  for (size_t j = 0; j < r.row.size(); ++j) r.G.row(static_cast<Eigen::Index>(j)) = r.sign[j] * F.row(r.row[j]);
  for (size_t j = 0; j < bound.size(); ++j)
    sides(bound[j], [&](int sign) {
      r.row.push_back(bound[j]), r.sign.push_back(sign), r.col.push_back(bound_col[j]);
      r.coef.push_back(sign * F(bound[j], bound_col[j]));
    });
  const Eigen::Index m = static_cast<Eigen::Index>(r.row.size());
  r.beta.resize(m);
  for (Eigen::Index j = 0; j < m; ++j) r.beta[j] = r.sign[j] > 0 ? ug[r.row[j]] : -lg[r.row[j]];
  r.E.resize(static_cast<Eigen::Index>(r.eq_row.size()), F.cols());
  r.e.resize(static_cast<Eigen::Index>(r.eq_row.size()));
  for (size_t i = 0; i < r.eq_row.size(); ++i) {
    r.E.row(static_cast<Eigen::Index>(i)) = F.row(r.eq_row[i]);
    r.e[static_cast<Eigen::Index>(i)] = lg[r.eq_row[i]];
  }
  return r;
}

}  // namespace

std::vector<Stage> prepare(const std::vector<OcpQpStage>& in, const VectorXd& x_init) {
  if (in.size() < 2) throw InvalidArgument("solve_ocp_qp: need N >= 1 stages and the last one (N + 1 in all)");
  const int N = static_cast<int>(in.size()) - 1;
  const Eigen::Index nx = x_init.size(), nu = in[0].B.cols();
  if (nx == 0) throw InvalidArgument("solve_ocp_qp: x_init is empty");
  if (!x_init.allFinite()) throw InvalidArgument("solve_ocp_qp: x_init has non-finite entries");
  std::vector<Stage> st(in.size());
  for (int k = 0; k <= N; ++k) {
    const OcpQpStage& s = in[k];
    const bool last = k == N;
    const Eigen::Index nuk = last ? 0 : nu, ng = s.lg.size();
    if (s.ug.size() != ng)
      throw InvalidArgument("solve_ocp_qp: lg and ug of stage " + std::to_string(k) + " differ in size");
    check_shape(s.Q, nx, nx, "Q", k);
    check_finite(s.Q, "Q", k);
    if (s.q.size() != nx) throw InvalidArgument("solve_ocp_qp: q of stage " + std::to_string(k) + " must have nx entries");
    check_finite(s.q, "q", k);
    MatrixXd F(ng, nx + nuk);
    if (ng > 0) {
      check_shape(s.C, ng, nx, "C", k);
      check_finite(s.C, "C", k);
      F.leftCols(nx) = s.C;
    }
    Stage& t = st[k];
    t.nz = static_cast<int>(nx + nuk);
    t.H = MatrixXd::Zero(t.nz, t.nz);
    t.g = VectorXd::Zero(t.nz);
    t.H.topLeftCorner(nx, nx) = 0.5 * (s.Q + s.Q.transpose());
    t.g.head(nx) = s.q;
    if (!last) {
      check_shape(s.A, nx, nx, "A", k);
      check_shape(s.B, nx, nu, "B", k);
      check_shape(s.S, nu, nx, "S", k);
      check_shape(s.R, nu, nu, "R", k);
      for (const auto& [M, what] : {std::pair{&s.A, "A"}, {&s.B, "B"}, {&s.S, "S"}, {&s.R, "R"}}) check_finite(*M, what, k);
      if (s.b.size() != nx || s.r.size() != nu)
        throw InvalidArgument("solve_ocp_qp: b (nx) or r (nu) of stage " + std::to_string(k) + " has the wrong size");
      check_finite(s.b, "b", k);
      check_finite(s.r, "r", k);
      if (ng > 0) {
        check_shape(s.D, ng, nu, "D", k);
        check_finite(s.D, "D", k);
        F.rightCols(nu) = s.D;
      }
      t.H.bottomRightCorner(nu, nu) = 0.5 * (s.R + s.R.transpose());
      t.H.bottomLeftCorner(nu, nx) = s.S;
      t.H.topRightCorner(nx, nu) = s.S.transpose();
      t.g.tail(nu) = s.r;
    }
    t.rows = split_rows(F, s.lg, s.ug, k);
    t.F = std::move(F);
  }
  return st;
}

}  // namespace pyoptc::ocp_qp
