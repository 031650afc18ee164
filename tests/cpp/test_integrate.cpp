// The configuration ODE, q (+) d and their derivatives (integrate.hpp) against central finite
// differences, on the test tree with a floating base (a non-unit quaternion where allowed).
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/integrate.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// q (+) d to second order in d (enough for central differences: the error is even in d):
// joints q + d, the base p + R d_lin and Q (x) (1, d_ang / 2) (renormalized).
VectorXd oplus(const Model& model, const VectorXd& q, const VectorXd& d) {
  VectorXd out = q;
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int iq = model.idx_q[i], iv = model.idx_v[i];
    if (model.joint_type[i] != JointType::free_flyer) {
      out[iq] += d[iv];
      continue;
    }
    const Eigen::Quaterniond Q = unit_quaternion(q, iq + 3);
    const Vec3 w = d.segment<3>(iv + 3);
    const double angle = w.norm();
    const Eigen::Quaterniond step(Eigen::AngleAxisd(angle, angle > 0 ? Vec3(w / angle) : Vec3::UnitX()));
    out.segment<3>(iq) += Q.toRotationMatrix() * d.segment<3>(iv);
    out.segment<4>(iq + 3) = (Q * step).coeffs();
  }
  return out;
}

template <class F>
MatrixXd central(int rows, int n, F f, double h = 1e-6) {
  MatrixXd J(rows, n);
  for (int j = 0; j < n; ++j) J.col(j) = (f(j, h) - f(j, -h)) / (2 * h);
  return J;
}

}  // namespace

TEST_CASE("integrate derivatives: E, T, d qdot / d(q, v) and the normalization against finite differences") {
  const auto model = model_from_urdf(test::tree_urdf, true, Vec3(0, 0, -9.81));
  const int nq = model->nq, nv = model->nv;
  test::Rng rng;
  for (int s = 0; s < 4; ++s) {
    const VectorXd q = rng.configuration(*model), v = rng.normal(nv);
    // E = d(q (+) d)/dd
    MatrixXd E(nq, nv), T(nv, nq);
    tangent_to_configuration(*model, q, E);
    const MatrixXd fd_E = central(nq, nv, [&](int j, double h) { return oplus(*model, q, h * VectorXd::Unit(nv, j)); });
    CHECK((E - fd_E).norm() < 1e-8);
    // T inverts E (also at a non-unit quaternion: T does not depend on the length)
    configuration_to_tangent(*model, q, T);
    CHECK((T * E - MatrixXd::Identity(nv, nv)).norm() < 1e-12);
    VectorXd q_long = q;
    q_long.segment<4>(3) *= 2.5;
    MatrixXd T_long(nv, nq), E_long(nq, nv);
    configuration_to_tangent(*model, q_long, T_long);
    tangent_to_configuration(*model, q_long, E_long);  // (normalizes q: the same E)
    E_long.middleRows(3, 4) *= 2.5;                     // the same motion of the longer quaternion
    CHECK((T_long * E_long - MatrixXd::Identity(nv, nv)).norm() < 1e-12);
    // d qdot / d q, d qdot / d v, at a non-unit quaternion
    MatrixXd Qq(nq, nq), Qv(nq, nv);
    configuration_rate_derivatives(*model, q_long, v, Qq, Qv);
    auto rate = [&](const VectorXd& qq, const VectorXd& vv) {
      VectorXd out(nq);
      configuration_rate(*model, qq, vv, out);
      return out;
    };
    const MatrixXd fd_q = central(nq, nq, [&](int j, double h) { return rate(q_long + h * VectorXd::Unit(nq, j), v); });
    const MatrixXd fd_v = central(nq, nv, [&](int j, double h) { return rate(q_long, v + h * VectorXd::Unit(nv, j)); });
    CHECK((Qq - fd_q).norm() < 1e-8 * std::max(1.0, fd_q.norm()));
    CHECK((Qv - fd_v).norm() < 1e-8 * std::max(1.0, fd_v.norm()));
    // the normalization
    MatrixXd N(nq, nq);
    normalize_configuration_jacobian(*model, q_long, N);
    const MatrixXd fd_N = central(nq, nq, [&](int j, double h) {
      VectorXd x = q_long + h * VectorXd::Unit(nq, j);
      normalize_configuration(*model, x);
      return x;
    });
    CHECK((N - fd_N).norm() < 1e-8);
  }
}

TEST_CASE("integrate_configuration is q (+) d with Eigen's angle-axis exp; difference_configuration inverts it") {
  const auto model = model_from_urdf(test::tree_urdf, true, Vec3(0, 0, -9.81));
  const int nq = model->nq, nv = model->nv;
  test::Rng rng;
  for (int s = 0; s < 20; ++s) {
    VectorXd q = rng.configuration(*model), d = rng.normal(nv);
    d.segment<3>(3) *= (s % 4 == 0 ? 1e-9 : 1.0);  // (the series branch of exp too)
    VectorXd q1(nq), back(nv);
    integrate_configuration(*model, q, d, q1);
    CHECK((q1 - oplus(*model, q, d)).norm() < 1e-14);
    difference_configuration(*model, q, q1, back);
    if (d.segment<3>(3).norm() < 3.0)  // (beyond pi the shorter rotation comes back)
      CHECK((back - d).norm() < 1e-13);
    q.segment<4>(3) *= -0.3;  // the same orientation, another length and sign
    VectorXd q2(nq);
    integrate_configuration(*model, q, d, q2);
    difference_configuration(*model, q1, q2, back);
    CHECK(back.norm() < 1e-14);
  }
}

