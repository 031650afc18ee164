// The Riccati interior point of ocp_qp.hpp on problems with closed-form solutions.
#include <array>
#include <cmath>

#include <doctest/doctest.h>

#include "pyoptc/errors.hpp"
#include "pyoptc/ocp_qp.hpp"

using namespace pyoptc;

namespace {

// x_{k+1} = x_k + u_k (scalar), cost 1/2 sum (q x^2 + u^2) + 1/2 q_N x_N^2.
std::vector<OcpQpStage> integrator(int N, double q, double qN) {
  std::vector<OcpQpStage> st(N + 1);
  for (int k = 0; k <= N; ++k) {
    OcpQpStage& s = st[k];
    s.Q = Eigen::MatrixXd::Constant(1, 1, k < N ? q : qN);
    s.q = Eigen::VectorXd::Zero(1);
    s.C = Eigen::MatrixXd::Zero(0, 1), s.lg = s.ug = Eigen::VectorXd::Zero(0);
    if (k < N) {
      s.A = s.B = s.R = Eigen::MatrixXd::Identity(1, 1);
      s.S = Eigen::MatrixXd::Zero(1, 1), s.b = s.r = Eigen::VectorXd::Zero(1), s.D = Eigen::MatrixXd::Zero(0, 1);
    }
  }
  return st;
}

}  // namespace

TEST_CASE("one step: u = -qN x0 / (1 + qN), the scalar Riccati solution") {
  const auto st = integrator(1, 0.0, 3.0);
  const auto res = solve_ocp_qp(st, Eigen::VectorXd::Constant(1, 2.0));
  CHECK(res.converged);
  CHECK(std::abs(res.u[0][0] + 3.0 * 2.0 / 4.0) < 1e-12);
  CHECK(std::abs(res.x[1][0] - 2.0 / 4.0) < 1e-12);
  CHECK(std::abs(res.objective - 0.5 * (2.25 + 3.0 * 0.25)) < 1e-12);
  // and its feedback: u_0 = K x_0 with K = -qN / (1 + qN) whatever x_0
  REQUIRE(res.feedback.size() == 1);
  CHECK(std::abs(res.feedback[0](0, 0) + 3.0 / 4.0) < 1e-12);
}

TEST_CASE("an active bound: u0 >= -0.5 holds the one-step solution at the bound, its multiplier the gradient") {
  auto st = integrator(1, 0.0, 3.0);
  st[0].C = Eigen::MatrixXd::Zero(1, 1), st[0].D = Eigen::MatrixXd::Identity(1, 1);
  st[0].lg = Eigen::VectorXd::Constant(1, -0.5), st[0].ug = Eigen::VectorXd::Constant(1, INFINITY);
  const auto res = solve_ocp_qp(st, Eigen::VectorXd::Constant(1, 2.0));
  CHECK(res.converged);
  CHECK(std::abs(res.u[0][0] + 0.5) < 1e-8);
  // d/du [1/2 u^2 + 3/2 (2 + u)^2] at u = -0.5: u + 3 (2 + u) = 4; stationarity 4 + multiplier = 0
  CHECK(std::abs(res.multipliers[0][0] + 4.0) < 1e-6);
}

TEST_CASE("a warm start from the active set {u0 >= -0.5} is that solution, reached without the interior point") {
  auto st = integrator(1, 0.0, 3.0);
  st[0].C = Eigen::MatrixXd::Zero(1, 1), st[0].D = Eigen::MatrixXd::Identity(1, 1);
  st[0].lg = Eigen::VectorXd::Constant(1, -0.5), st[0].ug = Eigen::VectorXd::Constant(1, INFINITY);
  st[1].lg = st[1].ug = Eigen::VectorXd::Zero(0);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(1, 2.0);
  const auto cold = solve_ocp_qp(st, x0);
  REQUIRE(cold.active_set.size() == 2);
  CHECK(cold.active_set[0][0] == -1);  // the lower bound
  for (int guess : {-1, 0}) {  // the right set, and the free one that the active-set update corrects
    const auto res = solve_ocp_qp(st, x0, {}, {Eigen::VectorXi::Constant(1, guess), Eigen::VectorXi(0)});
    CHECK(res.warm_started);
    CHECK(res.iterations == 0);
    CHECK(std::abs(res.u[0][0] + 0.5) < 1e-12);
    CHECK(std::abs(res.multipliers[0][0] + 4.0) < 1e-10);  // (exact: from the stationarity)
  }
  CHECK_THROWS_AS(solve_ocp_qp(st, x0, {}, {Eigen::VectorXi::Constant(1, 3), Eigen::VectorXi(0)}), InvalidArgument);
  CHECK_THROWS_AS(solve_ocp_qp(st, x0, {}, {Eigen::VectorXi::Constant(1, 1)}), InvalidArgument);
}

