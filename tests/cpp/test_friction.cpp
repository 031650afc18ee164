// Joint friction (friction.hpp): b v + c sign(v), its smoothed form c tanh(v / eps), zero when off,
// and the same term inside rnea and aba.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/aba.hpp"
#include "pyoptc/friction.hpp"
#include "pyoptc/rnea.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;
using Eigen::VectorXd;

namespace {

std::shared_ptr<const Model> with_friction(const Model& model, bool on, double eps) {
  ModelChanges changes;
  changes.damping = VectorXd::LinSpaced(model.nv, 0.5, 2.0);  // b [N m s/rad]
  changes.friction = VectorXd::LinSpaced(model.nv, 3.0, 1.0);  // c [N m]
  changes.joint_friction = on;
  changes.coulomb_smoothing = eps;
  return with_parameters(model, changes);
}

}  // namespace

TEST_CASE("friction_torque: b v + c sign(v) (sign(0) = 0), c tanh(v / eps) when smoothed, 0 when off") {
  const auto base = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  const auto exact = with_friction(*base, true, 0.0), smooth = with_friction(*base, true, 0.05),
             off = with_friction(*base, false, 0.0);
  for (int k = 0; k < base->nv; ++k) {
    const double b = exact->damping[k], c = exact->friction[k];
    for (const double v : {-2.0, -1e-9, 0.0, 1e-9, 0.3, 5.0}) {
      CAPTURE(v);
      const double sign = v > 0 ? 1.0 : v < 0 ? -1.0 : 0.0;
      CHECK(friction_torque(*exact, k, v) == doctest::Approx(b * v + c * sign).epsilon(1e-15));
      CHECK(friction_torque(*smooth, k, v) == doctest::Approx(b * v + c * std::tanh(v / 0.05)).epsilon(1e-15));
      CHECK(friction_torque(*off, k, v) == 0.0);
    }
    CHECK(friction_torque(*exact, k, 0.0) == 0.0);
    // the smooth law tends to the exact one away from v = 0, and is odd
    CHECK(friction_torque(*smooth, k, 1.0) == doctest::Approx(friction_torque(*exact, k, 1.0)).epsilon(1e-15));
    CHECK(friction_torque(*smooth, k, -0.01) == -friction_torque(*smooth, k, 0.01));
  }
}

TEST_CASE("rnea adds b v + c sign(v) per dof; aba inverts it; a floating base's coordinates have none") {
  for (const bool floating : {false, true})
    for (const double eps : {0.0, 0.1}) {
      CAPTURE(floating);
      CAPTURE(eps);
      const auto base = model_from_urdf(test::tree_urdf, floating, Vec3(0, 0, -9.81));
      const auto on = with_friction(*base, true, eps), off = with_friction(*base, false, eps);
      const int nv = base->nv;
      if (floating) CHECK((on->damping.head<6>().norm() + on->friction.head<6>().norm()) == 0.0);
      Data data(*base);
      test::Rng rng;
      for (int s = 0; s < 5; ++s) {
        const VectorXd q = rng.configuration(*base), v = rng.normal(nv), a = rng.normal(nv);
        VectorXd tau_on(nv), tau_off(nv), f(nv), a2(nv);
        rnea(*on, data, q, v, a, tau_on);
        rnea(*off, data, q, v, a, tau_off);
        for (int k = 0; k < nv; ++k) f[k] = friction_torque(*on, k, v[k]);
        CHECK(test::relative_error(tau_on - tau_off, f) < 1e-12);
        CHECK(f.norm() > 0.5);
        aba(*on, data, q, v, tau_on, a2);
        CHECK(test::relative_error(a2, a) < 1e-11);
      }
    }
}
