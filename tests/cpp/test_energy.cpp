// Kinetic and potential energy (energy.hpp): Craig's arm in closed form, T = 1/2 v^T M v, and the
// power balance dE/dt = v . (tau - friction) along the motion a = aba(q, v, tau), by central
// differences.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/aba.hpp"
#include "pyoptc/crba.hpp"
#include "pyoptc/energy.hpp"
#include "pyoptc/friction.hpp"
#include "pyoptc/integrate.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;
using Eigen::VectorXd;

TEST_CASE("energy: Craig's two-link arm, U = g sum m y and T = 1/2 v^T M v in closed form") {
  const test::CraigArm arm;
  const auto model = arm.model();
  Data data(*model);
  test::Rng rng;
  for (int s = 0; s < 10; ++s) {
    const VectorXd q = rng.normal(2), v = rng.normal(2);
    const double T = 0.5 * v.dot(arm.M(q) * v), U = arm.potential(q);
    CHECK(kinetic_energy(*model, data, q, v) == doctest::Approx(T).epsilon(1e-13));
    CHECK(potential_energy(*model, data, q) == doctest::Approx(U).epsilon(1e-13));
    CHECK(mechanical_energy(*model, data, q, v) == doctest::Approx(T + U).epsilon(1e-13));
  }
}

TEST_CASE("kinetic_energy = 1/2 v^T M v with the armature; mechanical_energy_at_placements after aba") {
  for (const bool floating : {false, true}) {
    CAPTURE(floating);
    const auto loaded = model_from_urdf(test::tree_urdf, floating, Vec3(0, 0, -9.81));
    ModelChanges changes;
    changes.armature = VectorXd::LinSpaced(loaded->nv, 0.01, 0.2);
    const auto model = with_parameters(*loaded, changes);
    const int nv = model->nv;
    Data data(*model);
    test::Rng rng;
    const VectorXd q = rng.configuration(*model), v = rng.normal(nv);
    Eigen::MatrixXd M(nv, nv);
    crba(*model, data, q, M);
    CHECK(kinetic_energy(*model, data, q, v) == doctest::Approx(0.5 * v.dot(M * v)).epsilon(1e-13));
    const double E = mechanical_energy(*model, data, q, v);
    VectorXd a(nv);
    aba(*model, data, q, v, rng.normal(nv), a);  // (leaves the placements at q)
    CHECK(mechanical_energy_at_placements(*model, data, v) == E);
  }
}

TEST_CASE("dE/dt = v . tau without friction, v . (tau - b v - c sign v) with it (central differences along the motion)") {
  for (const bool floating : {false, true})
    for (const bool friction : {false, true}) {
      CAPTURE(floating);
      CAPTURE(friction);
      const auto loaded = model_from_urdf(test::tree_urdf, floating, Vec3(0.5, -0.2, -9.81));
      ModelChanges changes;
      changes.armature = VectorXd::Constant(loaded->nv, 0.03);
      changes.damping = VectorXd::Constant(loaded->nv, 0.7);
      changes.friction = VectorXd::Constant(loaded->nv, 0.4);
      changes.joint_friction = friction;
      const auto model = with_parameters(*loaded, changes);
      const int nq = model->nq, nv = model->nv;
      Data data(*model);
      test::Rng rng;
      for (int s = 0; s < 3; ++s) {
        const VectorXd q = rng.configuration(*model), v = rng.normal(nv), tau = rng.normal(nv);
        VectorXd a(nv), f(nv);
        aba(*model, data, q, v, tau, a);
        for (int k = 0; k < nv; ++k) f[k] = friction_torque(*model, k, v[k]);
        // E(q (+) t v, v + t a) has the motion's first derivative at t = 0
        const double h = 1e-5;
        VectorXd qp(nq), qm(nq);
        integrate_configuration(*model, q, h * v, qp);
        integrate_configuration(*model, q, -h * v, qm);
        const double dE =
            (mechanical_energy(*model, data, qp, v + h * a) - mechanical_energy(*model, data, qm, v - h * a)) / (2 * h);
        const double power = v.dot(tau - f);
        CHECK(dE == doctest::Approx(power).epsilon(1e-7).scale(1.0));
        if (friction) CHECK(std::abs(v.dot(f)) > 0.1);  // (friction dissipates something here)
      }
    }
}
