// The simulator (simulate.hpp): orders of convergence on a pendulum against a fine reference (Euler
// and semi-implicit Euler 1, RK4 4, dopri5 to its tolerance), energy conservation of RK4 on a
// conservative tree, saturation, the sensitivities against finite differences, batches, and the
// errors.
#include <cmath>

#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/simulate.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;
using Eigen::VectorXd;

namespace {

// A point mass m on a massless rod of length l, turning about z; gravity -y.
std::shared_ptr<const Model> pendulum() {
  ModelBuilder builder("base");
  LinkSpec rod;
  rod.name = "rod", rod.parent = "base", rod.joint = LinkJoint::revolute, rod.axis = Vec3::UnitZ();
  rod.mass = 1.3, rod.com = Vec3(0.8, 0, 0);
  builder.add_link(rod);
  return builder.build(false, Vec3(0, -9.81, 0));
}

std::shared_ptr<OpenLoop> constant_torque(const VectorXd& tau) {
  auto source = std::make_shared<OpenLoop>();
  source->tau.rows = tau.transpose();
  return source;
}

SimulationResult run(const Model& model, const VectorXd& q0, const VectorXd& v0, const TorqueSource& source,
                     Method method, double dt, int steps, bool saturate = false) {
  SimulationOptions options;
  options.method = method, options.dt = dt, options.steps = steps, options.saturate = saturate;
  SimulationResult result;
  simulate(model, q0, v0, source, options, result);
  return result;
}

// |x(T) - reference(T)| for the pendulum released at 1 rad, T = 0.8 s
double final_error(Method method, double dt, const Eigen::Vector2d& reference) {
  const auto model = pendulum();
  const auto zero = constant_torque(VectorXd::Zero(1));
  const SimulationResult r = run(*model, VectorXd::Constant(1, 1.0), VectorXd::Zero(1), *zero, method, dt,
                                 int(std::lround(0.8 / dt)));
  return std::hypot(r.q(r.q.rows() - 1, 0) - reference[0], r.v(r.v.rows() - 1, 0) - reference[1]);
}

Eigen::Vector2d pendulum_reference() {
  const auto model = pendulum();
  const auto zero = constant_torque(VectorXd::Zero(1));
  const SimulationResult r = run(*model, VectorXd::Constant(1, 1.0), VectorXd::Zero(1), *zero, Method::rk4, 1e-3, 800);
  return {r.q(800, 0), r.v(800, 0)};
}

}  // namespace

TEST_CASE("orders of convergence on a pendulum: Euler and semi-implicit Euler 1, RK4 4, dopri5 within its tolerance") {
  const Eigen::Vector2d reference = pendulum_reference();
  // error(dt) / error(dt / 2) -> 2^p
  for (const Method method : {Method::euler, Method::semi_implicit_euler}) {
    const double ratio = final_error(method, 8e-3, reference) / final_error(method, 4e-3, reference);
    CAPTURE(int(method));
    CHECK(ratio > 1.8);
    CHECK(ratio < 2.2);
  }
  const double e1 = final_error(Method::rk4, 0.02, reference), e2 = final_error(Method::rk4, 0.01, reference);
  CHECK(e1 / e2 > 14.5);
  CHECK(e1 / e2 < 17.5);
  CHECK(e2 > 1e-10);  // (far above the reference's own error, ~1e-13)
  // dopri5 over steps of 0.1 s: substeps chosen by the error control, the error near its tolerance
  const auto model = pendulum();
  const auto zero = constant_torque(VectorXd::Zero(1));
  SimulationOptions options;
  options.method = Method::dopri5, options.dt = 0.1, options.steps = 8, options.rtol = 1e-8, options.atol = 1e-10;
  SimulationResult r;
  simulate(*model, VectorXd::Constant(1, 1.0), VectorXd::Zero(1), *zero, options, r);
  const double error = std::hypot(r.q(8, 0) - reference[0], r.v(8, 0) - reference[1]);
  CHECK(error < 1e-7);
  CHECK(r.substeps > 8);
  options.rtol = 1e-4, options.atol = 1e-6;
  simulate(*model, VectorXd::Constant(1, 1.0), VectorXd::Zero(1), *zero, options, r);
  CHECK(std::hypot(r.q(8, 0) - reference[0], r.v(8, 0) - reference[1]) > error);  // looser, less accurate
}

