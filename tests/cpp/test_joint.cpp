// Joint models (joint.hpp): Xup = XJ(q) Xtree against Rodrigues' rotation (Eigen's AngleAxis) for
// every joint kind, the one-pass set_joint_placements against the per-body one, the quaternion's
// scaling, and vJ = S qd.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/joint.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;
using Eigen::VectorXd;

TEST_CASE("set_joint_placement: revolute about any axis (and +-e_k), prismatic, free flyer, from first principles") {
  const auto model = model_from_urdf(test::tree_urdf, true, Vec3(0, 0, -9.81));
  test::Rng rng;
  for (int s = 0; s < 10; ++s) {
    const VectorXd q = rng.configuration(*model);
    for (int i = 0; i < model->n_bodies(); ++i) {
      CAPTURE(i);
      const Transform& Xtree = model->Xtree[i];
      const int iq = model->idx_q[i];
      Transform XJ;  // parent joint frame -> body: XJ = (E_J, r_J), E_J the transpose of the joint's rotation
      switch (model->joint_type[i]) {
        case JointType::revolute:
          XJ = Transform::from_pose(Eigen::AngleAxisd(q[iq], model->axis[i]).toRotationMatrix(), Vec3::Zero());
          break;
        case JointType::prismatic:
          XJ = Transform::from_pose(Mat3::Identity(), model->axis[i] * q[iq]);
          break;
        case JointType::free_flyer:
          XJ = Transform::from_pose(Eigen::Quaterniond(q[iq + 6], q[iq + 3], q[iq + 4], q[iq + 5]).toRotationMatrix(),
                                    q.segment<3>(iq));
          break;
      }
      const Transform expected = XJ * Xtree;
      const Transform X = joint_placement(*model, i, q);
      CHECK((X.E - expected.E).norm() < 4e-15);
      CHECK((X.r - expected.r).norm() < 4e-15);
    }
  }
}

TEST_CASE("set_joint_placements (cos and sin in one vectorized loop) equals set_joint_placement body by body") {
  // axes about +e_k and -e_k (the coordinate-axis path), a general axis, a prismatic joint, angles near
  // multiples of pi/2 and beyond 1000 rad (cos_sin's hand-off to libm)
  const std::string urdf = R"(<robot name="axes">
    <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
    <joint name="a" type="revolute"><parent link="b"/><child link="la"/><axis xyz="0 0 -1"/><limit lower="-9" upper="9" effort="1" velocity="1"/></joint>
    <link name="la"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
    <joint name="c" type="revolute"><parent link="la"/><child link="lc"/><origin rpy="0.3 0.2 0.1" xyz="0.1 0 0"/><axis xyz="1 0 0"/><limit lower="-9" upper="9" effort="1" velocity="1"/></joint>
    <link name="lc"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
    <joint name="d" type="revolute"><parent link="lc"/><child link="ld"/><axis xyz="0.2 0.3 0.4"/><limit lower="-9" upper="9" effort="1" velocity="1"/></joint>
    <link name="ld"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
    <joint name="e" type="prismatic"><parent link="ld"/><child link="le"/><axis xyz="0 1 0"/><limit lower="-9" upper="9" effort="1" velocity="1"/></joint>
    <link name="le"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  </robot>)";
  const auto model = model_from_urdf(urdf, false, Vec3(0, 0, -9.81));
  CHECK(model->axis_index == std::vector<int>{2, 0, -1, 1});
  Eigen::Matrix<double, Eigen::Dynamic, 3> scratch(model->n_bodies(), 3);
  std::vector<Transform> X(model->n_bodies());
  for (const Eigen::Vector4d& q : {Eigen::Vector4d(0.3, -2.0, 1.1, 0.4), Eigen::Vector4d(M_PI / 2, -M_PI, 1234.5, 7.0),
                                   Eigen::Vector4d(-1001.0, 3 * M_PI / 2, 0.0, -0.2)}) {
    set_joint_placements(*model, q, scratch, X);
    for (int i = 0; i < model->n_bodies(); ++i) {
      const Transform one = joint_placement(*model, i, q);
      CHECK((X[i].E - one.E).norm() < 1e-15);
      CHECK((X[i].r - one.r).norm() == 0.0);
    }
  }
  // the angle about +e_k of a joint about -e_k is -q
  CHECK(coordinate_axis_angle(*model, 0, Eigen::Vector4d(0.3, 0, 0, 0)) == -0.3);
}

TEST_CASE("unit_quaternion: any non-zero length, tiny or huge entries, gives the unit quaternion") {
  VectorXd q = VectorXd::Zero(7);
  const Eigen::Vector4d direction = Eigen::Vector4d(0.1, -0.7, 0.2, 0.5).normalized();
  for (const double scale : {1e-200, 1e-3, 1.0, 7.5, 1e200}) {
    q.segment<4>(3) = scale * direction;
    const Eigen::Quaterniond Q = unit_quaternion(q, 3);
    CHECK((Q.coeffs() - direction).norm() < 1e-15);
  }
}

TEST_CASE("joint_velocity = S qd; joint_velocity_product is the classical c_J") {
  const auto model = model_from_urdf(test::tree_urdf, true, Vec3(0, 0, -9.81));
  test::Rng rng;
  const VectorXd v = rng.normal(model->nv);
  const Motion base = joint_velocity(*model, 0, v);  // free flyer: v = [linear; angular]
  CHECK((base.v - v.head<3>()).norm() == 0.0);
  CHECK((base.w - v.segment<3>(3)).norm() == 0.0);
  const Motion j2 = joint_velocity(*model, 2, v);
  CHECK((j2.w - model->axis[2] * v[7]).norm() == 0.0);
  CHECK(j2.v.norm() == 0.0);
  // (E w_p) x wJ and (2 E w_p + wJ) x vJ_linear
  const Vec3 wp(0.3, -0.2, 0.5);
  const Motion vJ(Vec3(0.1, 0.4, -0.3), Vec3(1.0, 2.0, 0.5));
  const Motion c = joint_velocity_product(wp, vJ);
  CHECK((c.w - wp.cross(vJ.w)).norm() == 0.0);
  CHECK((c.v - (2 * wp + vJ.w).cross(vJ.v)).norm() < 1e-15);
  CHECK((centripetal(wp, Vec3(1, 0, 0)) - wp.cross(wp.cross(Vec3(1, 0, 0)))).norm() == 0.0);
}
