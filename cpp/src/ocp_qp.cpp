// The linear-quadratic OCP of ocp_qp.hpp by a primal-dual interior point with Riccati Newton steps. Per stage
// z = [x; u]; the inequality rows a_j^T z <= beta_j (an upper bound: +[C D]_i, ug_i; a lower one: -[C D]_i,
// -lg_i) have slacks s > 0 and multipliers lambda > 0, the equality rows E z = e multipliers y. With
// W = Lambda / S, r_p = G z + s - beta, r_c = s o lambda - sigma mu and r_e = E z - e, eliminating ds, dlambda
// and dy from the Newton system leaves, per stage, the LQ problem (Rao, Wright & Rawlings 1998, sec. 3)
//   Hessian  H + G^T W G + E^T E / delta,
//   gradient H z + g + G^T (lambda + (lambda o r_p - r_c) / s) + E^T (y + r_e / delta),
// over dz with the dynamics dx_{k+1} = A dx_k + B du_k, dx_0 = 0, solved by the Riccati recursion; then
//   ds = -r_p - G dz,  dlambda = (-r_c - lambda o ds) / s,  dy = (E dz + r_e) / delta.
// The predictor (sigma = 0) and Mehrotra's corrector share one factorization (the corrector's right-hand
// side only: a second, cheaper backward pass). Near the solution the iterate is polished (Solver::polish):
// the guessed active set's equality-constrained LQ, whose multipliers are exact to round-off. The stages
// (ocp_qp_stages.hpp: the rows split, checked) hold the workspace, sized once per solve; the Solver the
// recursions' own.
#include "pyoptc/ocp_qp.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "pyoptc/errors.hpp"
#include "pyoptc/ocp_qp_stages.hpp"

namespace pyoptc {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using ocp_qp::prepare;
using ocp_qp::Stage;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kBoundary = 0.995;      // fraction to the boundary (Wright 1997, ch. 11)
constexpr double kRegularization = 1e-6;  // delta of the equality rows, relative to the Hessian's scale
constexpr double kHold = 1e6;             // a held row's weight relative to the Hessian's scale (hold_active_set)
constexpr double kReported = 1e3;         // a row is returned active when lambda > s / kReported (finish)
constexpr int kWarmGuesses = 2;           // from a warm start's guess: it and one update (more cycle on a degenerate
                                          // set, e.g. a pyramid's facets at a zero force: the Solo12 jump)

// x >= 0 minimizing |A x - b| (Lawson & Hanson, Solving Least Squares Problems, 1974, ch. 23: a column joins
// the positive set while the gradient A^T (b - A x) has a positive entry on the others; a least-squares solve
// on the positive set, stepping back to the boundary where it leaves x >= 0)
VectorXd nonnegative_least_squares(const MatrixXd& A, const VectorXd& b) {
  const Eigen::Index n = A.cols();
  VectorXd x = VectorXd::Zero(n), z = VectorXd::Zero(n);
  std::vector<Eigen::Index> positive;
  const double gradient_tol = 1e-13 * (1.0 + A.norm() * b.norm());
  for (Eigen::Index outer = 0; outer < 3 * n + 1; ++outer) {
    const VectorXd w = A.transpose() * (b - A * x);
    Eigen::Index enter = -1;
    double best = gradient_tol;
    for (Eigen::Index j = 0; j < n; ++j)
      if (w[j] > best && std::find(positive.begin(), positive.end(), j) == positive.end()) best = w[j], enter = j;
    if (enter < 0) break;
    positive.push_back(enter);
    for (Eigen::Index inner = 0; inner < 3 * n + 1 && !positive.empty(); ++inner) {
      MatrixXd Ap(A.rows(), static_cast<Eigen::Index>(positive.size()));
      for (size_t i = 0; i < positive.size(); ++i) Ap.col(static_cast<Eigen::Index>(i)) = A.col(positive[i]);
      const VectorXd zp = Ap.colPivHouseholderQr().solve(b);
      z.setZero();
      double alpha = 1.0;
      for (size_t i = 0; i < positive.size(); ++i) {
        const Eigen::Index j = positive[i];
        z[j] = zp[static_cast<Eigen::Index>(i)];
        if (z[j] <= 0.0) alpha = std::min(alpha, x[j] / (x[j] - z[j]));
      }
      x += alpha * (z - x);
      if (alpha == 1.0) break;
      positive.erase(std::remove_if(positive.begin(), positive.end(), [&](Eigen::Index j) { return x[j] <= 0.0; }),
                     positive.end());
      for (Eigen::Index j = 0; j < n; ++j)
        if (std::find(positive.begin(), positive.end(), j) == positive.end()) x[j] = 0.0;
    }
  }
  return x;
}

// The maximal step in (0, 1] keeping v + a dv >= (1 - kBoundary) v, over every stage's s and lambda.
double max_step(const std::vector<Stage>& st, bool affine) {
  double a = 1.0;
  for (const Stage& t : st)
    for (Eigen::Index j = 0; j < t.s.size(); ++j) {
      const double f = affine ? 1.0 : kBoundary;
      if (t.ds[j] < 0) a = std::min(a, -f * t.s[j] / t.ds[j]);
      if (t.dlambda[j] < 0) a = std::min(a, -f * t.lambda[j] / t.dlambda[j]);
    }
  return a;
}

}  // namespace