TEST_CASE("configuration_rate is the rate of q (+) t v at t = 0; normalize_configuration makes unit quaternions") {
  const auto model = model_from_urdf(test::tree_urdf, true, Vec3(0, 0, -9.81));
  const int nq = model->nq, nv = model->nv;
  test::Rng rng;
  for (int s = 0; s < 5; ++s) {
    const VectorXd q = rng.configuration(*model), v = rng.normal(nv);
    VectorXd qdot(nq), plus(nq), minus(nq);
    configuration_rate(*model, q, v, qdot);
    const double h = 1e-6;
    integrate_configuration(*model, q, h * v, plus);
    integrate_configuration(*model, q, -h * v, minus);
    CHECK((qdot - (plus - minus) / (2 * h)).norm() < 1e-8 * std::max(1.0, qdot.norm()));
    CHECK(qdot.tail(nq - 7) == v.tail(nv - 6));  // joints: qdot = v
    VectorXd x = q;
    x.segment<4>(3) *= -3.7;
    normalize_configuration(*model, x);
    CHECK(std::abs(x.segment<4>(3).norm() - 1.0) < 1e-15);
    CHECK((x.segment<4>(3) + q.segment<4>(3)).norm() < 1e-15);  // -Q, the same rotation
    CHECK(x.tail(nq - 7) == q.tail(nq - 7));
  }
}

TEST_CASE("integrate_derivatives and difference_derivatives: central differences in the tangent spaces, inverses") {
  const auto model = model_from_urdf(test::tree_urdf, true, Vec3(0, 0, -9.81));
  const int nq = model->nq, nv = model->nv;
  test::Rng rng;
  const auto plus = [&](const VectorXd& q, const VectorXd& d) {
    VectorXd out(nq);
    integrate_configuration(*model, q, d, out);
    return out;
  };
  const auto minus = [&](const VectorXd& q0, const VectorXd& q1) {
    VectorXd out(nv);
    difference_configuration(*model, q0, q1, out);
    return out;
  };
  // rotations: the series branches (1e-9), ordinary ones, and a turn near pi
  for (const double angle : {1e-9, 0.7, 2.0, M_PI - 1e-3}) {
    VectorXd q = rng.configuration(*model), d = rng.normal(nv);
    d.segment<3>(3) *= angle / d.segment<3>(3).norm();
    const VectorXd q1 = plus(q, d);
    MatrixXd dq_dq(nv, nv), dq_dd(nv, nv), dd_dq0(nv, nv), dd_dq1(nv, nv);
    integrate_derivatives(*model, q, d, dq_dq, dq_dd);
    difference_derivatives(*model, q, q1, dd_dq0, dd_dq1);
    const auto E = [&](int j, double h) { return VectorXd(h * VectorXd::Unit(nv, j)); };
    const MatrixXd fd_q = central(nv, nv, [&](int j, double h) { return minus(q1, plus(plus(q, E(j, h)), d)); });
    const MatrixXd fd_d = central(nv, nv, [&](int j, double h) { return minus(q1, plus(q, d + E(j, h))); });
    const MatrixXd fd_0 = central(nv, nv, [&](int j, double h) { return minus(plus(q, E(j, h)), q1); });
    const MatrixXd fd_1 = central(nv, nv, [&](int j, double h) { return minus(q, plus(q1, E(j, h))); });
    CHECK((dq_dq - fd_q).norm() < 1e-8);
    CHECK((dq_dd - fd_d).norm() < 1e-8);
    CHECK((dd_dq0 - fd_0).norm() < 1e-8 * std::max(1.0, fd_0.norm()));  // (Jr^-1 grows towards pi)
    CHECK((dd_dq1 - fd_1).norm() < 1e-8 * std::max(1.0, fd_1.norm()));
    CHECK((dd_dq1 * dq_dd - MatrixXd::Identity(nv, nv)).norm() < 1e-12 * dd_dq1.norm());
    // d = 0: identities (and -I for dd_dq0)
    integrate_derivatives(*model, q, VectorXd::Zero(nv), dq_dq, dq_dd);
    difference_derivatives(*model, q, q, dd_dq0, dd_dq1);
    CHECK(dq_dq == MatrixXd::Identity(nv, nv));
    CHECK(dq_dd == MatrixXd::Identity(nv, nv));
    CHECK((dd_dq0 + MatrixXd::Identity(nv, nv)).norm() < 1e-15);
    CHECK((dd_dq1 - MatrixXd::Identity(nv, nv)).norm() < 1e-15);
  }
}
