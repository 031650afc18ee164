// The shooting step with exact contacts: held frames back where they started, touching frames at rest, its
// Jacobians and the curvature of the correction against central differences, in the debug build (its size
// checks). Pinocchio and real robots are the oracles of tests/dynamics/test_shooting_step.py.
#include <memory>
#include <vector>

#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/contact_derivatives.hpp"
#include "pyoptc/crba.hpp"
#include "pyoptc/integrate.hpp"
#include "pyoptc/kinematics.hpp"
#include "pyoptc/parallel.hpp"
#include "pyoptc/shooting_step.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;

namespace {

HeldFrames frames_of(const Model& model, std::vector<std::string> names, ContactKind kind) {
  HeldFrames held;
  held.kind = kind;
  for (const auto& name : names) held.frames.push_back(model.frame_id(name));
  return held;
}

// (x1 (-) x1_ref) of the step at (q (+) dq, v + dv, tau + dtau): the tangent of its state, 2 nv.
Eigen::VectorXd step_tangent(const Model& model, Data& data, ContactData& cd, const Eigen::VectorXd& q,
                             const Eigen::VectorXd& v, const Eigen::VectorXd& tau, const Eigen::VectorXd& dx,
                             const Eigen::VectorXd& dtau, const HeldFrames& held, const HeldFrames& touching,
                             const Eigen::VectorXd& q1_ref, const Eigen::VectorXd& v1_ref) {
  const int n = model.nv;
  Eigen::VectorXd qp(model.nq), q1(model.nq), v1(n), a(n), lambda(held.rows()), out(2 * n);
  integrate_configuration(model, q, dx.head(n), qp);
  shooting_step(model, data, cd, qp, v + dx.tail(n), tau + dtau, 0.01, held, touching, q1, v1, a, lambda);
  difference_configuration(model, q1_ref, q1, out.head(n));
  out.tail(n) = v1 - v1_ref;
  return out;
}

}  // namespace

TEST_CASE_FIXTURE(test::ContactTree, "shooting step: held frames where they started, touching frames at rest, Jacobians by differences") {
  for (const ContactKind kind : {ContactKind::point, ContactKind::surface}) {
    CAPTURE(int(kind));
    const HeldFrames held = kind == ContactKind::point ? frames_of(*model, {"tool", "branch"}, kind)
                                                       : frames_of(*model, {"tool"}, kind);
    const int m = held.rows();
    const Eigen::VectorXd q = rng.configuration(*model), v = 0.5 * rng.normal(n), tau = rng.normal(n);
    Eigen::VectorXd q1(model->nq), v1(n), a(n), lambda(m);
    Eigen::MatrixXd dx1_dx(2 * n, 2 * n), dx1_dtau(2 * n, n), da_dx(n, 2 * n), da_dtau(n, n), dl_dx(m, 2 * n),
        dl_dtau(m, n);
    shooting_step_derivatives(*model, data, cd, q, v, tau, 0.01, held, held, q1, v1, a, lambda, dx1_dx, dx1_dtau,
                              da_dx, da_dtau, dl_dx, dl_dtau);

    // the held frames' poses (positions for points) at q1 are those at q; their velocities at q1 vanish
    forward_kinematics(*model, data, q);
    std::vector<Eigen::Matrix4d> start;
    for (int f : held.frames) start.push_back(frame_pose(*model, data, f));
    forward_kinematics(*model, data, q1);
    Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, n);
    for (size_t c = 0; c < held.frames.size(); ++c) {
      const Eigen::Matrix4d T = frame_pose(*model, data, held.frames[c]);
      CHECK((T.topRightCorner<3, 1>() - start[c].topRightCorner<3, 1>()).norm() < 1e-12);
      if (kind == ContactKind::surface) CHECK((T - start[c]).norm() < 1e-12);
      frame_jacobian(*model, data, held.frames[c], Reference::world_aligned, J);
      CHECK((J.topRows(contact_rows(kind)) * v1).norm() < 1e-12);
    }

    // column k of dx1_dx and dx1_dtau: central differences of the step
    const double h = 1e-6;
    const Eigen::VectorXd none = Eigen::VectorXd::Zero(n);
    for (int k = 0; k < 3 * n; ++k) {
      CAPTURE(k);
      Eigen::VectorXd dx = Eigen::VectorXd::Zero(2 * n), dtau = none;
      (k < 2 * n ? dx[k] : dtau[k - 2 * n]) = h;
      const Eigen::VectorXd fd = (step_tangent(*model, data, cd, q, v, tau, dx, dtau, held, held, q1, v1) -
                                  step_tangent(*model, data, cd, q, v, tau, -dx, -dtau, held, held, q1, v1)) /
                                 (2 * h);
      const Eigen::VectorXd column =
          k < 2 * n ? Eigen::VectorXd(dx1_dx.col(k)) : Eigen::VectorXd(dx1_dtau.col(k - 2 * n));
      CHECK((fd - column).norm() < 1e-6 * std::max(1.0, column.norm()));
    }
  }
}