namespace ocp_qp {

class Solver {
 public:
  Solver(std::vector<Stage> stages, const VectorXd& x_init) : st_(std::move(stages)), nx_(x_init.size()) {
    for (const Stage& t : st_) {  // the data's scales, for the tolerances and the regularizations
      if (t.H.size()) hscale_ = std::max(hscale_, t.H.cwiseAbs().maxCoeff());
      if (t.g.size()) gscale_ = std::max(gscale_, t.g.cwiseAbs().maxCoeff());
      if (t.rows.beta.size()) bscale_ = std::max(bscale_, t.rows.beta.cwiseAbs().maxCoeff());
      if (t.rows.e.size()) bscale_ = std::max(bscale_, t.rows.e.cwiseAbs().maxCoeff());
    }
    delta_ = kRegularization / hscale_;
    for (Stage& t : st_) {
      const Eigen::Index m = t.rows.beta.size(), nu = t.nz - nx_;
      t.z.resize(t.nz), t.s.resize(m), t.lambda.resize(m), t.y.resize(t.rows.e.size());
      for (VectorXd* v : {&t.ds, &t.dlambda, &t.rp, &t.rc, &t.W}) v->resize(m);
      for (VectorXd* v : {&t.dz, &t.grad, &t.gbar}) v->resize(t.nz);
      t.dy.resize(t.y.size()), t.re.resize(t.y.size()), t.kff.resize(nu);
      t.Hbar.resize(t.nz, t.nz), t.Qux.resize(nu, nx_), t.K.resize(nu, nx_);
      // a held row's weight: kHold times the Hessian's scale per unit of the row's squared norm (so that
      // G^T W G is ~kHold max|H| whatever the rows' scales), at most 1 / delta
      t.hold.resize(m);
      for (Eigen::Index j = 0; j < m; ++j) {
        const double norm2 = t.rows.norm2(j);
        t.hold[j] = norm2 > 0.0 ? std::min(1.0 / delta_, kHold * hscale_ / norm2) : 1.0 / delta_;
      }
    }
    const Eigen::Index nu = st_[0].B.cols();
    P_.resize(nx_, nx_), Qxx_.resize(nx_, nx_), PA_.resize(nx_, nx_), PB_.resize(nx_, nu), Quu_.resize(nu, nu), Qreg_.resize(nu, nu), KT_.resize(nx_, nu);
    p_.resize(nx_), dx_.resize(nx_), gu_.resize(nu), next_.resize(nx_);
    start(x_init);
  }

  // The interior point's starting point: a rollout from x_init with u = 0 (the iterates keep the dynamics from
  // here on), slacks at the rows' slack (at least 1), multipliers 1 / s: on the central path at mu = 1
  // (s o lambda = 1), a row far from its bound starting with a small multiplier, as it ends. (With lambda = 1
  // the Solo12 jump's QPs started at mu ~ 570; this start takes 15 % fewer factorizations over the 203 QPs of
  // benchmarks/bench_sqp_qps.py.)
  void start(const VectorXd& x_init) {
    const int N = static_cast<int>(st_.size()) - 1;
    VectorXd x = x_init;
    for (int k = 0; k <= N; ++k) {
      Stage& t = st_[k];
      t.z.setZero();
      t.z.head(nx_) = x;
      if (k < N) x = st_[k].A * x + st_[k].b;
      t.rows.times(t.z, t.s);
      t.s = (t.rows.beta - t.s).cwiseMax(1.0);
      t.lambda = t.s.cwiseInverse();
      t.y.setZero();
    }
    gains_.clear();
  }

  double zscale() const {
    double z = 0.0;
    for (const Stage& t : st_) z = std::max(z, t.z.cwiseAbs().maxCoeff());
    return z;
  }

  // mu = s^T lambda / m (0 without inequalities)
  double complementarity() const {
    double sum = 0.0;
    Eigen::Index m = 0;
    for (const Stage& t : st_) sum += t.s.dot(t.lambda), m += t.s.size();
    return m ? sum / static_cast<double>(m) : 0.0;
  }

  // (max |r_p|, max |r_e|, max |reduced gradient|): the gradient of the Lagrangian along the controls with the
  // costates pi_N = dL/dx_N, pi_k = dL/dx_k + A_k^T pi_{k+1} (the dynamics are kept exactly)
  // (They also leave each stage's r_p, r_e, costate and gradient of the Lagrangian H z + g + G^T lambda + E^T y.)
  void residuals(double& primal, double& equality, double& dual) {
    primal = equality = dual = 0.0;
    const int N = static_cast<int>(st_.size()) - 1;
    for (int k = N; k >= 0; --k) {
      Stage& t = st_[k];
      t.grad.noalias() = t.H * t.z;
      t.grad += t.g;
      t.rows.add_transpose_times(t.lambda, t.grad);
      t.grad.noalias() += t.rows.E.transpose() * t.y;
      t.rows.times(t.z, t.rp);
      t.rp += t.s - t.rows.beta;
      t.re.noalias() = t.rows.E * t.z;
      t.re -= t.rows.e;
      if (t.s.size()) primal = std::max(primal, t.rp.cwiseAbs().maxCoeff());
      if (t.y.size()) equality = std::max(equality, t.re.cwiseAbs().maxCoeff());
      t.pi = t.grad.head(nx_);
      if (k < N) {
        const VectorXd& next = st_[k + 1].pi;
        gu_ = t.grad.tail(t.nz - nx_);
        gu_.noalias() += st_[k].B.transpose() * next;
        if (gu_.size()) dual = std::max(dual, gu_.cwiseAbs().maxCoeff());
        t.pi.noalias() += st_[k].A.transpose() * next;
      }
    }
  }

