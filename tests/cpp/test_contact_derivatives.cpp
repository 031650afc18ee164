// The derivatives of the constrained and impulse dynamics against central differences of the dynamics, in the debug
// build (its size checks); Pinocchio, CasADi's AD and more robots are the oracles of the Python tests
// (tests/dynamics/test_contact_derivatives.py, test_impulse_derivatives.py).
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/contact_derivatives.hpp"
#include "pyoptc/integrate.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;

namespace {

// The held sets of these tests on the test tree: the points of "tool" and "branch", or the surface of "tool".
HeldFrames held_set(const Model& model, ContactKind kind) {
  HeldFrames held;
  held.kind = kind;
  held.frames = {model.frame_id("tool")};
  if (kind == ContactKind::point) held.frames.push_back(model.frame_id("branch"));
  return held;
}

// Column k of the derivative D against the central difference (plus - minus) / 2h.
void check_column(const Eigen::VectorXd& plus, const Eigen::VectorXd& minus, double h, const Eigen::MatrixXd& D,
                  int k) {
  CHECK(((plus - minus) / (2 * h) - D.col(k)).norm() < 1e-6 * std::max(1.0, D.norm()));
}

}  // namespace

TEST_CASE_FIXTURE(test::ContactTree, "constrained dynamics derivatives: central differences of the dynamics, point and surface") {
  for (const ContactKind kind : {ContactKind::point, ContactKind::surface}) {
    CAPTURE(int(kind));
    const HeldFrames held = held_set(*model, kind);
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
        check_column(ap, am, h, d[size_t(x)], k);
        check_column(lp, lm, h, d[size_t(3 + x)], k);
      }
  }
}

TEST_CASE_FIXTURE(test::ContactTree, "impulse dynamics derivatives: central differences of the impulse dynamics, point and surface") {
  for (const ContactKind kind : {ContactKind::point, ContactKind::surface}) {
    CAPTURE(int(kind));
    const HeldFrames held = held_set(*model, kind);
    const int m = held.rows();
    const double e = kind == ContactKind::point ? 0.0 : 0.6;  // (restitution)
    const Eigen::VectorXd q = rng.configuration(*model), v = rng.normal(n);
    Eigen::VectorXd v_plus(n), impulses(m);
    std::vector<Eigen::MatrixXd> d = {Eigen::MatrixXd(n, n), Eigen::MatrixXd(n, n), Eigen::MatrixXd(m, n),
                                      Eigen::MatrixXd(m, n)};
    impulse_dynamics_derivatives(*model, data, cd, q, v, held, e, v_plus, impulses, d[0], d[1], d[2], d[3]);
    // column k: (f(x + h e_k) - f(x - h e_k)) / 2h for x = q (along integrate), v_minus
    const double h = 1e-6;
    Eigen::VectorXd qp(model->nq), qm(model->nq), vp(n), vm(n), lp(m), lm(m);
    for (int x = 0; x < 2; ++x)
      for (int k = 0; k < n; ++k) {
        const Eigen::VectorXd step = h * Eigen::VectorXd::Unit(n, k);
        integrate_configuration(*model, q, x == 0 ? step : Eigen::VectorXd::Zero(n), qp);
        integrate_configuration(*model, q, x == 0 ? Eigen::VectorXd(-step) : Eigen::VectorXd::Zero(n), qm);
        impulse_dynamics(*model, data, cd, qp, x == 1 ? Eigen::VectorXd(v + step) : v, held, e, vp, lp);
        impulse_dynamics(*model, data, cd, qm, x == 1 ? Eigen::VectorXd(v - step) : v, held, e, vm, lm);
        CAPTURE(x);
        CAPTURE(k);
        check_column(vp, vm, h, d[size_t(x)], k);
        check_column(lp, lm, h, d[size_t(2 + x)], k);
      }
  }
}
