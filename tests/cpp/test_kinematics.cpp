// Forward kinematics, frame Jacobians and the center of mass (kinematics.hpp): Craig's arm in closed
// form, and the Jacobian of every reference against central differences of the frame's pose.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/integrate.hpp"
#include "pyoptc/kinematics.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;
using Eigen::VectorXd;
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

TEST_CASE("Craig's arm: tip pose, Jacobian and center of mass in closed form") {
  const test::CraigArm arm;
  const auto model = arm.model();
  Data data(*model);
  test::Rng rng;
  const int tool = model->frame_id("tool");
  for (int s = 0; s < 10; ++s) {
    const VectorXd q = rng.normal(2);
    forward_kinematics(*model, data, q);
    const Eigen::Matrix4d T = frame_pose(*model, data, tool);
    CHECK((T.topRightCorner<2, 1>() - arm.tip(q)).norm() < 1e-15);
    CHECK(T(2, 3) == 0.0);
    const double angle = q[0] + q[1];  // the tool's x axis points along link 2
    CHECK((T.topLeftCorner<2, 2>() - Eigen::Rotation2Dd(angle).toRotationMatrix()).norm() < 1e-15);
    Jacobian J(6, 2);
    frame_jacobian(*model, data, tool, Reference::world_aligned, J);
    CHECK((J.topRows<2>() - arm.J(q)).norm() < 1e-15);
    CHECK((J.row(5) - Eigen::RowVector2d(1, 1)).norm() == 0.0);  // both joints turn the tool about z
    CHECK(J.middleRows<3>(2).norm() == 0.0);                       // no z velocity, no x or y rotation
    const Vec3 c = center_of_mass(*model, data);
    const Eigen::Vector2d p1(arm.l1 * std::cos(q[0]), arm.l1 * std::sin(q[0]));
    CHECK((c.head<2>() - (arm.m1 * p1 + arm.m2 * arm.tip(q)) / (arm.m1 + arm.m2)).norm() < 1e-15);
  }
}

TEST_CASE("frame_jacobian = d(pose)/dq by central differences: world_aligned, local and world references") {
  for (const bool floating : {false, true}) {
    CAPTURE(floating);
    const auto model = model_from_urdf(test::tree_urdf, floating, Vec3(0, 0, -9.81));
    const int nq = model->nq, nv = model->nv;
    Data data(*model);
    test::Rng rng;
    for (const char* frame : {"tool", "branch", "l1"}) {
      CAPTURE(frame);
      const int f = model->frame_id(frame);
      const VectorXd q = rng.configuration(*model);
      forward_kinematics(*model, data, q);
      const Eigen::Matrix4d T = frame_pose(*model, data, f);
      const Mat3 R = T.topLeftCorner<3, 3>();
      const Vec3 p = T.topRightCorner<3, 1>();
      Jacobian fd(6, nv);  // [velocity of the origin; angular velocity], world axes
      const double h = 1e-6;
      for (int j = 0; j < nv; ++j) {
        Eigen::Matrix4d Tpm[2];
        for (int sign = 0; sign < 2; ++sign) {
          VectorXd moved(nq);
          integrate_configuration(*model, q, (sign ? -h : h) * VectorXd::Unit(nv, j), moved);
          forward_kinematics(*model, data, moved);
          Tpm[sign] = frame_pose(*model, data, f);
        }
        const Mat3 Rdot = (Tpm[0].topLeftCorner<3, 3>() - Tpm[1].topLeftCorner<3, 3>()) / (2 * h);
        const Mat3 W = Rdot * R.transpose();  // [w]x
        fd.col(j) << (Tpm[0].topRightCorner<3, 1>() - Tpm[1].topRightCorner<3, 1>()) / (2 * h), W(2, 1), W(0, 2),
            W(1, 0);
      }
      forward_kinematics(*model, data, q);
      Jacobian J(6, nv), local(6, nv), world(6, nv);
      frame_jacobian(*model, data, f, Reference::world_aligned, J);
      frame_jacobian(*model, data, f, Reference::local, local);
      frame_jacobian(*model, data, f, Reference::world, world);
      CHECK((J - fd).norm() < 1e-8);
      for (int j = 0; j < nv; ++j) {
        const Vec3 v = J.col(j).head<3>(), w = J.col(j).tail<3>();
        CHECK((local.col(j).head<3>() - R.transpose() * v).norm() < 1e-14);
        CHECK((local.col(j).tail<3>() - R.transpose() * w).norm() < 1e-14);
        CHECK((world.col(j).head<3>() - (v - w.cross(p))).norm() < 1e-14);  // the point at the world origin
        CHECK((world.col(j).tail<3>() - w).norm() == 0.0);
      }
    }
  }
}

TEST_CASE("world_placements composes the Xup left by forward_kinematics; a frame fixed to the world stays put") {
  const auto model = model_from_urdf(test::tree_urdf, true, Vec3(0, 0, -9.81));
  Data data(*model);
  test::Rng rng;
  const VectorXd q = rng.configuration(*model);
  forward_kinematics(*model, data, q);
  for (int i = 0; i < model->n_bodies(); ++i) {
    const int p = model->parent[i];
    const Transform expected = p < 0 ? data.Xup[i] : data.Xup[i] * data.X0[p];
    CHECK((data.X0[i].E - expected.E).norm() < 1e-15);
    CHECK((data.X0[i].r - expected.r).norm() < 1e-15);
  }
  // the floating base's pose is q[0:7]
  const Eigen::Matrix4d T = frame_pose(*model, data, model->frame_id("base"));
  CHECK((T.topRightCorner<3, 1>() - q.head<3>()).norm() == 0.0);
  const Eigen::Quaterniond Q(q[6], q[3], q[4], q[5]);
  CHECK((T.topLeftCorner<3, 3>() - Q.normalized().toRotationMatrix()).norm() < 4e-15);
  const auto fixed = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  Data fixed_data(*fixed);
  forward_kinematics(*fixed, fixed_data, rng.configuration(*fixed));
  CHECK((frame_pose(*fixed, fixed_data, fixed->frame_id("base")) - Eigen::Matrix4d::Identity()).norm() == 0.0);
}