  // Factor the Newton system with the rows' weights W (Hbar, the Riccati gains); false if a stage's Q_uu is not
  // positive definite even after a regularization of 1e-6 of the Hessian's scale.
  bool factor(double scale, double equality_divisor) {
    ++factorizations_;
    const int N = static_cast<int>(st_.size()) - 1;
    for (Stage& t : st_) {
      t.Hbar = t.H;
      t.rows.add_gram(t.W, t.Hbar, t.GW);
      t.Hbar.triangularView<Eigen::StrictlyUpper>() = t.Hbar.transpose();
      if (t.rows.E.rows()) t.Hbar.noalias() += t.rows.E.transpose() * t.rows.E / equality_divisor;
    }
    P_ = st_[N].Hbar;
    for (int k = N - 1; k >= 0; --k) {
      Stage& t = st_[k];
      const MatrixXd& A = st_[k].A;
      const MatrixXd& B = st_[k].B;
      const Eigen::Index nu = t.nz - nx_;
      PA_.noalias() = P_ * A;
      PB_.noalias() = P_ * B;
      Qxx_ = t.Hbar.topLeftCorner(nx_, nx_);
      Qxx_.noalias() += A.transpose() * PA_;
      Quu_ = t.Hbar.bottomRightCorner(nu, nu);
      Quu_.noalias() += B.transpose() * PB_;
      t.Qux = t.Hbar.bottomLeftCorner(nu, nx_);
      t.Qux.noalias() += B.transpose() * PA_;
      t.Quu.compute(Quu_);
      const double own = nu ? std::max(scale, Quu_.diagonal().cwiseAbs().maxCoeff()) : scale;  // (no control: nothing to factor)
      for (double reg = 1e-14 * own; t.Quu.info() != Eigen::Success; reg *= 100) {
        if (reg > 1e-6 * own) return false;
        Qreg_ = Quu_;
        Qreg_.diagonal().array() += reg;
        t.Quu.compute(Qreg_);
      }
      // K^T = -Q_ux^T Q_uu^-1, solved from the right (by L^T, then L): half the time of the solve from the left
      // at 12 controls and 36 states (measured with Eigen 3.4)
      KT_ = t.Qux.transpose();
      t.Quu.matrixU().solveInPlace<Eigen::OnTheRight>(KT_);
      t.Quu.matrixL().solveInPlace<Eigen::OnTheRight>(KT_);
      t.K = -KT_.transpose();
      P_ = Qxx_;
      P_.noalias() += t.Qux.transpose() * t.K;
      Qxx_ = 0.5 * (P_ + P_.transpose());
      P_.swap(Qxx_);
    }
    return true;
  }

  // The Newton step for each stage's complementarity target rc (at the iterate of the last residuals(): their
  // r_p, r_e and gradient of the Lagrangian): dz by the factored Riccati recursion, then ds, dlambda, dy.
  void step() {
    for (Stage& t : st_) {
      // gbar = grad + G^T ((lambda o r_p - r_c) / s) + E^T r_e / delta
      t.ds = (t.lambda.cwiseProduct(t.rp) - t.rc).cwiseQuotient(t.s);  // (ds as scratch)
      t.gbar = t.grad;
      t.rows.add_transpose_times(t.ds, t.gbar);
      t.gbar.noalias() += t.rows.E.transpose() * (t.re / delta_);
    }
    solve_lq();
    for (Stage& t : st_) {
      t.rows.times(t.dz, t.ds);
      t.ds = -t.rp - t.ds;
      t.dlambda = (-t.rc - t.lambda.cwiseProduct(t.ds)).cwiseQuotient(t.s);
      t.dy.noalias() = t.rows.E * t.dz;
      t.dy = (t.dy + t.re) / delta_;
    }
  }

  // dz minimizing sum 1/2 dz_k^T Hbar_k dz_k + gbar_k^T dz_k over dx_{k+1} = A dx_k + B du_k, dx_0 = 0, by the
  // factored Riccati recursion (a backward pass for the feedforward terms, a forward rollout).
  void solve_lq() {
    const int N = static_cast<int>(st_.size()) - 1;
    p_ = st_[N].gbar.head(nx_);
    for (int k = N - 1; k >= 0; --k) {
      Stage& t = st_[k];
      const Eigen::Index nu = t.nz - nx_;
      t.kff = t.gbar.tail(nu);  // q_u = gbar_u + B^T p
      t.kff.noalias() += st_[k].B.transpose() * p_;
      t.Quu.solveInPlace(t.kff);
      t.kff = -t.kff;
      next_ = t.gbar.head(nx_);  // p = q_x + A^T p + Qux^T kff
      next_.noalias() += st_[k].A.transpose() * p_;
      next_.noalias() += t.Qux.transpose() * t.kff;
      p_.swap(next_);
    }
    dx_.setZero();
    for (int k = 0; k <= N; ++k) {
      Stage& t = st_[k];
      t.dz.head(nx_) = dx_;
      if (k < N) {
        auto du = t.dz.tail(t.nz - nx_);
        du = t.kff;
        du.noalias() += t.K * dx_;
        next_.noalias() = st_[k].A * dx_;
        next_.noalias() += st_[k].B * du;
        dx_.swap(next_);
      }
    }
  }

  // Polish the iterate (OSQP's solution polishing, Stellato et al., Math. Prog. Comp. 12, 2020, sec. 5.2, here
  // on the Riccati recursion): near the solution the barrier weights lambda / s of the active rows grow like
  // 1 / mu, and the round-off of the recursion's cancellations and of dlambda = W (...) grows with them (the
  // reduced gradient of a legged-size QP rises from 1e-9 to 1e-5 relative while mu falls from 1e-9 to 1e-16).
  // So guess the active set (the rows whose multiplier exceeds their slack) and solve it (hold_active_set, with
  // guesses - 1 active-set updates); true if that solved the problem, the iterate restored otherwise.
  bool polish(double tol, int guesses) {
    backup_.resize(st_.size());
    for (size_t k = 0; k < st_.size(); ++k) {
      Stage& t = st_[k];
      backup_[k][0] = t.z, backup_[k][1] = t.s, backup_[k][2] = t.lambda, backup_[k][3] = t.y;
      for (Eigen::Index j = 0; j < t.s.size(); ++j) t.W[j] = t.lambda[j] > t.s[j] ? t.hold[j] : 0.0;
    }
    if (hold_active_set(tol, guesses)) return true;
    for (size_t k = 0; k < st_.size(); ++k) {
      Stage& t = st_[k];
      t.z = backup_[k][0], t.s = backup_[k][1], t.lambda = backup_[k][2], t.y = backup_[k][3];
    }
    double primal, equality, dual;
    residuals(primal, equality, dual);  // (the Newton step reads the iterate's residuals)
    return false;
  }

