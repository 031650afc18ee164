// G lambda = -b for a symmetric positive semi-definite G: direct when regular, the minimum-norm solution
// by the proximal algorithm when redundant, refused when b is outside the range of G.
#include <Eigen/LU>
#include <Eigen/QR>
#include <doctest/doctest.h>

#include "pyoptc/proximal.hpp"

using namespace pyoptc;

TEST_CASE("the proximal algorithm: regular, redundant and inconsistent systems") {
  Eigen::MatrixXd A(6, 4);  // G = A A^T: 6 x 6 of rank 4
  A << 1, 2, 0, 1, 0, 1, 3, 0, 2, 0, 1, 1, 1, 1, 0, 2, 0, 3, 1, 0, 1, 0, 2, 1;
  const Eigen::MatrixXd G = A * A.transpose();
  ProximalSolver solver;
  Eigen::VectorXd lambda;
  SUBCASE("a regular G is solved directly") {
    const Eigen::MatrixXd R = G + Eigen::MatrixXd::Identity(6, 6);
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(6, -1.0, 2.0);
    CHECK(solver.solve(R, b, lambda));
    CHECK(solver.iterations == 0);
    CHECK((R * lambda + b).norm() < 1e-13);
  }
  SUBCASE("b in the range of a singular G: the minimum-norm solution") {
    const Eigen::VectorXd b = A * Eigen::Vector4d(0.3, -1.0, 0.5, 2.0);
    CHECK(solver.solve(G, b, lambda));
    CHECK(solver.iterations > 0);
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(G);
    cod.setThreshold(1e-10);
    const Eigen::VectorXd reference = -cod.solve(b);  // the pseudo-inverse solution
    CHECK((lambda - reference).norm() < 1e-10 * reference.norm());
  }
  SUBCASE("b outside the range: no solution") {
    Eigen::VectorXd b = A * Eigen::Vector4d(0.3, -1.0, 0.5, 2.0);
    b += Eigen::VectorXd(A.transpose().fullPivLu().kernel().col(0));  // (G z = 0: A^T z = 0)
    CHECK_FALSE(solver.solve(G, b, lambda));
    CHECK(solver.residual > 1e-3);
  }
}