TEST_CASE_FIXTURE(test::ContactTree, "contact response derivative: central differences of M^-1 J^T lambda at fixed world-aligned lambda") {
  for (const ContactKind kind : {ContactKind::point, ContactKind::surface}) {
    CAPTURE(int(kind));
    const HeldFrames held = frames_of(*model, {"tool", "branch"}, kind);
    const Eigen::VectorXd q = rng.configuration(*model), lambda = rng.normal(held.rows());
    Eigen::MatrixXd dw_dq(n, n);
    contact_response_derivative(*model, data, cd, q, held, lambda, dw_dq);
    auto response = [&](const Eigen::VectorXd& dq) {  // M^-1 J^T lambda at q (+) dq, from crba and the Jacobians
      Eigen::VectorXd qp(model->nq), Jt_lambda = Eigen::VectorXd::Zero(n);
      integrate_configuration(*model, q, dq, qp);
      Eigen::MatrixXd M(n, n);
      crba(*model, data, qp, M);
      forward_kinematics(*model, data, qp);
      Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, n);
      const int r = contact_rows(kind);
      for (size_t c = 0; c < held.frames.size(); ++c) {
        frame_jacobian(*model, data, held.frames[c], Reference::world_aligned, J);
        Jt_lambda += J.topRows(r).transpose() * lambda.segment(r * long(c), r);
      }
      return Eigen::VectorXd(M.selfadjointView<Eigen::Lower>().ldlt().solve(Jt_lambda));
    };
    const double h = 1e-6;
    for (int k = 0; k < n; ++k) {
      CAPTURE(k);
      const Eigen::VectorXd e = h * Eigen::VectorXd::Unit(n, k);
      const Eigen::VectorXd fd = (response(e) - response(-e)) / (2 * h);
      CHECK((fd - dw_dq.col(k)).norm() < 1e-6 * std::max(1.0, dw_dq.norm()));
    }
  }
}

TEST_CASE("shooting step: refusals name the problem") {
  const auto model = model_from_urdf(test::tree_urdf, true, Vec3(0.0, 0.0, -9.81));
  Data data(*model);
  ContactData cd(*model);
  test::Rng rng;
  const int n = model->nv;
  const HeldFrames held = frames_of(*model, {"tool"}, ContactKind::point), none;
  const Eigen::VectorXd q = rng.configuration(*model), v = rng.normal(n), tau = rng.normal(n);
  Eigen::VectorXd q1(model->nq), v1(n), a(n), lambda(3), no_lambda(0);
  CHECK_THROWS_WITH_AS(shooting_step(*model, data, cd, q, v, tau, 0.0, held, none, q1, v1, a, lambda),
                       doctest::Contains("h must be positive and finite"), InvalidArgument);
  CHECK_THROWS_WITH_AS(shooting_step(*model, data, cd, q, v, tau, -1e-3, none, none, q1, v1, a, no_lambda),
                       doctest::Contains("h must be positive and finite"), InvalidArgument);
  ProjectionSettings one;
  one.max_iterations = 0;  // (the Euler step moves the tool: the projection needs at least one iteration)
  CHECK_THROWS_WITH_AS(shooting_step(*model, data, cd, q, v, tau, 0.01, held, none, q1, v1, a, lambda, one),
                       doctest::Contains("did not converge"), InvalidArgument);
  // a flight without impact is the plain semi-implicit Euler step
  shooting_step(*model, data, cd, q, v, tau, 0.01, none, none, q1, v1, a, no_lambda);
  Eigen::VectorXd q_euler(model->nq);
  integrate_configuration(*model, q, 0.01 * v1, q_euler);
  CHECK((q1 - q_euler).norm() == 0.0);
}

TEST_CASE_FIXTURE(test::ContactTree, "shooting step derivatives on several threads: the serial bits, one workspace a worker") {
  const HeldFrames held = frames_of(*model, {"tool", "branch"}, ContactKind::point);
  const int m = held.rows(), count = 12;
  std::vector<Eigen::VectorXd> q, v, tau;
  for (int i = 0; i < count; ++i)
    q.push_back(rng.configuration(*model)), v.push_back(0.5 * rng.normal(n)), tau.push_back(rng.normal(n));
  // per state: dx1_dx (2n, 2n) and dlambda_dx (m, 2n), the step's first and last Jacobians
  auto run = [&](long workers) {
    std::vector<Eigen::MatrixXd> out(size_t(2 * count));
    std::vector<std::unique_ptr<Data>> datas;
    std::vector<std::unique_ptr<ContactData>> contacts;
    for (long w = 0; w < workers; ++w)
      datas.push_back(std::make_unique<Data>(*model)), contacts.push_back(std::make_unique<ContactData>(*model));
    const ParallelFailure failure = parallel_for(count, workers, [&](long i, long w) {
      Eigen::VectorXd q1(model->nq), v1(n), a(n), lambda(m);
      Eigen::MatrixXd dx1_dx(2 * n, 2 * n), dx1_dtau(2 * n, n), da_dx(n, 2 * n), da_dtau(n, n), dl_dx(m, 2 * n),
          dl_dtau(m, n);
      shooting_step_derivatives(*model, *datas[size_t(w)], *contacts[size_t(w)], q[size_t(i)], v[size_t(i)],
                                tau[size_t(i)], 0.01, held, held, q1, v1, a, lambda, dx1_dx, dx1_dtau, da_dx, da_dtau,
                                dl_dx, dl_dtau);
      out[size_t(2 * i)] = dx1_dx, out[size_t(2 * i + 1)] = dl_dx;
    });
    REQUIRE(failure.index == -1);
    return out;
  };
  const auto serial = run(1);
  for (long workers : {2L, 3L, 5L}) {
    const auto parallel = run(workers);
    for (size_t j = 0; j < serial.size(); ++j) CHECK((parallel[j].array() == serial[j].array()).all());
  }
}