  // Start from a guess of the active set instead of the interior point (a warm start): the guessed rows held,
  // from the rollout; true if that solved the problem (else the caller restarts with start()).
  bool warm(const OcpQpActiveSet& guess, double tol) {
    for (size_t k = 0; k < st_.size(); ++k) {
      Stage& t = st_[k];
      for (Eigen::Index j = 0; j < t.s.size(); ++j) {
        const size_t i = static_cast<size_t>(j);
        t.W[j] = guess[k][t.rows.row[i]] == t.rows.sign[i] ? t.hold[j] : 0.0;
        t.lambda[j] = 0.0;  // (the multipliers from the first pass on)
      }
    }
    return hold_active_set(tol, kWarmGuesses);
  }

  // Solve for the active set held in W (a held row's weight, hold, on the held rows, 0 on the free ones): those
  // rows as equalities (the others dropped), the equality-constrained LQ by the method of multipliers (each
  // pass one Riccati solve on one factorization; Bertsekas 1982, ch. 2): the multipliers come from the
  // stationarity, to round-off. A wrong set is corrected by the primal-dual
  // active-set update (Hintermueller, Ito & Kunisch, SIAM J. Optim. 13, 2002: the held rows whose multiplier
  // came out negative released, the violated free ones held), at most ``guesses`` sets in all. True if one is
  // feasible, of the right signs and stationary to the tolerance (the iterate is then that solution, its gains
  // kept); false leaves the iterate of the last set.
  bool hold_active_set(double tol, int guesses) {
    for (Stage& t : st_)
      for (Eigen::Index j = 0; j < t.s.size(); ++j)
        if (t.W[j] == 0.0) t.lambda[j] = 0.0;
    bool ok = false;
    for (int guess = 0; guess < guesses && !ok; ++guess) {
      bool changed = guess == 0;
      for (Stage& t : st_)
        for (Eigen::Index j = 0; j < t.s.size() && guess > 0; ++j)
          if ((t.W[j] > 0.0 && t.lambda[j] < 0.0) || (t.W[j] == 0.0 && t.s[j] < 0.0)) {
            t.W[j] = t.W[j] > 0.0 ? 0.0 : t.hold[j], t.lambda[j] = 0.0;
            changed = true;
          }
      if (!changed || !factor(hscale_, delta_)) break;
      ok = multiplier_passes(tol);
    }
    if (!ok) return false;
    for (Stage& t : st_) t.s = t.s.cwiseMax(0.0), t.lambda = t.lambda.cwiseMax(0.0);
    keep_gains();  // (the active set's: its rows held)
    return true;
  }

  // The method of multipliers on the factored system of the held rows (weights W: 1 / delta held, 0 dropped),
  // while each pass reduces the error, at most 6 (to round-off: the tolerance is the acceptance, not the target;
  // on a degenerate legged QP the first passes' dual residual is round-off, a few times the tolerance, and fell by
  // less than a digit before the passes that reach 1e-5 of it, so that stopping there made the warm start of the
  // Solo12 jump's last QP succeed or fail on the last bits of its data: 13 of 20 perturbations of 1e-15); true if the
  // result is feasible, complementary (the held rows at their bound, the others' multipliers 0), stationary
  // and of the right signs to the tolerance. Leaves s = beta - G z.
  bool multiplier_passes(double tol) {
    const double primal_tol = tol * bscale_, dual_tol = tol * gscale_;
    double primal = 0.0, equality = 0.0, dual = 0.0, last = kInf;
    for (int pass = 0;; ++pass) {
      for (Stage& t : st_) {  // s = beta - G z: the active rows' residuals are -s
        t.rows.times(t.z, t.s);
        t.s = t.rows.beta - t.s;
      }
      residuals(primal, equality, dual);
      if (redistribute_multipliers(dual_tol)) residuals(primal, equality, dual);
      double violation = 0.0, wrong_sign = 0.0;  // (a held row off its bound is a violation too: s o lambda)
      for (const Stage& t : st_)
        for (Eigen::Index j = 0; j < t.s.size(); ++j)
          violation = std::max(violation, t.W[j] > 0.0 ? std::abs(t.s[j]) : -t.s[j]),
          wrong_sign = std::max(wrong_sign, -t.lambda[j]);
      const double error = std::max({violation / primal_tol, equality / primal_tol, dual / dual_tol});
      if (pass == 6 || error >= last || error * tol < 1e-15 || wrong_sign > std::sqrt(tol) * gscale_) {
        return error <= 1.0 && wrong_sign <= dual_tol;
      }
      last = error;
      for (Stage& t : st_) {  // gbar = grad + G^T W (G z - beta) + E^T r_e / delta; then z, lambda, y updated
        t.ds = -t.W.cwiseProduct(t.s);  // (ds as scratch)
        t.gbar = t.grad;
        t.rows.add_transpose_times(t.ds, t.gbar);
        t.gbar.noalias() += t.rows.E.transpose() * (t.re / delta_);
      }
      solve_lq();
      for (Stage& t : st_) {
        t.z += t.dz;
        t.rows.times(t.dz, t.ds);
        t.lambda += t.W.cwiseProduct(t.ds - t.s);
        t.dy.noalias() = t.rows.E * t.dz;
        t.y += (t.dy + t.re) / delta_;
      }
    }
  }

  // On a degenerate active set (more held rows than the variables they bind: a friction pyramid's facets all
  // held at a zero force) the multipliers are not unique, and the method of multipliers' ones may have wrong
  // signs where others do not. A stage with a wrong sign gets instead the nonnegative multipliers whose
  // reaction on its variables is nearest its held rows' G_A^T lambda_A (nonnegative least squares), if it
  // is that reaction to a tenth of the tolerance: the same stationarity, the right signs. True if any changed.
  bool redistribute_multipliers(double dual_tol) {
    bool changed = false;
    for (Stage& t : st_) {
      held_.clear();
      bool wrong = false;
      for (Eigen::Index j = 0; j < t.s.size(); ++j)
        if (t.W[j] > 0.0) held_.push_back(j), wrong = wrong || t.lambda[j] < 0.0;
      if (!wrong) continue;
      const Eigen::Index m = static_cast<Eigen::Index>(held_.size());
      MatrixXd A(t.nz, m);
      VectorXd lambda(m);
      for (Eigen::Index i = 0; i < m; ++i) t.rows.transpose_row(held_[i], A.col(i)), lambda[i] = t.lambda[held_[i]];
      const VectorXd reaction = A * lambda, nonnegative = nonnegative_least_squares(A, reaction);
      if ((A * nonnegative - reaction).cwiseAbs().maxCoeff() > 0.1 * dual_tol) continue;
      for (Eigen::Index i = 0; i < m; ++i) t.lambda[held_[i]] = nonnegative[i];
      changed = true;
    }
    return changed;
  }

