// The Coulomb cone problem of one step on a point mass: closed forms of sticking, sliding and separating.
#include <cmath>

#include <doctest/doctest.h>

#include "pyoptc/cone_solver.hpp"

using namespace pyoptc;

TEST_CASE("cone solver on a point mass: sticking, sliding at mu g, separating (closed forms)") {
  // one contact of a point mass m: G = 1/m, u = u_free + lambda / m, normal +z, target 0
  const double m = 2.0, g = 9.81, dt = 1e-3, mu = 0.5;
  const Eigen::MatrixXd G = Eigen::Matrix3d::Identity() / m;
  ConeSolver solver;
  std::vector<ConeContact> contact{{Vec3::UnitZ(), mu, 0.0}};
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(3), u(3);
  SUBCASE("at rest with a push below mu m g sticks: lambda_t = -push dt, lambda_n = m g dt") {
    const double push = 0.3 * mu * m * g;
    const Eigen::Vector3d u_free(push * dt / m, 0, -g * dt);
    const auto result = solver.solve(G, u_free, contact, lambda, u);
    CHECK(result.converged);
    CHECK(std::abs(lambda[0] + push * dt) < 1e-12);
    CHECK(std::abs(lambda[2] - m * g * dt) < 1e-12);
    CHECK(u.norm() < 1e-10);
  }
  SUBCASE("sliding at 1 m/s along (3, 4)/5: friction mu m g dt against the slip") {
    const Vec3 dir(0.6, 0.8, 0.0);
    const Eigen::Vector3d u_free = 1.0 * dir - Vec3(0, 0, g * dt);
    const auto result = solver.solve(G, u_free, contact, lambda, u);
    CHECK(result.converged);
    CHECK((lambda - (m * g * dt * Vec3::UnitZ() - mu * m * g * dt * dir)).norm() < 1e-12);
    CHECK((u - (1.0 - mu * g * dt) * dir).norm() < 1e-10);
  }
  SUBCASE("moving away leaves it alone") {
    const Eigen::Vector3d u_free(0.2, 0, 0.5);
    solver.solve(G, u_free, contact, lambda, u);
    CHECK(lambda.isZero(0.0));
    CHECK(u == u_free);
  }
}
