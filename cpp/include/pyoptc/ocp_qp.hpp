#pragma once
// A linear-quadratic optimal control problem with inequality and equality rows (the subproblem of a
// sequential-quadratic-programming step of a shooting OCP, or a linear MPC problem):
//   min  sum_{k<N} 1/2 [x;u]^T [Q S^T; S R] [x;u] + q^T x + r^T u  +  1/2 x_N^T Q_N x_N + q_N^T x_N
//   s.t. x_0 = x_init,   x_{k+1} = A_k x_k + B_k u_k + b_k,
//        lg_k <= C_k x_k + D_k u_k <= ug_k    (k = 0..N, no D_N; an infinite bound drops that side, lg = ug is
//                                              an equality row)
// solved by a primal-dual interior point (Mehrotra's predictor-corrector, SIAM J. Optim. 2, 1992) whose Newton
// systems are Riccati recursions over the stages (Rao, Wright & Rawlings, "Application of interior-point
// methods to model predictive control", JOTA 99, 1998): the inequality rows' barrier adds G^T (Lambda / S) G to
// each stage's Hessian, the equality rows enter with a primal-dual regularization delta (E dz - delta dy =
// -r_e: the proximal method of multipliers, Friedlander & Orban, Math. Prog. Comp. 4, 2012), so that every
// stage keeps the plain Riccati form, which costs O(N (nx + nu)^3) per solve instead of a sparse LDL of the
// whole KKT system (HPIPM solves the same problem the same way; Frison & Diehl, IFAC 2020). The iterates keep
// the dynamics exactly (a rollout from x_init, then steps that satisfy them). Given a guess of the active set
// (an SQP's previous QP, a receding horizon's last solve), it first tries that set: its equality-constrained LQ
// and the primal-dual active-set updates, a few Riccati factorizations instead of the interior point's
// ten or more; the interior point runs only if the guess does not lead to the solution. Mathematics only: no
// robot here.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace pyoptc {

// Stage k of the problem above; for the last stage (k = N) only Q, q, C, lg and ug are read.
struct OcpQpStage {
  Eigen::MatrixXd A, B, Q, S, R, C, D;
  Eigen::VectorXd b, q, r, lg, ug;
};

// Stage k's data as OcpQpStage's, borrowed in any storage order (an OcpQpStage's column-major matrices, or a
// caller's row-major arrays, NumPy's): the solvers read it once, into their own form, and keep no reference.
struct OcpQpStageView {
  using Matrix = Eigen::Map<const Eigen::MatrixXd, 0, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>>;
  using Vector = Eigen::Map<const Eigen::VectorXd>;
  Matrix A, B, Q, S, R, C, D;
  Vector b, q, r, lg, ug;

  static Matrix column_major(const Eigen::MatrixXd& M) { return {M.data(), M.rows(), M.cols(), {M.rows(), 1}}; }
  static Matrix row_major(const double* data, Eigen::Index rows, Eigen::Index cols) {
    return {data, rows, cols, {1, cols}};
  }
  static Vector vector(const Eigen::VectorXd& v) { return {v.data(), v.size()}; }
  explicit OcpQpStageView(const OcpQpStage& s)
      : A(column_major(s.A)), B(column_major(s.B)), Q(column_major(s.Q)), S(column_major(s.S)),
        R(column_major(s.R)), C(column_major(s.C)), D(column_major(s.D)), b(vector(s.b)), q(vector(s.q)),
        r(vector(s.r)), lg(vector(s.lg)), ug(vector(s.ug)) {}
  OcpQpStageView(Matrix A_, Matrix B_, Matrix Q_, Matrix S_, Matrix R_, Matrix C_, Matrix D_, Vector b_, Vector q_,
                 Vector r_, Vector lg_, Vector ug_)
      : A(A_), B(B_), Q(Q_), S(S_), R(R_), C(C_), D(D_), b(b_), q(q_), r(r_), lg(lg_), ug(ug_) {}
};

// The views of stages
std::vector<OcpQpStageView> views(const std::vector<OcpQpStage>& stages);

// Which rows hold at the solution, per stage (ng_k,): +1 its upper bound, -1 its lower one, 0 neither (an
// equality row always holds; a side without a bound cannot). A guess, for a warm start; empty: none.
using OcpQpActiveSet = std::vector<Eigen::VectorXi>;