  // The feedback gains K_k of the factorization just made (copied: a later factorization may fail midway).
  void keep_gains() {
    gains_.resize(st_.size() - 1);
    for (size_t k = 0; k + 1 < st_.size(); ++k) gains_[k] = st_[k].K;
  }

  // Factor the barrier subproblem's Newton system at the rollout of x_init (start) with a point's slacks and
  // multipliers (OcpQpBarrierSystem); false if it could not be factored. The point is kept for barrier_step; the
  // gains are the system's, or with feedback_weight > 0 those of its weights capped (capped_gains: factored first,
  // the Newton system last, so that its factorization is the one kept).
  bool factor_barrier(const OcpQpBarrierPoint& point, double feedback_weight) {
    const int N = static_cast<int>(st_.size()) - 1;
    backup_.resize(st_.size());
    for (int k = 0; k <= N; ++k) {
      Stage& t = st_[k];
      for (size_t j = 0; j < t.rows.row.size(); ++j) {
        const bool upper = t.rows.sign[j] > 0;
        const Eigen::Index i = static_cast<Eigen::Index>(j), r = t.rows.row[j];
        t.s[i] = upper ? point.slack_upper[k][r] : point.slack_lower[k][r];
        t.lambda[i] = upper ? point.multiplier_upper[k][r] : point.multiplier_lower[k][r];
      }
      for (size_t i = 0; i < t.rows.eq_row.size(); ++i)
        t.y[static_cast<Eigen::Index>(i)] = point.multiplier_upper[k][t.rows.eq_row[i]];
      backup_[k] = {t.z, t.s, t.lambda, t.y};
    }
    if (feedback_weight > 0) capped_gains(feedback_weight);  // (at the given point, as the QP's at its iterate)
    for (Stage& t : st_) t.W = t.lambda.cwiseQuotient(t.s);  // the barrier's Hessian
    if (!factor(hscale_, delta_)) return false;
    if (feedback_weight == 0) keep_gains();
    return true;
  }

  // Stage k's bounds beta and e from its lg, ug (the rows' split kept: the same equality rows and finite sides)
  void set_bounds(size_t k, const VectorXd& lg, const VectorXd& ug) {
    ocp_qp::Rows& r = st_[k].rows;
    for (size_t j = 0; j < r.row.size(); ++j)
      r.beta[static_cast<Eigen::Index>(j)] = r.sign[j] > 0 ? ug[r.row[j]] : -lg[r.row[j]];
    for (size_t i = 0; i < r.eq_row.size(); ++i) r.e[static_cast<Eigen::Index>(i)] = lg[r.eq_row[i]];
  }

  int factorizations() const { return factorizations_; }
  const std::vector<Stage>& stages() const { return st_; }

  // One Newton step toward s o lambda = mu from the point of factor_barrier, on its factorization (factored:
  // whether it succeeded; if not, the residuals at the point and the status "singular").
  OcpQpBarrierStep barrier_step(double mu, bool factored) {
    OcpQpBarrierStep out;
    const int N = static_cast<int>(st_.size()) - 1;
    for (int k = 0; k <= N; ++k) {  // (the point: a step leaves the full step's iterate)
      Stage& t = st_[k];
      t.z = backup_[k][0], t.s = backup_[k][1], t.lambda = backup_[k][2], t.y = backup_[k][3];
    }
    double primal, equality, dual;
    residuals(primal, equality, dual);
    out.primal_residual = primal, out.dual_residual = dual, out.factorizations = factorizations_;
    if (!factored) {
      out.status = "singular";
      return out;
    }
    for (Stage& t : st_) t.rc = t.s.cwiseProduct(t.lambda).array() - mu;  // r_c = s o lambda - mu
    step();
    refine_equalities();
    out.ok = true;
    for (const Stage& t : st_)
      out.ok = out.ok && t.dz.allFinite() && t.ds.allFinite() && t.dlambda.allFinite() && t.dy.allFinite();
    out.status = out.ok ? "step" : "diverged";
    if (!out.ok) return out;
    out.feedback = gains_;
    OcpQpBarrierPoint& d = out.direction;
    for (int k = 0; k <= N; ++k) {
      Stage& t = st_[k];
      const Eigen::Index ng = st_[k].lg.size();
      for (auto* v : {&d.slack_lower, &d.slack_upper, &d.multiplier_lower, &d.multiplier_upper})
        v->push_back(VectorXd::Zero(ng));
      for (size_t j = 0; j < t.rows.row.size(); ++j) {
        const bool upper = t.rows.sign[j] > 0;
        const Eigen::Index i = static_cast<Eigen::Index>(j), r = t.rows.row[j];
        (upper ? d.slack_upper : d.slack_lower)[k][r] = t.ds[i];
        (upper ? d.multiplier_upper : d.multiplier_lower)[k][r] = t.dlambda[i];
      }
      for (size_t i = 0; i < t.rows.eq_row.size(); ++i)
        d.multiplier_upper[k][t.rows.eq_row[i]] = t.dy[static_cast<Eigen::Index>(i)];
      t.z += t.dz, t.s += t.ds, t.lambda += t.dlambda, t.y += t.dy;  // the full step's iterate
      out.x.push_back(t.z.head(nx_));
      if (k < N) out.u.push_back(t.z.tail(t.nz - nx_));
    }
    residuals(primal, equality, dual);  // (its costates: a merit's weight on the gaps)
    for (const Stage& t : st_) out.costates.push_back(t.pi);
    return out;
  }

