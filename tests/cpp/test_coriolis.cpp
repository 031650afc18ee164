// The Coriolis matrix and the configuration-space coefficients (coriolis.hpp): Craig's arm in closed
// form, C v = h - g, dM/dt - 2 C skew-symmetric (dM/dt by central differences of crba along v), the
// Christoffel symbols of M by differences, and B[vv] + Cc[v^2] = C v.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/coriolis.hpp"
#include "pyoptc/crba.hpp"
#include "pyoptc/integrate.hpp"
#include "pyoptc/rnea.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

MatrixXd coriolis(const Model& model, const VectorXd& q, const VectorXd& v) {
  Data data(model);
  CoriolisData cd(model);
  MatrixXd C(model.nv, model.nv);
  coriolis_matrix(model, data, cd, q, v, C);
  return C;
}

MatrixXd mass_matrix(const Model& model, const VectorXd& q) {
  Data data(model);
  MatrixXd M(model.nv, model.nv);
  crba(model, data, q, M);
  return M;
}

// q (+) d
VectorXd moved(const Model& model, const VectorXd& q, const VectorXd& d) {
  VectorXd out(model.nq);
  integrate_configuration(model, q, d, out);
  return out;
}

}  // namespace

TEST_CASE("coriolis_matrix: Craig's two-link arm, C from the Christoffel symbols of M in closed form") {
  const test::CraigArm arm;
  const auto model = arm.model();
  test::Rng rng;
  for (int s = 0; s < 10; ++s) {
    const VectorXd q = rng.normal(2), v = rng.normal(2);
    CHECK(test::relative_error(coriolis(*model, q, v), arm.C(q, v)) < 1e-13);
  }
}

TEST_CASE("coriolis_matrix: C v = h - g and dM/dt - 2 C skew-symmetric, fixed and floating base") {
  for (const bool floating : {false, true}) {
    CAPTURE(floating);
    const auto model = model_from_urdf(test::tree_urdf, floating, Vec3(0.3, 0.1, -9.81));
    const int nv = model->nv;
    Data data(*model);
    test::Rng rng;
    for (int s = 0; s < 5; ++s) {
      const VectorXd q = rng.configuration(*model), v = rng.normal(nv);
      const MatrixXd C = coriolis(*model, q, v);
      VectorXd h(nv), g(nv);
      nonlinear_effects(*model, data, q, v, h);
      gravity(*model, data, q, g);
      CHECK(test::relative_error(C * v, h - g) < 1e-12);
      // dM/dt along the motion q(t) = q (+) t v (a floating base's v is its body twist)
      const double dt = 1e-6;
      const MatrixXd Mdot = (mass_matrix(*model, moved(*model, q, dt * v)) -
                             mass_matrix(*model, moved(*model, q, -dt * v))) / (2 * dt);
      const MatrixXd N = Mdot - 2 * C;
      CHECK((N + N.transpose()).norm() < 1e-7 * std::max(1.0, Mdot.norm()));
      CHECK(N.norm() > 1e-3);  // (not trivially zero: the identity has something to hold)
    }
  }
}

TEST_CASE("coriolis_matrix: C_ij = sum_k Gamma_ijk v_k with the Christoffel symbols of M by central differences") {
  const auto model = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  const int n = model->nv;
  test::Rng rng;
  const VectorXd q = rng.configuration(*model), v = rng.normal(n);
  std::vector<MatrixXd> dM(n);  // dM / dq_k
  const double h = 1e-6;
  for (int k = 0; k < n; ++k) {
    const VectorXd step = h * VectorXd::Unit(n, k);
    dM[k] = (mass_matrix(*model, q + step) - mass_matrix(*model, q - step)) / (2 * h);
  }
  MatrixXd expected = MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) expected(i, j) += 0.5 * (dM[k](i, j) + dM[j](i, k) - dM[i](j, k)) * v[k];
  CHECK((coriolis(*model, q, v) - expected).norm() < 1e-7);
  // and Christoffel-consistent: C(q, x) y = C(q, y) x (fixed base)
  const VectorXd x = rng.normal(n), y = rng.normal(n);
  CHECK(test::relative_error(coriolis(*model, q, x) * y, coriolis(*model, q, y) * x) < 1e-12);
}

TEST_CASE("coriolis_coefficients: B[v v] + Cc[v^2] = C(q, v) v, the pairs in row-major upper-triangle order") {
  for (const bool floating : {false, true}) {
    CAPTURE(floating);
    const auto model = model_from_urdf(test::tree_urdf, floating, Vec3(0, 0, -9.81));
    const int n = model->nv, pairs = n * (n - 1) / 2;
    Data data(*model);
    CoriolisData cd(*model);
    test::Rng rng;
    const VectorXd q = rng.configuration(*model);
    MatrixXd B(n, pairs), Cc(n, n);
    coriolis_coefficients(*model, data, cd, q, B, Cc);
    for (int s = 0; s < 3; ++s) {
      const VectorXd v = rng.normal(n);
      VectorXd products(pairs);
      for (int j = 0, col = 0; j < n; ++j)
        for (int k = j + 1; k < n; ++k, ++col) {
          CHECK(velocity_pair_index(n, j, k) == col);
          products[col] = v[j] * v[k];
        }
      CHECK(test::relative_error(B * products + Cc * v.cwiseProduct(v), coriolis(*model, q, v) * v) < 1e-12);
    }
  }
}
