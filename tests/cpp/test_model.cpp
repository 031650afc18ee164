// Loading and building models: a URDF from a string, and the checks that throw.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/builder.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/kinematics.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;

TEST_CASE("a URDF loaded from a string: sizes, joint order, merged fixed links, frames") {
  const auto model = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  CHECK(model->nq == 4);
  CHECK(model->nv == 4);
  CHECK(model->n_bodies() == 4);
  // depth-first, children in joint-name order: j1, then under l1 j2 (-> j3) before j4
  CHECK(model->joint_name == std::vector<std::string>{"j1", "j2", "j3", "j4"});
  CHECK(model->total_mass() == doctest::Approx(3 + 2 + 1.5 + 0.8 + 0.3 + 1).epsilon(1e-15));
  CHECK(model->frames[model->frame_id("tool")].body == model->frames[model->frame_id("l3")].body);
  CHECK(model->frames[model->frame_id("base")].body == -1);
  // the tool frame sits 5 cm along l3's x axis
  Data data(*model);
  forward_kinematics(*model, data, Eigen::VectorXd::Zero(4));
  const Eigen::Matrix4d T_l3 = frame_pose(*model, data, model->frame_id("l3"));
  const Eigen::Matrix4d T_tool = frame_pose(*model, data, model->frame_id("tool"));
  CHECK((T_tool.topRightCorner<3, 1>() - (T_l3.topRightCorner<3, 1>() + 0.05 * T_l3.col(0).head<3>())).norm() < 1e-15);
  const auto floating = model_from_urdf(test::tree_urdf, true, Vec3(0, 0, -9.81));
  CHECK(floating->nq == 11);
  CHECK(floating->nv == 10);
}

TEST_CASE("bad URDFs and unknown names throw, naming the problem") {
  CHECK_THROWS_AS(model_from_urdf("<robot name='x'><link name='a'/><joint name='j' type='revolute'>"
                                  "<parent link='a'/><child link='missing'/><axis xyz='0 0 1'/></joint></robot>",
                                  false, Vec3::Zero()),
                  ModelError);
  CHECK_THROWS_WITH_AS(model_from_urdf("/no/such/file.urdf", false, Vec3::Zero()),
                       doctest::Contains("not found"), ModelError);
  const auto model = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  CHECK_THROWS_WITH_AS(model->frame_id("nope"), doctest::Contains("nope"), InvalidArgument);
}

TEST_CASE("the builder validates at the boundary") {
  ModelBuilder builder("base");
  LinkSpec link;
  link.name = "l1", link.parent = "base", link.joint = LinkJoint::revolute, link.mass = 1.0;
  SUBCASE("negative mass") {
    link.mass = -1.0;
    CHECK_THROWS_WITH_AS(builder.add_link(link), doctest::Contains("negative mass"), ModelError);
  }
  SUBCASE("zero axis") {
    link.axis = Vec3::Zero();
    CHECK_THROWS_WITH_AS(builder.add_link(link), doctest::Contains("zero joint axis"), ModelError);
  }
  SUBCASE("unknown parent") {
    link.parent = "nowhere";
    CHECK_THROWS_WITH_AS(builder.add_link(link), doctest::Contains("unknown parent"), ModelError);
  }
  SUBCASE("lower above upper") {
    link.lower = 1.0, link.upper = -1.0;
    CHECK_THROWS_WITH_AS(builder.add_link(link), doctest::Contains("above upper"), ModelError);
  }
  SUBCASE("duplicate names") {
    builder.add_link(link);
    CHECK_THROWS_WITH_AS(builder.add_link(link), doctest::Contains("duplicate"), ModelError);
  }
}