  // The Newton step of the system without the equality rows' regularization: step() solves E dz - delta dy = -r_e,
  // whose dz misses the rows by delta dy (7e-9 on the Talos squat's goal rows from multipliers started at 0: a
  // violation of the first order in a line search's alpha). Iterative refinement on the same factorization (each
  // pass one backward and forward solve for the last residual, delta times the last correction's dy) leaves
  // E dz = -r_e to delta^2.
  void refine_equalities() {
    bool any = false;
    for (const Stage& t : st_) any = any || t.y.size() > 0;
    if (!any) return;
    std::vector<std::array<VectorXd, 4>> total(st_.size());
    for (int pass = 0; pass < 2; ++pass) {
      for (size_t k = 0; k < st_.size(); ++k) {
        Stage& t = st_[k];
        total[k] = pass ? std::array<VectorXd, 4>{total[k][0] + t.dz, total[k][1] + t.ds, total[k][2] + t.dlambda,
                                                  total[k][3] + t.dy}
                        : std::array<VectorXd, 4>{t.dz, t.ds, t.dlambda, t.dy};
        t.re = delta_ * t.dy;  // (the step's residual of E dz = -r_e; nothing else)
        t.grad.setZero(), t.rp.setZero(), t.rc.setZero();
      }
      step();
    }
    for (size_t k = 0; k < st_.size(); ++k) {
      Stage& t = st_[k];
      t.dz += total[k][0], t.ds += total[k][1], t.dlambda += total[k][2], t.dy += total[k][3];
    }
  }

  // The gains with the rows' weights capped at the iterate (rows held softly: feedback_weight)
  void capped_gains(double cap) {
    for (Stage& t : st_)
      for (Eigen::Index j = 0; j < t.s.size(); ++j)
        t.W[j] = t.s[j] > 0 ? std::min(t.lambda[j] / t.s[j], cap) : (t.lambda[j] > 0 ? cap : 0.0);
    gains_.clear();
    if (factor(hscale_, 1.0 / cap)) keep_gains();
  }

  OcpQpResult run(const OcpQpSettings& settings, const VectorXd& x_init, const OcpQpActiveSet& guess) {
    OcpQpResult out;
    const double tol = settings.tolerance;
    if (!guess.empty()) {
      if (warm(guess, tol)) {
        double primal, equality, dual;
        residuals(primal, equality, dual);
        out.complementarity = complementarity(), out.dual_residual = dual;
        out.converged = out.warm_started = true, out.status = "converged";
        return finish(out, settings);
      }
      start(x_init);
    }
    return interior_point(out, settings);
  }

  OcpQpResult interior_point(OcpQpResult& out, const OcpQpSettings& settings) {
    const double tol = settings.tolerance, gscale = gscale_, bscale = bscale_;
    out.status = "max_iterations";
    const double first_polish = std::sqrt(tol) * gscale;
    double last_step = kInf, polish_below = first_polish;
    auto polished = [&](int it) {  // (the polished iterate's measures)
      double primal, equality, dual;
      residuals(primal, equality, dual);
      out.complementarity = complementarity(), out.dual_residual = dual;
      out.converged = true, out.status = "converged", out.iterations = it;
    };
    for (int it = 0;; ++it) {
      double primal, equality, dual;
      residuals(primal, equality, dual);
      const double mu = complementarity();
      const bool complementary = mu <= tol * gscale && primal <= tol * bscale && equality <= tol * bscale;
      out.complementarity = mu, out.dual_residual = dual;
      // the polish: first at mu <= sqrt(tol), the set lambda > s as it is (the active-set updates cycle on a
      // degenerate set); if that fails, the set is not found before the end (a degenerate or flat QP: on the
      // legged SQPs' 203 QPs, 146 of 148 first polishes failed from the start lambda = 1, their released rows
      // violated by 1e-2 to 10), so the later ones wait for the complementarity, each time mu has fallen
      // 100-fold, with one update (there the set is a few weakly active rows off: a row held at s ~ lambda ~
      // 1e-5 by a converged interior point left x 6e-5 off). Polished before the convergence test, so that the
      // solution is exact to round-off where the polish succeeds.
      if (mu > 0 && mu <= polish_below && (polish_below == first_polish || complementary)) {
        const int guesses = complementary ? 2 : 1;
        polish_below = 1e-2 * mu;
        if (polish(tol, guesses)) {
          polished(it);
          break;
        }
      }
      if (complementary && dual <= tol * gscale) {
        out.converged = true, out.status = "converged", out.iterations = it;
        break;
      }
      // (else, unpolished: complementary, feasible and no longer moving)
      if (complementary && last_step <= tol * (1.0 + zscale())) {
        out.converged = true, out.status = "converged", out.iterations = it;
        break;
      }
      if (it == settings.max_iterations) {
        out.iterations = it;
        break;
      }
      for (Stage& t : st_) t.W = t.lambda.cwiseQuotient(t.s);  // the barrier's Hessian
      if (!factor(hscale_, delta_)) {
        // (at a complementary, feasible, nearly stationary point the barrier weights of the active rows have
        // overflowed: the solution is reached to the multipliers' accuracy)
        out.converged = it > 0 && mu > 0 && complementary && dual <= std::sqrt(tol) * gscale;
        out.status = out.converged ? "converged" : "singular";
        out.iterations = it;
        break;
      }
      keep_gains();
      // predictor: the affine-scaling direction (sigma = 0)
      for (Stage& t : st_) t.rc = t.s.cwiseProduct(t.lambda);
      step();
      const double a_aff = max_step(st_, true);
      double sum = 0.0;
      Eigen::Index m = 0;
      for (const Stage& t : st_)
        sum += (t.s + a_aff * t.ds).dot(t.lambda + a_aff * t.dlambda), m += t.s.size();
      const double mu_aff = m ? sum / static_cast<double>(m) : 0.0;
      const double sigma = mu > 0 ? std::pow(mu_aff / mu, 3) : 0.0;
      // corrector: centering sigma mu and the second-order term ds_aff o dlambda_aff
      for (Stage& t : st_) {
        t.rc = t.s.cwiseProduct(t.lambda) + t.ds.cwiseProduct(t.dlambda);
        t.rc.array() -= sigma * mu;
      }
      step();
      const double a = max_step(st_, false);
      bool finite = true;
      for (const Stage& t : st_)
        finite = finite && t.dz.allFinite() && t.ds.allFinite() && t.dlambda.allFinite() && t.dy.allFinite();
      if (!finite) {  // (the iterate stays the last finite one)
        out.status = "diverged";
        out.iterations = it;
        break;
      }
      last_step = 0.0;
      for (const Stage& t : st_) last_step = std::max(last_step, a * t.dz.cwiseAbs().maxCoeff());
      for (Stage& t : st_) {
        t.z += a * t.dz;
        t.s += a * t.ds;
        t.lambda += a * t.dlambda;
        t.y += a * t.dy;
      }
    }
    return finish(out, settings);
  }

