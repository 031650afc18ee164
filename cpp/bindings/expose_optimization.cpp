// Optimization: the linear-quadratic OCP solver (ocp_qp.hpp); the bindings convert, the solver decides.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <optional>

#include "pyoptc/errors.hpp"
#include "pyoptc/ocp_qp.hpp"

namespace py = pybind11;

namespace pyoptc::bind {

using Matrices = std::vector<Eigen::MatrixXd>;
using Vectors = std::vector<Eigen::VectorXd>;

static void check_count(size_t got, size_t want, const char* what) {
  if (got != want)
    throw InvalidArgument(std::string("solve_ocp_qp: ") + what + " must have " + std::to_string(want) +
                          " stages, got " + std::to_string(got));
}

static py::array_t<double> stacked(const Vectors& v, Eigen::Index n) {
  py::array_t<double> out({static_cast<py::ssize_t>(v.size()), static_cast<py::ssize_t>(n)});
  auto a = out.mutable_unchecked<2>();
  for (size_t i = 0; i < v.size(); ++i)
    for (Eigen::Index j = 0; j < n; ++j) a(static_cast<py::ssize_t>(i), j) = v[i][j];
  return out;
}

void expose_optimization(py::module_& m) {
  m.def(
      "solve_ocp_qp",
      [](const Matrices& A, const Matrices& B, const Vectors& b, const Matrices& Q, const Matrices& S,
         const Matrices& R, const Vectors& q, const Vectors& r, const Matrices& C, const Matrices& D,
         const Vectors& lg, const Vectors& ug, const Eigen::VectorXd& x_init, double tolerance, int max_iterations,
         double feedback_weight, const std::optional<Vectors>& active_set) {
        const size_t N = A.size();
        check_count(B.size(), N, "B");
        check_count(b.size(), N, "b");
        check_count(S.size(), N, "S");
        check_count(R.size(), N, "R");
        check_count(r.size(), N, "r");
        check_count(D.size(), N, "D");
        check_count(Q.size(), N + 1, "Q");
        check_count(q.size(), N + 1, "q");
        check_count(C.size(), N + 1, "C");
        check_count(lg.size(), N + 1, "lg");
        check_count(ug.size(), N + 1, "ug");
        std::vector<OcpQpStage> stages(N + 1);
        for (size_t k = 0; k <= N; ++k) {
          OcpQpStage& s = stages[k];
          s.Q = Q[k], s.q = q[k], s.C = C[k], s.lg = lg[k], s.ug = ug[k];
          if (k < N) s.A = A[k], s.B = B[k], s.b = b[k], s.S = S[k], s.R = R[k], s.r = r[k], s.D = D[k];
        }
        OcpQpActiveSet guess;  // (read as numbers: 0.5 or 2**40 are refused, not truncated or wrapped)
        for (const Eigen::VectorXd& a : active_set.value_or(Vectors{})) {
          Eigen::VectorXi g(a.size());
          for (Eigen::Index i = 0; i < a.size(); ++i) g[i] = (a[i] == -1.0 || a[i] == 0.0 || a[i] == 1.0) ? static_cast<int>(a[i]) : 2;
          guess.push_back(g);
        }
        OcpQpResult res;
        {
          py::gil_scoped_release release;
          res = solve_ocp_qp(stages, x_init, {tolerance, max_iterations, feedback_weight}, guess);
        }
        const Eigen::Index nu = N ? B[0].cols() : 0;
        py::dict out;
        out["x"] = stacked(res.x, x_init.size());
        out["u"] = stacked(res.u, nu);
        py::list mult;
        for (const auto& v : res.multipliers) mult.append(py::cast(v));
        out["multipliers"] = mult;
        out["costates"] = stacked(res.costates, x_init.size());
        py::list feedback;
        for (const auto& K : res.feedback) feedback.append(py::cast(K));
        out["feedback"] = feedback;
        py::list active;
        for (const auto& a : res.active_set) active.append(py::cast(a));
        out["active_set"] = active;
        out["warm_started"] = res.warm_started;
        out["factorizations"] = res.factorizations;
        out["iterations"] = res.iterations;
        out["converged"] = res.converged;
        out["status"] = res.status;
        out["objective"] = res.objective;
        out["violation"] = res.violation;
        out["complementarity"] = res.complementarity;
        out["dual_residual"] = res.dual_residual;
        return out;
      },
      py::arg("A"), py::arg("B"), py::arg("b"), py::arg("Q"), py::arg("S"), py::arg("R"), py::arg("q"), py::arg("r"),
      py::arg("C"), py::arg("D"), py::arg("lg"), py::arg("ug"), py::arg("x_init"), py::kw_only(),
      py::arg("tolerance") = 1e-10, py::arg("max_iterations") = 100, py::arg("feedback_weight") = 0.0,
      py::arg("active_set") = py::none(),
      R"(Solve the linear-quadratic optimal control problem with stage rows

    min  sum_{k<N} 1/2 [x;u]^T [[Q, S^T], [S, R]] [x;u] + q^T x + r^T u  +  1/2 x_N^T Q_N x_N + q_N^T x_N
    s.t. x_0 = x_init,  x_{k+1} = A_k x_k + B_k u_k + b_k,
         lg_k <= C_k x_k + D_k u_k <= ug_k   (k = 0..N; no D_N; +-inf drops a side; lg = ug: an equality)

by a primal-dual interior point (Mehrotra's predictor-corrector) with a Riccati recursion over the stages for
each Newton step (Rao, Wright & Rawlings 1998; HPIPM's method): O(N (nx + nu)^3) per iteration.

A, B, b, S, R, r, D: N stages each (sequences or stacked arrays): A (nx, nx), B (nx, nu), b (nx,), S (nu, nx),
R (nu, nu), r (nu,), D (ng_k, nu); Q (nx, nx), q (nx,), C (ng_k, nx), lg, ug (ng_k,): N + 1 stages (the last
the terminal one); ng_k may differ per stage (0: an empty (0, nx) C and (0, nu) D). Q and R are symmetrized;
the Hessian must be positive definite on the controls once the rows' barrier is added (positive
semi-definite on the states). tolerance: on the complementarity, the rows' violation and the reduced
gradient, relative to the data's largest entries.

Returns {x (N + 1, nx), u (N, nu), multipliers: N + 1 arrays (ng_k,) in CasADi's conic sign convention
(> 0 where the upper bound is active, < 0 on a lower one; near the solution from the active set's
equality-constrained problem, exact to round-off; at a degenerate vertex, more active rows than the variables
they bind as a friction pyramid at a zero force, one choice of the right signs among many), costates
(N + 1, nx): the multipliers pi_k of the dynamics into x_k (pi_0 of x_0 = x_init; pi_N = dL/dx_N,
pi_k = dL/dx_k + A_k^T pi_(k+1) with L = objective + multipliers^T rows), feedback: N
arrays K_k (nu, nx), the gains of the Riccati factorization of the last Newton system (du_k = K_k dx_k + k_k
minimizes the step's quadratic model over
dx_(k+1) = A_k dx_k + B_k du_k with each stage's Hessian [[Q, S^T], [S, R]] + G^T diag(w) G + E^T E / delta:
E the equality rows, delta = 1e-6 / max|H|, G the inequality rows with the barrier's weights w = lambda / s,
or, once the solution is polished, w = 1e6 max|H| / |row|^2 (at most 1 / delta) on the active rows and 0 on the others; with no rows, the
finite-horizon LQR's gains; feedback_weight > 0: instead at the returned iterate with every weight capped,
w = min(lambda / s, feedback_weight) and feedback_weight on the equality rows, rows held softly; for a
closed-loop rollout of a nonlinear model; empty if no factorization succeeded), active_set: N + 1 int arrays
(ng_k,), the rows held at the solution (+1 the upper bound, -1 the lower one, 0 free; 0 on equality rows; a
row whose multiplier exceeds 1e-3 times its slack: an unpolished solution's weakly active rows count as held),
warm_started, iterations (interior-point iterations), factorizations (the Riccati factorizations in all: the
iterations, the active sets tried and the gains; the solve's cost), converged, status ("converged": complementary and feasible to the tolerance and
stationary, polished, or else no longer moving, or the barrier weights of the active rows overflowed there;
"max_iterations"; "singular": a stage's Newton system could not be
factored before, the Hessian not positive definite on the controls or the rows infeasible; "diverged": a
non-finite step, the rows likely infeasible; x and u are then the last finite iterate), objective,
violation (the rows' largest excess over their bounds), complementarity (s^T lambda / m), dual_residual
(the largest reduced gradient of the Lagrangian along the controls)}.
active_set (optional): a guess of that active set in the same form (a previous solve's, e.g. the last SQP
iteration's QP), a warm start: that set's equality-constrained problem is solved first and corrected by the
primal-dual active-set update (a few Riccati factorizations); the interior point runs only if that does not
reach the solution (warm_started False). The result is the same solution either way, to the tolerance.
ValueError on inconsistent sizes, non-finite data, lg > ug, or an active_set guess not of N + 1 arrays (ng_k,)
of -1, 0, 1.)");
}

}  // namespace pyoptc::bind
