// Identities of the analytical derivatives (derivatives.hpp); tests/test_derivatives.py compares
// them with Pinocchio and finite differences.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/aba.hpp"
#include "pyoptc/crba.hpp"
#include "pyoptc/derivatives.hpp"
#include "pyoptc/rnea.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;

TEST_CASE("aba_derivatives: da_dtau = M^-1, M da_dx = -dtau_dx; dtau_dv by central differences") {
  for (const bool floating : {false, true}) {
    CAPTURE(floating);
    const auto model = model_from_urdf(test::tree_urdf, floating, Vec3(0, 0, -9.81));
    const int nv = model->nv;
    Data data(*model);
    test::Rng rng;
    for (int s = 0; s < 5; ++s) {
      const Eigen::VectorXd q = rng.configuration(*model), v = rng.normal(nv), tau = rng.normal(nv);
      Eigen::VectorXd a(nv);
      aba(*model, data, q, v, tau, a);
      Eigen::MatrixXd M(nv, nv), dq(nv, nv), dv(nv, nv), da_dq(nv, nv), da_dv(nv, nv), Minv(nv, nv);
      crba(*model, data, q, M);
      rnea_derivatives(*model, data, q, v, a, dq, dv);
      aba_derivatives(*model, data, q, v, tau, da_dq, da_dv, Minv);
      const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(nv, nv);
      CHECK((Minv * M - I).norm() < 1e-10);
      CHECK((M * da_dq + dq).norm() < 1e-10 * std::max(1.0, dq.norm()));
      CHECK((M * da_dv + dv).norm() < 1e-10 * std::max(1.0, dv.norm()));
      const double h = 1e-6;
      Eigen::MatrixXd fd(nv, nv);
      Eigen::VectorXd tp(nv), tm(nv);
      for (int j = 0; j < nv; ++j) {
        rnea(*model, data, q, v + h * Eigen::VectorXd::Unit(nv, j), a, tp);
        rnea(*model, data, q, v - h * Eigen::VectorXd::Unit(nv, j), a, tm);
        fd.col(j) = (tp - tm) / (2 * h);
      }
      CHECK((dv - fd).norm() < 1e-6 * std::max(1.0, fd.norm()));
    }
  }
}