  // The result at the iterate: the gains (the capped ones with feedback_weight), the solution, its multipliers,
  // active set, objective and violation.
  OcpQpResult finish(OcpQpResult& out, const OcpQpSettings& settings) {
    if (gains_.empty()) {
      for (Stage& t : st_) t.W = t.lambda.cwiseQuotient(t.s);
      if (factor(hscale_, delta_)) keep_gains();
    }  // (no Newton step taken: factored at the iterate)
    if (settings.feedback_weight > 0) capped_gains(settings.feedback_weight);
    out.feedback = gains_;
    out.factorizations = factorizations_;
    double primal, equality, dual;
    residuals(primal, equality, dual);  // (the costates of the returned iterate)
    const int N = static_cast<int>(st_.size()) - 1;
    for (int k = 0; k <= N; ++k) {
      const Stage& t = st_[k];
      out.x.push_back(t.z.head(nx_));
      out.costates.push_back(t.pi);
      if (k < N) out.u.push_back(t.z.tail(t.nz - nx_));
      out.objective += 0.5 * t.z.dot(t.H * t.z) + t.g.dot(t.z);
      VectorXd mult = VectorXd::Zero(st_[k].lg.size());
      Eigen::VectorXi active = Eigen::VectorXi::Zero(st_[k].lg.size());
      // The active set returned (a warm start's guess): where the interior point ended unpolished, a weakly
      // active row (a friction pyramid's facet at lift-off) is at s ~ lambda ~ sqrt(mu), and lambda > s calls
      // it either way; so a row counts as active from lambda > s / kReported on, for the warm start to hold
      // (its multiplier passes release a wrongly held row). Polished, s = 0 on the active rows and lambda = 0
      // on the others. On the Solo12 jump's last QP, a warm start from lambda > s failed and the cold solution
      // was 9e-4 off in the controls along the internal forces; from this set, the exact solution in two
      // factorizations.
      for (size_t j = 0; j < t.rows.row.size(); ++j) {
        const Eigen::Index i = static_cast<Eigen::Index>(j);
        mult[t.rows.row[j]] += t.rows.sign[j] * t.lambda[i];
        if (kReported * t.lambda[i] > t.s[i]) active[t.rows.row[j]] = t.rows.sign[j];
      }
      out.active_set.push_back(active);
      for (size_t i = 0; i < t.rows.eq_row.size(); ++i) mult[t.rows.eq_row[i]] = t.y[static_cast<Eigen::Index>(i)];
      out.multipliers.push_back(mult);
      const VectorXd v = t.F * t.z;
      for (Eigen::Index i = 0; i < v.size(); ++i)
        out.violation = std::max({out.violation, st_[k].lg[i] - v[i], v[i] - st_[k].ug[i]});
    }
    return std::move(out);
  }

 private:
  std::vector<Stage> st_;
  std::vector<MatrixXd> gains_;  // K_k of the last successful factorization
  int factorizations_ = 0;       // of the Newton systems (the solve's cost: O(N (nx + nu)^3) each)
  std::vector<std::array<VectorXd, 4>> backup_;  // z, s, lambda, y before a polish, or a barrier step's point
  std::vector<Eigen::Index> held_;               // a stage's held rows (redistribute_multipliers)
  Eigen::Index nx_;
  double hscale_ = 1.0, gscale_ = 1.0, bscale_ = 1.0, delta_ = kRegularization;
  // the workspace of the recursions (sized once): the cost-to-go and its products, Q_xx, Q_uu, K^T
  MatrixXd P_, PA_, PB_, Qxx_, Quu_, Qreg_, KT_;
  VectorXd p_, dx_, gu_, next_;
};

}  // namespace ocp_qp

using ocp_qp::Solver;

OcpQpResult solve_ocp_qp(const std::vector<OcpQpStageView>& stages, const VectorXd& x_init,
                         const OcpQpSettings& settings, const OcpQpActiveSet& guess) {
  if (!(settings.tolerance > 0) || settings.max_iterations < 0)
    throw InvalidArgument("solve_ocp_qp: tolerance must be > 0 and max_iterations >= 0");
  if (!(settings.feedback_weight >= 0) || !std::isfinite(settings.feedback_weight))
    throw InvalidArgument("solve_ocp_qp: feedback_weight must be finite and >= 0 (0: the last Newton system's gains)");
  if (!guess.empty()) {
    if (guess.size() != stages.size())
      throw InvalidArgument("solve_ocp_qp: the active set guess must have " + std::to_string(stages.size()) +
                            " stages (N + 1), got " + std::to_string(guess.size()));
    for (size_t k = 0; k < guess.size(); ++k) {
      if (guess[k].size() != stages[k].lg.size())
        throw InvalidArgument("solve_ocp_qp: the active set guess of stage " + std::to_string(k) + " must have " +
                              std::to_string(stages[k].lg.size()) + " entries (one per row), got " +
                              std::to_string(guess[k].size()));
      if (guess[k].size() && guess[k].cwiseAbs().maxCoeff() > 1)
        throw InvalidArgument("solve_ocp_qp: the active set guess of stage " + std::to_string(k) +
                              " has entries other than -1 (lower bound held), 0 (free), 1 (upper bound held)");
    }
  }
  return Solver(prepare(stages, x_init), x_init).run(settings, x_init, guess);
}