TEST_CASE("RK4 conserves the energy of a conservative tree to O(dt^4); the recorded energy is kinetic + potential") {
  const auto model = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  const auto zero = constant_torque(VectorXd::Zero(4));
  test::Rng rng;
  const VectorXd q0 = rng.configuration(*model), v0 = rng.normal(4);
  double drift[2];
  for (int h = 0; h < 2; ++h) {
    const double dt = h ? 2e-3 : 4e-3;
    const SimulationResult r = run(*model, q0, v0, *zero, Method::rk4, dt, int(std::lround(0.2 / dt)));
    drift[h] = (r.energy.array() - r.energy[0]).abs().maxCoeff() / std::abs(r.energy[0]);
  }
  CHECK(drift[1] < 1e-8);
  CHECK(drift[0] / drift[1] > 10.0);  // (2^4 = 16 asymptotically)
  // Euler, by contrast, drifts at first order
  const SimulationResult euler = run(*model, q0, v0, *zero, Method::euler, 2e-3, 100);
  CHECK((euler.energy.array() - euler.energy[0]).abs().maxCoeff() / std::abs(euler.energy[0]) > 1e3 * drift[1]);
}

TEST_CASE("saturate: clipped to +-effort on actuated joints, 0 on passive ones, a floating base untouched") {
  const test::CraigArm arm;
  const auto model = arm.model();  // effort limits 40 and 20 N m
  VectorXd tau = Eigen::Vector2d(100.0, -100.0);
  saturate(*model, tau);
  CHECK(tau == Eigen::Vector2d(40.0, -20.0));
  tau = Eigen::Vector2d(-3.0, 7.0);
  saturate(*model, tau);
  CHECK(tau == Eigen::Vector2d(-3.0, 7.0));
  CHECK(saturation_slope(*model, Eigen::Vector2d(100.0, 7.0)) == Eigen::Vector2d(0.0, 1.0));
  ModelChanges changes;
  changes.passive_joints = std::vector<std::string>{"link1_to_link2"};
  const auto passive = with_parameters(*model, changes);
  tau = Eigen::Vector2d(5.0, 5.0);
  saturate(*passive, tau);
  CHECK(tau == Eigen::Vector2d(5.0, 0.0));
  const auto floating = model_from_urdf(test::tree_urdf, true, Vec3(0, 0, -9.81));  // j4 has no effort attribute
  tau = VectorXd::Constant(floating->nv, 1e3);
  saturate(*floating, tau);
  CHECK(tau.head<6>() == VectorXd::Constant(6, 1e3));
  CHECK(tau.tail<4>() == Eigen::Vector4d(50.0, 50.0, 100.0, 1e3));
  // in the simulator: the torque recorded is the clipped one
  const auto big = constant_torque(Eigen::Vector2d(1e3, -1e3));
  const SimulationResult r = run(*model, VectorXd::Zero(2), VectorXd::Zero(2), *big, Method::rk4, 1e-3, 5, true);
  for (int k = 0; k <= 5; ++k) CHECK(r.tau.row(k) == Eigen::RowVector2d(40.0, -20.0));
}

TEST_CASE("sensitivities of an RK4 rollout against central differences of x0 and of the torque table") {
  const test::CraigArm arm;
  const auto model = arm.model();
  const int steps = 20;
  auto table = std::make_shared<OpenLoop>();
  test::Rng rng;
  const VectorXd draws = 3.0 * rng.normal(2 * steps);
  table->tau.rows = Eigen::Map<const RowMatrix>(draws.data(), steps, 2);
  const VectorXd q0 = Eigen::Vector2d(0.4, 0.9), v0 = Eigen::Vector2d(-0.3, 0.5);
  SimulationOptions options;
  options.dt = 5e-3, options.steps = steps;
  SimulationResult result;
  const auto final_state = [&](const VectorXd& q, const VectorXd& v, const OpenLoop& source) {
    simulate(*model, q, v, source, options, result);
    VectorXd x(4);
    x << result.q.row(steps).transpose(), result.v.row(steps).transpose();
    return x;
  };
  Sensitivities sens;
  const long rows = recorded_knots(options);
  RowMatrix q(rows, 2), v(rows, 2), a(rows, 2), tau(rows, 2);
  VectorXd energy(rows);
  simulate(*model, q0, v0, *table, options, Trajectory{{q.data(), rows, 2}, {v.data(), rows, 2}, {a.data(), rows, 2},
                                                       {tau.data(), rows, 2}, {energy.data(), rows}}, &sens);
  const double h = 1e-6;
  Eigen::MatrixXd fd_x0(4, 4), fd_tau(4, 2);
  for (int j = 0; j < 4; ++j) {
    VectorXd x0 = VectorXd::Zero(4);
    x0[j] = h;
    fd_x0.col(j) = (final_state(q0 + x0.head(2), v0 + x0.tail(2), *table) -
                    final_state(q0 - x0.head(2), v0 - x0.tail(2), *table)) / (2 * h);
  }
  const int row = 7;  // the torque of step 7
  for (int j = 0; j < 2; ++j) {
    OpenLoop plus = *table, minus = *table;
    plus.tau.rows(row, j) += h, minus.tau.rows(row, j) -= h;
    fd_tau.col(j) = (final_state(q0, v0, plus) - final_state(q0, v0, minus)) / (2 * h);
  }
  CHECK((sens.dx_dx0 - fd_x0).norm() < 1e-7 * std::max(1.0, fd_x0.norm()));
  CHECK((sens.dx_dtau.middleCols(2 * row, 2) - fd_tau).norm() < 1e-7 * std::max(1.0, fd_tau.norm()));
  CHECK(fd_tau.norm() > 1e-6);
}

