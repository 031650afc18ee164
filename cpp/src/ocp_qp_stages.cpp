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
// allFinite tests entry by entry and was half of prepare's time on a legged SQP's QP; on the solver's own
// contiguous copies, not on the caller's data, which may be strided)
template <class Derived>
void check_finite(const Eigen::MatrixBase<Derived>& M, const char* what, int k) {
  if (!((M.array() - M.array()).sum() == 0.0))
    throw InvalidArgument(std::string("solve_ocp_qp: ") + what + " of stage " + std::to_string(k) +
                          " has non-finite entries");
}

template <class Derived>
void check_shape(const Eigen::DenseBase<Derived>& M, Eigen::Index rows, Eigen::Index cols, const char* what, int k) {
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

std::vector<Stage> prepare(const std::vector<OcpQpStageView>& in, const VectorXd& x_init) {
  if (in.size() < 2) throw InvalidArgument("solve_ocp_qp: need N >= 1 stages and the last one (N + 1 in all)");
  const int N = static_cast<int>(in.size()) - 1;
  const Eigen::Index nx = x_init.size(), nu = in[0].B.cols();
  if (nx == 0) throw InvalidArgument("solve_ocp_qp: x_init is empty");
  if (!x_init.allFinite()) throw InvalidArgument("solve_ocp_qp: x_init has non-finite entries");
  std::vector<Stage> st(in.size());
  for (int k = 0; k <= N; ++k) {
    const OcpQpStageView& s = in[k];
    const bool last = k == N;
    const Eigen::Index nuk = last ? 0 : nu, ng = s.lg.size();
    if (s.ug.size() != ng)
      throw InvalidArgument("solve_ocp_qp: lg and ug of stage " + std::to_string(k) + " differ in size");
    check_shape(s.Q, nx, nx, "Q", k);
    if (s.q.size() != nx) throw InvalidArgument("solve_ocp_qp: q of stage " + std::to_string(k) + " must have nx entries");
    if (ng > 0) check_shape(s.C, ng, nx, "C", k);
    if (!last) {
      check_shape(s.A, nx, nx, "A", k);
      check_shape(s.B, nx, nu, "B", k);
      check_shape(s.S, nu, nx, "S", k);
      check_shape(s.R, nu, nu, "R", k);
      if (s.b.size() != nx || s.r.size() != nu)
        throw InvalidArgument("solve_ocp_qp: b (nx) or r (nu) of stage " + std::to_string(k) + " has the wrong size");
      if (ng > 0) check_shape(s.D, ng, nu, "D", k);
    }
    // the solver's copies, each checked finite where it holds one field's entries
    Stage& t = st[k];
    t.nz = static_cast<int>(nx + nuk);
    t.H.resize(t.nz, t.nz);
    t.g.resize(t.nz);
    auto Hxx = t.H.topLeftCorner(nx, nx);
    Hxx = s.Q;
    check_finite(Hxx, "Q", k);
    Hxx = 0.5 * (Hxx + Hxx.transpose()).eval();
    t.g.head(nx) = s.q;
    check_finite(t.g.head(nx), "q", k);
    MatrixXd F(ng, nx + nuk);
    if (ng > 0) F.leftCols(nx) = s.C;  // (a stage without rows may give C and D of any empty shape)
    check_finite(F.leftCols(nx), "C", k);
    if (!last) {
      t.A = s.A, t.B = s.B, t.b = s.b;
      check_finite(t.A, "A", k);
      check_finite(t.B, "B", k);
      check_finite(t.b, "b", k);
      auto Huu = t.H.bottomRightCorner(nu, nu), Hux = t.H.bottomLeftCorner(nu, nx);
      Huu = s.R;
      check_finite(Huu, "R", k);
      Huu = 0.5 * (Huu + Huu.transpose()).eval();
      Hux = s.S;
      check_finite(Hux, "S", k);
      t.H.topRightCorner(nx, nu) = Hux.transpose();
      t.g.tail(nu) = s.r;
      check_finite(t.g.tail(nu), "r", k);
      if (ng > 0) F.rightCols(nu) = s.D;
      check_finite(F.rightCols(nu), "D", k);
    }
    t.lg = s.lg, t.ug = s.ug;
    t.rows = split_rows(F, t.lg, t.ug, k);
    t.F = std::move(F);
  }
  return st;
}

}  // namespace pyoptc::ocp_qp
