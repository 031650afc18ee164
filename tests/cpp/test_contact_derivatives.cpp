// The derivatives of the constrained dynamics against central differences of constrained_dynamics, in the debug
// build (its size checks); Pinocchio, CasADi's AD and more robots are the oracles of the Python tests
// (tests/dynamics/test_contact_derivatives.py).
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/contact_derivatives.hpp"
#include "pyoptc/integrate.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;

TEST_CASE("constrained dynamics derivatives: central differences of the dynamics, point and surface") {
  const auto model = model_from_urdf(test::tree_urdf, true, Vec3(0.2, -0.1, -9.81));
  Data data(*model);
  ContactData cd(*model);
  test::Rng rng;
  const int n = model->nv;
  for (const ContactKind kind : {ContactKind::point, ContactKind::surface}) {
    CAPTURE(int(kind));
    HeldFrames held;
    held.kind = kind;
    held.frames = {model->frame_id("tool")};
    if (kind == ContactKind::point) held.frames.push_back(model->frame_id("branch"));
    const int m = held.rows();
    const Eigen::VectorXd q = rng.configuration(*model), v = rng.normal(n), tau = rng.normal(n);
    Eigen::VectorXd a(n), lambda(m);
    std::vector<Eigen::MatrixXd> d = {Eigen::MatrixXd(n, n), Eigen::MatrixXd(n, n), Eigen::MatrixXd(n, n),
                                      Eigen::MatrixXd(m, n), Eigen::MatrixXd(m, n), Eigen::MatrixXd(m, n)};
    constrained_dynamics_derivatives(*model, data, cd, q, v, tau, held, a, lambda, d[0], d[1], d[2], d[3], d[4], d[5]);
    // column k of each derivative: (f(x + h e_k) - f(x - h e_k)) / 2h for x = q (along integrate), v, tau
    const double h = 1e-6;
    Eigen::VectorXd qp(model->nq), qm(model->nq), ap(n), am(n), lp(m), lm(m);
    for (int x = 0; x < 3; ++x)
      for (int k = 0; k < n; ++k) {
        const Eigen::VectorXd e = h * Eigen::VectorXd::Unit(n, k);
        integrate_configuration(*model, q, x == 0 ? e : Eigen::VectorXd::Zero(n), qp);
        integrate_configuration(*model, q, x == 0 ? Eigen::VectorXd(-e) : Eigen::VectorXd::Zero(n), qm);
        constrained_dynamics(*model, data, cd, qp, x == 1 ? Eigen::VectorXd(v + e) : v,
                             x == 2 ? Eigen::VectorXd(tau + e) : tau, held, ap, lp);
        constrained_dynamics(*model, data, cd, qm, x == 1 ? Eigen::VectorXd(v - e) : v,
                             x == 2 ? Eigen::VectorXd(tau - e) : tau, held, am, lm);
        CAPTURE(x);
        CAPTURE(k);
        CHECK(((ap - am) / (2 * h) - d[size_t(x)].col(k)).norm() < 1e-6 * std::max(1.0, d[size_t(x)].norm()));
        CHECK(((lp - lm) / (2 * h) - d[size_t(3 + x)].col(k)).norm() < 1e-6 * std::max(1.0, d[size_t(3 + x)].norm()));
      }
  }
}