TEST_CASE("a terminal equality x_N = 1 is met exactly, whatever the weights") {
  auto st = integrator(4, 1.0, 0.0);
  st[4].C = Eigen::MatrixXd::Identity(1, 1), st[4].lg = st[4].ug = Eigen::VectorXd::Constant(1, 1.0);
  const auto res = solve_ocp_qp(st, Eigen::VectorXd::Constant(1, -1.0));
  CHECK(res.converged);
  CHECK(std::abs(res.x[4][0] - 1.0) < 1e-10);
  // by symmetry of the cost about the middle knot, x_2 = 0
  CHECK(std::abs(res.x[2][0]) < 1e-10);
}

TEST_CASE("inconsistent data is refused") {
  auto st = integrator(2, 1.0, 1.0);
  st[1].B = Eigen::MatrixXd::Identity(2, 2);
  CHECK_THROWS_AS(solve_ocp_qp(st, Eigen::VectorXd::Zero(1)), InvalidArgument);
  auto bounds = integrator(2, 1.0, 1.0);
  bounds[0].C = Eigen::MatrixXd::Zero(1, 1), bounds[0].D = Eigen::MatrixXd::Identity(1, 1);
  bounds[0].lg = Eigen::VectorXd::Constant(1, 1.0), bounds[0].ug = Eigen::VectorXd::Constant(1, 0.0);
  CHECK_THROWS_AS(solve_ocp_qp(bounds, Eigen::VectorXd::Zero(1)), InvalidArgument);
}

TEST_CASE("a barrier step on u0 >= -0.5 is the 1-D Newton step of the barrier KKT conditions, in closed form") {
  // min 1/2 u^2 + 3/2 (2 + u)^2, s = u + 0.5 > 0: from u = 0 and (s, lambda), Newton on 4 u + 6 - lambda = 0,
  // s - u = 0.5, s lambda = mu gives du = (mu - lambda / 2 - 6 s + s lambda) / (lambda + 4 s), ds = 0.5 - s + du,
  // dlambda = 4 du + 6 - lambda; after the step pi_1 = 3 x_1
  auto st = integrator(1, 0.0, 3.0);
  st[0].C = Eigen::MatrixXd::Zero(1, 1), st[0].D = Eigen::MatrixXd::Identity(1, 1);
  st[0].lg = Eigen::VectorXd::Constant(1, -0.5), st[0].ug = Eigen::VectorXd::Constant(1, INFINITY);
  const double s = 1.0, lambda = 2.0, mu = 0.1;
  OcpQpBarrierPoint point;
  point.slack_lower = {Eigen::VectorXd::Constant(1, s), Eigen::VectorXd::Zero(0)};
  point.multiplier_lower = {Eigen::VectorXd::Constant(1, lambda), Eigen::VectorXd::Zero(0)};
  point.slack_upper = point.multiplier_upper = {Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(0)};  // (not read)
  const auto res = ocp_qp_barrier_step(st, Eigen::VectorXd::Constant(1, 2.0), point, mu);
  REQUIRE(res.ok);
  CHECK(res.status == "step");
  CHECK(res.factorizations == 1);
  const double du = (mu - lambda / 2 - 6 * s + s * lambda) / (lambda + 4 * s);
  CHECK(std::abs(res.u[0][0] - du) < 1e-12);
  CHECK(std::abs(res.x[1][0] - (2.0 + du)) < 1e-12);
  CHECK(std::abs(res.direction.slack_lower[0][0] - (0.5 - s + du)) < 1e-12);
  CHECK(std::abs(res.direction.multiplier_lower[0][0] - (4 * du + 6 - lambda)) < 1e-12);
  CHECK(std::abs(res.costates[1][0] - 3.0 * (2.0 + du)) < 1e-12);
  point.slack_lower[0][0] = 0.0;  // (a bounded side's slack must be > 0)
  CHECK_THROWS_AS(ocp_qp_barrier_step(st, Eigen::VectorXd::Constant(1, 2.0), point, mu), InvalidArgument);
  point.slack_lower[0][0] = s;
  CHECK_THROWS_AS(ocp_qp_barrier_step(st, Eigen::VectorXd::Constant(1, 2.0), point, 0.0), InvalidArgument);
}

