// Operational-space dynamics (operational_space.hpp) on Craig's two-link arm, whose M, V, G, J and
// Jdot v are known in closed form: Lambda = (J M^-1 J^T)^-1 = J^-T M J^-1 (Craig sec. 6.9),
// Vx = J^-T (V - M J^-1 Jdot v), Gx = J^-T G; the singular configuration refused by name, the damped
// form (J M^-1 J^T + lambda^2 1)^-1 there; and F = Mx xdd + Vx + Gx against rnea on the tree.
#include <Eigen/Eigenvalues>
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/operational_space.hpp"
#include "pyoptc/rnea.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;
using Eigen::Matrix2d;
using Eigen::VectorXd;

namespace {

OperationalSpace task(const Model& model, const VectorXd& q, const VectorXd& v, const char* frame,
                      std::vector<int> rows, double damping = 0.0, Reference reference = Reference::world_aligned) {
  Data data(model);
  CoriolisData cd(model);
  OperationalSpace out;
  operational_space(model, data, cd, q, v, model.frame_id(frame), reference, rows, damping, out);
  return out;
}

}  // namespace

TEST_CASE("operational_space: Craig's two-link arm, the tip's x and y in closed form") {
  const test::CraigArm arm;
  const auto model = arm.model();
  test::Rng rng;
  for (int s = 0; s < 10; ++s) {
    VectorXd q = rng.normal(2);
    q[1] = (s % 2 ? 1.0 : -1.0) * (0.4 + 2.0 * std::abs(std::sin(q[1])));  // away from the straight arm
    const VectorXd v = rng.normal(2);
    const OperationalSpace os = task(*model, q, v, "tool", {0, 1});
    const Matrix2d J = arm.J(q), M = arm.M(q), JinvT = J.inverse().transpose();
    CHECK(test::relative_error(os.J, J) < 1e-14);
    CHECK(test::relative_error(os.Jdot_v, arm.Jdot_v(q, v)) < 1e-13);
    const Matrix2d Lambda = JinvT * M * J.inverse();
    CHECK(test::relative_error(os.Mx, Lambda) < 1e-11);
    CHECK(test::relative_error(os.Mx, (J * M.inverse() * J.transpose()).inverse()) < 1e-11);
    CHECK(test::relative_error(os.Vx, JinvT * (arm.V(q, v) - M * J.inverse() * arm.Jdot_v(q, v))) < 1e-11);
    CHECK(test::relative_error(os.Gx, JinvT * arm.G(q)) < 1e-11);
    // the point mass m2 at the tip, and m1 seen through the elbow: Lambda >= m2 1
    CHECK(Eigen::SelfAdjointEigenSolver<Matrix2d>(os.Mx - arm.m2 * Matrix2d::Identity()).eigenvalues().minCoeff() > -1e-12);
  }
}

TEST_CASE("operational_space refuses the straight arm and more task rows than joints, naming the frame") {
  const test::CraigArm arm;
  const auto model = arm.model();
  const VectorXd q = Eigen::Vector2d(0.3, 0.0), v = Eigen::Vector2d(0.2, -0.1);
  CHECK_THROWS_WITH_AS(task(*model, q, v, "tool", {0, 1}), doctest::Contains("frame 'tool' is at a singular configuration"),
                       InvalidArgument);
  CHECK_THROWS_WITH_AS(task(*model, Eigen::Vector2d(0.3, 1.0), v, "tool", {0, 1, 2, 3, 4, 5}),
                       doctest::Contains("more task rows than joints"), InvalidArgument);
  // damped there: Lambda = (J M^-1 J^T + lambda^2 1)^-1, bounded
  const double lambda = 0.05;
  const OperationalSpace os = task(*model, q, v, "tool", {0, 1}, lambda);
  const Matrix2d J = arm.J(q), M = arm.M(q);
  const Matrix2d expected = (J * M.inverse() * J.transpose() + lambda * lambda * Matrix2d::Identity()).inverse();
  CHECK(test::relative_error(os.Mx, expected) < 1e-11);
  CHECK(os.condition > 1e12);
  CHECK_THROWS_WITH_AS(task(*model, q, v, "tool", {0, 1}, -1.0), doctest::Contains("damping"), InvalidArgument);
  CHECK_THROWS_WITH_AS(task(*model, q, v, "tool", {0, 1}, 0.0, Reference::world), doctest::Contains("reference"),
                       InvalidArgument);
}

TEST_CASE("operational_space on a 3-dof chain: tau = J^T (Mx xdd + Vx + Gx) is rnea(q, v, a) for every a") {
  // The test tree without its branch: j1, j2 (a general axis), j3 (prismatic) move the tool, whose
  // position is a square task. Then F = J^-T (M a + h) = Mx xdd + Vx + Gx with xdd = J a + Jdot v.
  std::string chain = test::tree_urdf;
  chain = chain.substr(0, chain.find("  <joint name=\"j4\"")) + "</robot>";
  const auto model = model_from_urdf(chain, false, Vec3(0.2, 0, -9.81));
  REQUIRE(model->nv == 3);
  test::Rng rng;
  Data data(*model);
  for (const Reference reference : {Reference::world_aligned, Reference::local})
    for (int s = 0; s < 3; ++s) {
      const VectorXd q = rng.configuration(*model), v = rng.normal(3), a = rng.normal(3);
      const OperationalSpace os = task(*model, q, v, "tool", {0, 1, 2}, 0.0, reference);
      VectorXd tau(3);
      rnea(*model, data, q, v, a, tau);
      const VectorXd xdd = os.J * a + os.Jdot_v;
      const VectorXd F = os.Mx * xdd + os.Vx + os.Gx;
      CHECK(test::relative_error(os.J.transpose() * F, tau) < 1e-12 * std::max(1.0, os.condition));
    }
}
