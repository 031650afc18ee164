// Inverse dynamics (rnea.hpp): Craig's closed form, gravity and nonlinear effects as special cases,
// and external forces as tau - J^T f.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/kinematics.hpp"
#include "pyoptc/rnea.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;
using Eigen::VectorXd;

TEST_CASE("rnea: Craig's two-link planar arm, eq. 6.58 (tau = M a + V + G in closed form)") {
  const test::CraigArm arm;
  const auto model = arm.model();
  Data data(*model);
  test::Rng rng;
  for (int s = 0; s < 20; ++s) {
    const VectorXd q = rng.normal(2), v = rng.normal(2), a = rng.normal(2);
    VectorXd tau(2), g(2), h(2);
    rnea(*model, data, q, v, a, tau);
    CHECK(test::relative_error(tau, arm.M(q) * a + arm.V(q, v) + arm.G(q)) < 1e-12);
    gravity(*model, data, q, g);
    CHECK(test::relative_error(g, arm.G(q)) < 1e-12);
    nonlinear_effects(*model, data, q, v, h);
    CHECK(test::relative_error(h, arm.V(q, v) + arm.G(q)) < 1e-12);
  }
}

TEST_CASE("rnea is linear in a: tau(a) = tau(0) + sum_j a_j (tau(e_j) - tau(0)); gravity = rnea(q, 0, 0)") {
  for (const bool floating : {false, true}) {
    CAPTURE(floating);
    const auto model = model_from_urdf(test::tree_urdf, floating, Vec3(0.2, -0.1, -9.81));
    const int nv = model->nv;
    Data data(*model);
    test::Rng rng;
    const VectorXd q = rng.configuration(*model), v = rng.normal(nv), a = rng.normal(nv), zero = VectorXd::Zero(nv);
    VectorXd tau(nv), h(nv), column(nv), sum(nv), g(nv), g_rnea(nv);
    rnea(*model, data, q, v, a, tau);
    rnea(*model, data, q, v, zero, h);
    sum = h;
    for (int j = 0; j < nv; ++j) {
      rnea(*model, data, q, v, VectorXd::Unit(nv, j), column);
      sum += a[j] * (column - h);
    }
    CHECK(test::relative_error(tau, sum) < 1e-12);
    gravity(*model, data, q, g);
    rnea(*model, data, q, zero, zero, g_rnea);
    CHECK((g - g_rnea).norm() == 0.0);
  }
}

TEST_CASE("rnea with an external wrench on a frame: tau(f) = tau(0) - J^T f (J the frame's local Jacobian)") {
  for (const bool floating : {false, true}) {
    CAPTURE(floating);
    const auto model = model_from_urdf(test::tree_urdf, floating, Vec3(0, 0, -9.81));
    const int nv = model->nv, tool = model->frame_id("tool");
    Data data(*model);
    test::Rng rng;
    for (int s = 0; s < 5; ++s) {
      const VectorXd q = rng.configuration(*model), v = rng.normal(nv), a = rng.normal(nv);
      const VectorXd wrench = rng.normal(6);  // [force; moment] at the tool origin, tool axes
      std::vector<Force> fext(model->n_bodies());
      add_frame_force(*model, tool, Force::from_vector(wrench), fext.data());
      VectorXd tau(nv), tau_f(nv);
      rnea(*model, data, q, v, a, tau);
      rnea(*model, data, q, v, a, tau_f, fext.data());
      forward_kinematics(*model, data, q);
      Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, nv);
      frame_jacobian(*model, data, tool, Reference::local, J);  // [linear; angular], the wrench's order
      CHECK(test::relative_error(tau_f, tau - J.transpose() * wrench) < 1e-12);
    }
  }
  // a wrench on a link fixed to the world moves nothing
  const auto model = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  std::vector<Force> fext(model->n_bodies());
  add_frame_force(*model, model->frame_id("base"), Force(Vec3(1, 2, 3), Vec3(4, 5, 6)), fext.data());
  for (const Force& f : fext) CHECK((f.n.norm() + f.f.norm()) == 0.0);
}