TEST_CASE("a barrier system factors once and steps for each mu and for moved bounds") {
  // The problem above with the row u >= lg: from u = 0 the Newton step is du = (mu - lambda c - 6 s + s lambda) /
  // (lambda + 4 s), c = -lg (4 du - dlambda = lambda - 6, ds - du = c - s, lambda ds + s dlambda = mu - s lambda)
  auto st = integrator(1, 0.0, 3.0);
  st[0].C = Eigen::MatrixXd::Zero(1, 1), st[0].D = Eigen::MatrixXd::Identity(1, 1);
  st[0].lg = Eigen::VectorXd::Constant(1, -0.5), st[0].ug = Eigen::VectorXd::Constant(1, INFINITY);
  const double s = 1.0, lambda = 2.0;
  OcpQpBarrierPoint point;
  point.slack_lower = {Eigen::VectorXd::Constant(1, s), Eigen::VectorXd::Zero(0)};
  point.multiplier_lower = {Eigen::VectorXd::Constant(1, lambda), Eigen::VectorXd::Zero(0)};
  point.slack_upper = point.multiplier_upper = {Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(0)};
  OcpQpBarrierSystem system(st, Eigen::VectorXd::Constant(1, 2.0), point);
  auto du = [&](double mu, double c) { return (mu - lambda * c - 6 * s + s * lambda) / (lambda + 4 * s); };
  const std::vector<Eigen::VectorXd> lg = {Eigen::VectorXd::Constant(1, -0.7), Eigen::VectorXd::Zero(0)},
                                     ug = {Eigen::VectorXd::Constant(1, INFINITY), Eigen::VectorXd::Zero(0)};
  const auto first = system.step(0.1);
  CHECK(std::abs(first.u[0][0] - du(0.1, 0.5)) < 1e-12);
  CHECK(std::abs(system.step(1e-4).u[0][0] - du(1e-4, 0.5)) < 1e-12);
  const auto moved = system.step(0.1, lg, ug);
  CHECK(std::abs(moved.u[0][0] - du(0.1, 0.7)) < 1e-12);
  CHECK(std::abs(moved.direction.slack_lower[0][0] - (0.7 - s + du(0.1, 0.7))) < 1e-12);
  CHECK(system.step(0.1).u[0][0] == first.u[0][0]);  // (the moved bounds were for that step only)
  CHECK(system.factorizations() == 1);
  const std::vector<Eigen::VectorXd> infinite = {Eigen::VectorXd::Constant(1, -INFINITY), Eigen::VectorXd::Zero(0)};
  CHECK_THROWS_AS(system.step(0.1, infinite, ug), InvalidArgument);  // (a side's bound must stay finite)
  CHECK_THROWS_AS(system.step(0.1, {lg[0]}, {ug[0]}), InvalidArgument);
}

TEST_CASE("stages viewed in row-major storage (NumPy's) give the solution of their column-major copies, to the bit") {
  // x in R^2, u in R^2 (so that a transposed read would show), a coupling S, an upper bound on
  // 0.5 x_0 - 0.2 x_1 + u_0 + 2 u_1
  const int N = 3;
  std::vector<OcpQpStage> st(N + 1);
  for (int k = 0; k <= N; ++k) {
    OcpQpStage& s = st[k];
    s.Q = (Eigen::MatrixXd(2, 2) << 2.0, 0.3, 0.3, 1.0 + k).finished();
    s.q = (Eigen::VectorXd(2) << 0.1 * k, -1.0).finished();
    s.C = (Eigen::MatrixXd(1, 2) << 0.5, -0.2).finished();
    s.lg = Eigen::VectorXd::Constant(1, -INFINITY), s.ug = Eigen::VectorXd::Constant(1, -0.5);
    if (k < N) {
      s.A = (Eigen::MatrixXd(2, 2) << 1.0, 0.1, 0.0, 1.0).finished();
      s.B = (Eigen::MatrixXd(2, 2) << 0.0, 0.2, 0.1, 0.3).finished();
      s.S = (Eigen::MatrixXd(2, 2) << 0.1, 0.0, 0.2, -0.1).finished();
      s.R = (Eigen::MatrixXd(2, 2) << 1.0, 0.2, 0.2, 2.0).finished();
      s.b = (Eigen::VectorXd(2) << 0.0, -0.05).finished(), s.r = Eigen::VectorXd::Constant(2, 0.2);
      s.D = (Eigen::MatrixXd(1, 2) << 1.0, 2.0).finished();
    }
  }
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  std::vector<std::array<RowMajor, 7>> copies;  // (A, B, Q, S, R, C, D row-major)
  for (const OcpQpStage& s : st) copies.push_back({s.A, s.B, s.Q, s.S, s.R, s.C, s.D});
  std::vector<OcpQpStageView> rows;
  for (size_t k = 0; k < st.size(); ++k) {
    auto view = [&](int i) {
      return OcpQpStageView::row_major(copies[k][i].data(), copies[k][i].rows(), copies[k][i].cols());
    };
    const OcpQpStage& s = st[k];
    rows.emplace_back(view(0), view(1), view(2), view(3), view(4), view(5), view(6), OcpQpStageView::vector(s.b),
                      OcpQpStageView::vector(s.q), OcpQpStageView::vector(s.r), OcpQpStageView::vector(s.lg),
                      OcpQpStageView::vector(s.ug));
  }
  const Eigen::VectorXd x0 = (Eigen::VectorXd(2) << 1.0, -0.5).finished();
  const auto a = solve_ocp_qp(st, x0), b = solve_ocp_qp(rows, x0);
  REQUIRE(a.converged);
  int held = 0;  // (a bound holds: the rows are read, not only the costs)
  for (const auto& set : a.active_set) held += set.size() ? set[0] : 0;
  CHECK(held > 0);
  for (int k = 0; k < N; ++k) CHECK(a.u[k] == b.u[k]);
  for (int k = 0; k <= N; ++k) CHECK(a.x[k] == b.x[k]);
}
