// Identities of the analytical derivatives (derivatives.hpp); tests/test_derivatives.py compares
// them with Pinocchio and finite differences.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/aba.hpp"
#include "pyoptc/crba.hpp"
#include "pyoptc/derivatives.hpp"
#include "pyoptc/integrate.hpp"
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

TEST_CASE("rnea_derivatives: dtau_dq by central differences in the tangent space (q (+) h e_j), friction and fext on") {
  for (const bool floating : {false, true}) {
    CAPTURE(floating);
    const auto loaded = model_from_urdf(test::tree_urdf, floating, Vec3(0.1, 0, -9.81));
    ModelChanges changes;
    changes.damping = Eigen::VectorXd::Constant(loaded->nv, 0.4);
    changes.friction = Eigen::VectorXd::Constant(loaded->nv, 0.3);
    changes.joint_friction = true;
    changes.coulomb_smoothing = 0.5;
    const auto model = with_parameters(*loaded, changes);
    const int nq = model->nq, nv = model->nv;
    Data data(*model);
    test::Rng rng;
    std::vector<Force> fext(model->n_bodies());
    add_frame_force(*model, model->frame_id("tool"), Force(Vec3(0.5, 1, -2), Vec3(3, -1, 2)), fext.data());
    for (int s = 0; s < 3; ++s) {
      const Eigen::VectorXd q = rng.configuration(*model), v = rng.normal(nv), a = rng.normal(nv);
      Eigen::MatrixXd dq(nv, nv), dv(nv, nv), fd_q(nv, nv), fd_v(nv, nv);
      rnea_derivatives(*model, data, q, v, a, dq, dv, fext.data());
      const double h = 1e-6;
      Eigen::VectorXd tp(nv), tm(nv), moved(nq);
      for (int j = 0; j < nv; ++j) {
        integrate_configuration(*model, q, h * Eigen::VectorXd::Unit(nv, j), moved);
        rnea(*model, data, moved, v, a, tp, fext.data());
        integrate_configuration(*model, q, -h * Eigen::VectorXd::Unit(nv, j), moved);
        rnea(*model, data, moved, v, a, tm, fext.data());
        fd_q.col(j) = (tp - tm) / (2 * h);
        rnea(*model, data, q, v + h * Eigen::VectorXd::Unit(nv, j), a, tp, fext.data());
        rnea(*model, data, q, v - h * Eigen::VectorXd::Unit(nv, j), a, tm, fext.data());
        fd_v.col(j) = (tp - tm) / (2 * h);
      }
      CHECK((dq - fd_q).norm() < 1e-6 * std::max(1.0, fd_q.norm()));
      CHECK((dv - fd_v).norm() < 1e-6 * std::max(1.0, fd_v.norm()));
    }
  }
}