struct OcpQpSettings {
  double tolerance = 1e-10;   // on the complementarity, the rows' violation and the reduced gradient (scaled)
  int max_iterations = 100;  // interior-point iterations
  double feedback_weight = 0.0;  // > 0: the feedback gains from the returned iterate with every row's weight capped
                                 // there (the inequalities min(lambda / s, it), the equalities it): soft rows
};

struct OcpQpResult {
  std::vector<Eigen::VectorXd> x;            // (N + 1) states
  std::vector<Eigen::VectorXd> u;            // N controls
  std::vector<Eigen::VectorXd> multipliers;  // (N + 1) per stage (ng_k,): d objective / d ug_k (>= 0 on an
                                             // active upper bound, <= 0 on a lower one, free on an equality)
  std::vector<Eigen::VectorXd> costates;     // (N + 1) pi_k (nx,), the multipliers of the dynamics into x_k
                                             // (pi_0 of x_0 = x_init): pi_N = dL/dx_N, pi_k = dL/dx_k +
                                             // A_k^T pi_{k+1}, L the Lagrangian (objective + multipliers^T rows)
  std::vector<Eigen::MatrixXd> feedback;    // N gains K_k (nu, nx): du_k = K_k dx_k + k_k, the Riccati
                                             // factorization of the last Newton system (the dynamics, each stage's
                                             // Hessian + E^T E / delta + G^T W G: W the barrier's lambda / s, or
                                             // once polished a held row's weight, 1e6 max|H| / |row|^2, on the
                                             // active rows and 0 on the others; for a closed-loop rollout); empty
                                             // when no factorization succeeded
  OcpQpActiveSet active_set;  // the rows held at the returned iterate (their multiplier above 1e-3 their slack:
                              // weakly active rows of an unpolished iterate counted in, for a warm start)
  int iterations = 0;          // interior-point iterations (0 when the guessed active set led to the solution)
  bool warm_started = false;   // the guessed active set led to the solution (then polished, to round-off)
  int factorizations = 0;      // Riccati factorizations in all (interior-point iterations, active sets tried, gains)
  bool converged = false;
  std::string status;        // "converged" (complementary and feasible to the tolerance, and stationary, polished
                             // or else no longer moving, or the barrier's weights overflowed there); "max_iterations";
                             // "singular": a stage's Newton system could not be factored before (the Hessian not
                             // positive definite on the controls, or infeasible rows); "diverged": a non-finite
                             // step (likely infeasible rows). x and u are then the last iterate.
  double objective = 0.0;
  double violation = 0.0;        // max over the rows of how far they are outside [lg, ug]
  double complementarity = 0.0;  // s^T lambda / m at the last iterate
  double dual_residual = 0.0;    // max |reduced gradient of the Lagrangian| along the controls there
};

// A primal-dual point of the problem's rows, per stage (ng_k,): each inequality side's slack (lower: row - lg,
// upper: ug - row; > 0) and multiplier (> 0), and each equality row's multiplier (in multiplier_upper). The
// entries of a side without a bound (and multiplier_lower and both slacks of an equality row) are not read.
struct OcpQpBarrierPoint {
  std::vector<Eigen::VectorXd> slack_lower, slack_upper, multiplier_lower, multiplier_upper;
};

// One Newton step of the problem's barrier subproblem (s o lambda = mu) from a given primal-dual point: the
// iteration of an interior point on a nonlinear OCP whose linearization this QP is, its slacks and multipliers
// carried across the iterations (IPOPT's scheme, Waechter & Biegler, Math. Prog. 106, 2006; FATROP's on the
// Riccati recursion, Vanroye et al., IROS 2023): one factorization of the Newton system, the solver's own,
// at z = the rollout of x_init with u = 0 and the point's s, lambda and equality multipliers; the equality rows
// met exactly (the step of their regularized system refined on that factorization).
struct OcpQpBarrierStep {
  std::vector<Eigen::VectorXd> x;   // (N + 1) states after the full step (the rollout plus the Newton step)
  std::vector<Eigen::VectorXd> u;   // N controls
  OcpQpBarrierPoint direction;      // the steps of the point's slacks and multipliers (its layout)
  std::vector<Eigen::MatrixXd> feedback;  // N gains (as OcpQpResult's; feedback_weight > 0 caps the weights)
  std::vector<Eigen::VectorXd> costates;  // (N + 1) pi_k after the full step (as OcpQpResult's)
  double primal_residual = 0.0;  // at the given point: max |row + slack - bound| over the inequality sides
  double dual_residual = 0.0;    // there: max |reduced gradient of the Lagrangian along the controls|
  int factorizations = 0;        // of its system (1, or 2 with feedback_weight > 0), however many steps it gave
  bool ok = false;     // false: the Newton system could not be factored, or its step is not finite
  std::string status;  // "step", "singular" (not factored: see OcpQpResult), "diverged" (a non-finite step)
};