std::vector<OcpQpStageView> views(const std::vector<OcpQpStage>& stages) {
  return std::vector<OcpQpStageView>(stages.begin(), stages.end());
}

OcpQpBarrierSystem::OcpQpBarrierSystem(const std::vector<OcpQpStageView>& stages, const VectorXd& x_init,
                                       const OcpQpBarrierPoint& point, double feedback_weight) {
  if (!(feedback_weight >= 0) || !std::isfinite(feedback_weight))
    throw InvalidArgument("ocp_qp_barrier_step: feedback_weight must be finite and >= 0");
  solver_ = std::make_unique<Solver>(prepare(stages, x_init), x_init);  // (the stages checked before the point)
  const char* names[] = {"slack_lower", "slack_upper", "multiplier_lower", "multiplier_upper"};
  const std::vector<VectorXd>* parts[] = {&point.slack_lower, &point.slack_upper, &point.multiplier_lower,
                                          &point.multiplier_upper};
  for (int p = 0; p < 4; ++p) {
    if (parts[p]->size() != stages.size())
      throw InvalidArgument(std::string("ocp_qp_barrier_step: ") + names[p] + " must have " +
                            std::to_string(stages.size()) + " stages (N + 1), got " + std::to_string(parts[p]->size()));
    for (size_t k = 0; k < stages.size(); ++k) {
      const VectorXd& v = (*parts[p])[k];
      if (v.size() != stages[k].lg.size())
        throw InvalidArgument(std::string("ocp_qp_barrier_step: ") + names[p] + " of stage " + std::to_string(k) +
                              " must have " + std::to_string(stages[k].lg.size()) + " entries (one per row), got " +
                              std::to_string(v.size()));
      for (Eigen::Index i = 0; i < v.size(); ++i) {
        const double lg = stages[k].lg[i], ug = stages[k].ug[i];
        const bool equality = lg == ug, bounded = p % 2 == 0 ? std::isfinite(lg) : std::isfinite(ug);
        const bool read = equality ? p == 3 : bounded;
        if (read && !(equality ? std::isfinite(v[i]) : (v[i] > 0 && std::isfinite(v[i]))))
          throw InvalidArgument(std::string("ocp_qp_barrier_step: ") + names[p] + " of stage " + std::to_string(k) +
                                ", row " + std::to_string(i) +
                                (equality ? " must be finite" : " must be finite and > 0") +
                                ", got " + std::to_string(v[i]));
      }
    }
  }
  factored_ = solver_->factor_barrier(point, feedback_weight);
}

OcpQpBarrierSystem::~OcpQpBarrierSystem() = default;
OcpQpBarrierSystem::OcpQpBarrierSystem(OcpQpBarrierSystem&&) noexcept = default;
OcpQpBarrierSystem& OcpQpBarrierSystem::operator=(OcpQpBarrierSystem&&) noexcept = default;

int OcpQpBarrierSystem::factorizations() const { return solver_->factorizations(); }

OcpQpBarrierStep OcpQpBarrierSystem::step(double mu) {
  if (!(mu > 0) || !std::isfinite(mu)) throw InvalidArgument("ocp_qp_barrier_step: mu must be finite and > 0");
  for (size_t k = 0; k < solver_->stages().size(); ++k)
    solver_->set_bounds(k, solver_->stages()[k].lg, solver_->stages()[k].ug);  // (the stages' own)
  return solver_->barrier_step(mu, factored_);
}

OcpQpBarrierStep OcpQpBarrierSystem::step(double mu, const std::vector<VectorXd>& lg, const std::vector<VectorXd>& ug) {
  if (!(mu > 0) || !std::isfinite(mu)) throw InvalidArgument("ocp_qp_barrier_step: mu must be finite and > 0");
  const std::vector<Stage>& st = solver_->stages();
  if (lg.size() != st.size() || ug.size() != st.size())
    throw InvalidArgument("ocp_qp_barrier_step: the moved bounds lg and ug must have " + std::to_string(st.size()) +
                          " stages (N + 1), got " + std::to_string(lg.size()) + " and " + std::to_string(ug.size()));
  for (size_t k = 0; k < st.size(); ++k) {
    const Eigen::Index ng = st[k].lg.size();
    if (lg[k].size() != ng || ug[k].size() != ng)
      throw InvalidArgument("ocp_qp_barrier_step: the moved bounds lg and ug of stage " + std::to_string(k) +
                            " must have " + std::to_string(ng) + " entries (one per row), got " +
                            std::to_string(lg[k].size()) + " and " + std::to_string(ug[k].size()));
    for (Eigen::Index i = 0; i < ng; ++i) {
      const double l = lg[k][i], u = ug[k][i], l0 = st[k].lg[i], u0 = st[k].ug[i];
      const bool same = (l == u) == (l0 == u0) && std::isfinite(l) == std::isfinite(l0) &&
                        std::isfinite(u) == std::isfinite(u0) && !std::isnan(l) && !std::isnan(u) && l <= u;
      if (!same)
        throw InvalidArgument("ocp_qp_barrier_step: row " + std::to_string(i) + " of stage " + std::to_string(k) +
                              " moved to the bounds [" + std::to_string(l) + ", " + std::to_string(u) + "] from [" +
                              std::to_string(l0) + ", " + std::to_string(u0) +
                              "]: moved bounds keep the rows' equalities and finite sides, lg <= ug, no NaN");
    }
  }
  for (size_t k = 0; k < st.size(); ++k) solver_->set_bounds(k, lg[k], ug[k]);
  return solver_->barrier_step(mu, factored_);
}

OcpQpBarrierStep ocp_qp_barrier_step(const std::vector<OcpQpStageView>& stages, const VectorXd& x_init,
                                     const OcpQpBarrierPoint& point, double mu, double feedback_weight) {
  if (!(mu > 0) || !std::isfinite(mu)) throw InvalidArgument("ocp_qp_barrier_step: mu must be finite and > 0");
  return OcpQpBarrierSystem(stages, x_init, point, feedback_weight).step(mu);
}

}  // namespace pyoptc