TEST_CASE("simulate_batch: rollout b equals simulate from row b, on 1 or 2 threads; recorded knots") {
  const test::CraigArm arm;
  const auto model = arm.model();
  const auto source = constant_torque(Eigen::Vector2d(1.0, -0.5));
  SimulationOptions options;
  options.steps = 25, options.record_every = 10;  // knots 0, 10, 20 and the last, 25
  CHECK(recorded_knots(options) == 4);
  CHECK(recorded_step(options, 3) == 25);
  RowMatrix q0(3, 2), v0(3, 2);
  q0 << 0.1, 0.2, -0.5, 1.0, 2.0, -1.0;
  v0 << 0.0, 0.0, 1.0, -1.0, 0.3, 0.3;
  const long B = 3, rows = recorded_knots(options);
  for (const int threads : {1, 2}) {
    std::vector<double> q(B * rows * 2), v(B * rows * 2), a(B * rows * 2), tau(B * rows * 2), energy(B * rows);
    const Trajectories out{q.data(), v.data(), a.data(), tau.data(), energy.data()};
    simulate_batch(*model, B, q0, v0, {source}, options, out, threads);
    for (long b = 0; b < B; ++b) {
      SimulationResult single;
      simulate(*model, q0.row(b).transpose(), v0.row(b).transpose(), *source, options, single);
      const Trajectory mine = out.rollout(*model, rows, b);
      CHECK(mine.q == single.q);
      CHECK(mine.v == single.v);
      CHECK(mine.a == single.a);
      CHECK(mine.energy == single.energy);
    }
  }
}

TEST_CASE("the simulator refuses bad options and a diverging state with a clear error") {
  const test::CraigArm arm;
  const auto model = arm.model();
  const auto zero = constant_torque(VectorXd::Zero(2));
  SimulationResult r;
  SimulationOptions options;
  options.dt = 0.0;
  CHECK_THROWS_WITH_AS(simulate(*model, VectorXd::Zero(2), VectorXd::Zero(2), *zero, options, r),
                       doctest::Contains("dt must be a positive"), InvalidArgument);
  options = SimulationOptions(), options.steps = 0;
  CHECK_THROWS_WITH_AS(simulate(*model, VectorXd::Zero(2), VectorXd::Zero(2), *zero, options, r),
                       doctest::Contains("steps must be >= 1"), InvalidArgument);
  options = SimulationOptions(), options.record_every = 0;
  CHECK_THROWS_AS(simulate(*model, VectorXd::Zero(2), VectorXd::Zero(2), *zero, options, r), InvalidArgument);
  const auto three = constant_torque(VectorXd::Zero(3));
  CHECK_THROWS_WITH_AS(simulate(*model, VectorXd::Zero(2), VectorXd::Zero(2), *three, SimulationOptions(), r),
                       doctest::Contains("torque has 3 columns, expected 2"), InvalidArgument);
  const auto huge = constant_torque(Eigen::Vector2d(1e300, -1e300));
  options = SimulationOptions(), options.dt = 0.1, options.steps = 50;
  CHECK_THROWS_WITH_AS(simulate(*model, VectorXd::Zero(2), VectorXd::Zero(2), *huge, options, r),
                       doctest::Contains("simulation diverged"), InvalidArgument);
}
