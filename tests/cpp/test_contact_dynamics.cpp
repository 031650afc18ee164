// Constrained and impulse dynamics against identities and closed forms (Pinocchio is the oracle of the Python
// tests, tests/dynamics/test_contact_dynamics.py).
#include <cmath>

#include <Eigen/QR>
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/contact_dynamics.hpp"
#include "pyoptc/crba.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/integrate.hpp"
#include "pyoptc/kinematics.hpp"
#include "pyoptc/rnea.hpp"
#include "pyoptc/tree_factorization.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;

namespace {

// World-aligned velocity of the frame origin and angular velocity, J(q) v, (6,).
Vec6 frame_velocity(const Model& model, Data& data, int frame, const Eigen::VectorXd& q, const Eigen::VectorXd& v) {
  forward_kinematics(model, data, q);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, model.nv);
  frame_jacobian(model, data, frame, Reference::world_aligned, J);
  return J * v;
}

// The state a time t later along the motion with acceleration a, to second order: q (+) (t v + t^2 a / 2), v + t a.
void advance(const Model& model, const Eigen::VectorXd& q, const Eigen::VectorXd& v, const Eigen::VectorXd& a, double t,
             Eigen::VectorXd& qt, Eigen::VectorXd& vt) {
  qt.resize(model.nq);
  integrate_configuration(model, q, t * v + 0.5 * t * t * a, qt);
  vt = v + t * a;
}

// A fixed-base tree (test::tree_urdf) with frames held as point contacts.
struct Held : test::ContactTree {
  HeldFrames held;
  explicit Held(const std::vector<std::string>& frames) : ContactTree(false, Vec3(0, 0, -9.81)) {
    for (const auto& f : frames) held.frames.push_back(model->frame_id(f));
  }
};

}  // namespace

TEST_CASE_FIXTURE(test::ContactTree, "constrained dynamics: M a + h = tau + J^T lambda, and the held frames do not accelerate") {
  for (const ContactKind kind : {ContactKind::point, ContactKind::surface}) {
    CAPTURE(int(kind));
    HeldFrames held;  // (two surfaces would be 12 rows on 10 dofs)
    held.kind = kind;
    held.frames = {model->frame_id("tool")};
    if (kind == ContactKind::point) held.frames.push_back(model->frame_id("branch"));
    for (int s = 0; s < 5; ++s) {
      const Eigen::VectorXd q = rng.configuration(*model), v = rng.normal(n), tau = rng.normal(n);
      Eigen::VectorXd a(n), lambda(held.rows()), tau_check(n);
      constrained_dynamics(*model, data, cd, q, v, tau, held, a, lambda);
      // rnea(q, v, a) with the contact forces as external wrenches at the frames gives back tau
      std::vector<Force> fext(size_t(model->n_bodies()));
      forward_kinematics(*model, data, q);
      const int r = contact_rows(kind);
      for (size_t k = 0; k < held.frames.size(); ++k) {
        const Mat3 R = frame_pose(*model, data, held.frames[k]).topLeftCorner<3, 3>();  // world -> frame axes: R^T
        const Vec3 f = lambda.segment<3>(r * long(k)), t = kind == ContactKind::surface ? Vec3(lambda.segment<3>(r * long(k) + 3)) : Vec3::Zero();
        add_frame_force(*model, held.frames[k], Force(R.transpose() * t, R.transpose() * f), fext.data());
      }
      rnea(*model, data, q, v, a, tau_check, fext.data());
      CHECK((tau_check - tau).norm() < 1e-10 * std::max(1.0, tau.norm()));
      // d/dt of the frames' velocities along (q, v, a), by central differences: the classical acceleration
      // of a point, or for a surface d/dt of the twist in the frame's own axes, vanishes
      const double t = 1e-5;
      Eigen::VectorXd qp, vp, qm, vm;
      advance(*model, q, v, a, t, qp, vp);
      advance(*model, q, v, a, -t, qm, vm);
      for (const int f : held.frames) {
        Vec6 rate = (frame_velocity(*model, data, f, qp, vp) - frame_velocity(*model, data, f, qm, vm)) / (2 * t);
        if (kind == ContactKind::surface) {  // the rate of the twist in frame axes, rotated to the world
          forward_kinematics(*model, data, q);
          const Vec6 x = frame_velocity(*model, data, f, q, v);
          const Vec3 w = x.tail<3>(), pd = x.head<3>();
          rate.head<3>() -= w.cross(pd);
        }
        CHECK(rate.head(r).norm() < 1e-6 * std::max(1.0, a.norm()));
      }
    }
  }
}

TEST_CASE("impulse dynamics: J v_plus = -e J v_minus and M (v_plus - v_minus) = J^T impulses") {
  Held t({"tool"});
  const Eigen::VectorXd q = t.rng.configuration(*t.model), v = t.rng.normal(t.n);
  Eigen::VectorXd v_plus(t.n), impulses(3);
  impulse_dynamics(*t.model, t.data, t.cd, q, v, t.held, 0.3, v_plus, impulses);
  forward_kinematics(*t.model, t.data, q);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J6(6, t.n);
  frame_jacobian(*t.model, t.data, t.held.frames[0], Reference::world_aligned, J6);
  const Eigen::MatrixXd J = J6.topRows(3);
  CHECK((J * v_plus + 0.3 * J * v).norm() < 1e-12 * (J * v).norm());
  Eigen::MatrixXd M(t.n, t.n);
  crba(*t.model, t.data, q, M);
  CHECK((M * (v_plus - v) - J.transpose() * impulses).norm() < 1e-12 * std::max(1.0, impulses.norm()));
}

TEST_CASE("redundant held frames: the minimum-norm forces by the proximal algorithm; an impossible set refused") {
  Held t({"tool", "l3"});  // two frames of one body on a 4-dof arm: 6 rows of rank 4, held at rest
  const Eigen::VectorXd q = t.rng.configuration(*t.model), tau = t.rng.normal(t.n);
  Eigen::VectorXd a(t.n), lambda(6);
  constrained_dynamics(*t.model, t.data, t.cd, q, Eigen::VectorXd::Zero(t.n), tau, t.held, a, lambda);
  CHECK(t.cd.system.iterations > 0);
  // the pseudo-inverse solution of G lambda = -b, by a rank-revealing decomposition
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(t.cd.G);
  cod.setThreshold(1e-10);
  const Eigen::VectorXd lambda_ref = -cod.solve(t.cd.b);
  CHECK((lambda - lambda_ref).norm() < 1e-9 * lambda_ref.norm());
  // at a velocity that spins the body, the two frames cannot both be held
  CHECK_THROWS_AS(constrained_dynamics(*t.model, t.data, t.cd, q, t.rng.normal(t.n), tau, t.held, a, lambda),
                  InvalidArgument);
}