namespace ocp_qp {
class Solver;
}

// The Newton system of the barrier subproblem at one primal-dual point, factored once: its steps toward
// s o lambda = mu for several mu (an interior point whose mu falls at the same iterate), or with the rows' bounds
// moved (IPOPT's second-order correction: the same rows, point and factorization; Waechter & Biegler 2006, sec.
// 2.4), each by one backward and forward solve on that factorization, not a factorization of its own.
class OcpQpBarrierSystem {
 public:
  // InvalidArgument as solve_ocp_qp, and on a point of the wrong sizes, a non-positive or non-finite slack or
  // multiplier of a bounded side, a non-finite equality multiplier, or feedback_weight < 0 or not finite.
  OcpQpBarrierSystem(const std::vector<OcpQpStageView>& stages, const Eigen::VectorXd& x_init,
                     const OcpQpBarrierPoint& point, double feedback_weight = 0.0);
  OcpQpBarrierSystem(const std::vector<OcpQpStage>& stages, const Eigen::VectorXd& x_init,
                     const OcpQpBarrierPoint& point, double feedback_weight = 0.0)
      : OcpQpBarrierSystem(views(stages), x_init, point, feedback_weight) {}
  ~OcpQpBarrierSystem();
  OcpQpBarrierSystem(OcpQpBarrierSystem&&) noexcept;
  OcpQpBarrierSystem& operator=(OcpQpBarrierSystem&&) noexcept;

  // The step at mu (InvalidArgument on mu <= 0 or not finite); not ok when the system could not be factored.
  OcpQpBarrierStep step(double mu);
  // The step at mu with the stages' rows bounded by lg, ug instead (per stage, the stages' sizes; the same
  // equality rows, lg = ug, and the same sides finite: InvalidArgument naming the stage and row otherwise).
  OcpQpBarrierStep step(double mu, const std::vector<Eigen::VectorXd>& lg, const std::vector<Eigen::VectorXd>& ug);
  // The Riccati factorizations made (1, or 2 with feedback_weight > 0: its gains' own system)
  int factorizations() const;

 private:
  std::unique_ptr<ocp_qp::Solver> solver_;
  bool factored_ = false;
};

// One barrier step, OcpQpBarrierSystem(stages, x_init, point, feedback_weight).step(mu) (its InvalidArguments).
OcpQpBarrierStep ocp_qp_barrier_step(const std::vector<OcpQpStageView>& stages, const Eigen::VectorXd& x_init,
                                     const OcpQpBarrierPoint& point, double mu, double feedback_weight = 0.0);
inline OcpQpBarrierStep ocp_qp_barrier_step(const std::vector<OcpQpStage>& stages, const Eigen::VectorXd& x_init,
                                            const OcpQpBarrierPoint& point, double mu, double feedback_weight = 0.0) {
  return ocp_qp_barrier_step(views(stages), x_init, point, mu, feedback_weight);
}

// The solution of the problem (InvalidArgument on inconsistent sizes, non-finite data, lg > ug, or a guess
// of the active set of the wrong size or with entries other than -1, 0, 1).
OcpQpResult solve_ocp_qp(const std::vector<OcpQpStageView>& stages, const Eigen::VectorXd& x_init,
                         const OcpQpSettings& settings = {}, const OcpQpActiveSet& guess = {});
inline OcpQpResult solve_ocp_qp(const std::vector<OcpQpStage>& stages, const Eigen::VectorXd& x_init,
                                const OcpQpSettings& settings = {}, const OcpQpActiveSet& guess = {}) {
  return solve_ocp_qp(views(stages), x_init, settings, guess);
}

}  // namespace pyoptc
