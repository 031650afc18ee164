// Loading URDFs (urdf.hpp): a URDF from a string and from the test data files, what a URDF's
// attributes become in the model, and the errors of files that describe no tree.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/kinematics.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;

namespace {

const std::string data_dir = PYOPTC_TEST_DATA;

std::string robot(const std::string& body) { return "<robot name='r'>" + body + "</robot>"; }

const std::string base_link =
    "<link name='base'><inertial><mass value='1'/><inertia ixx='0.1' iyy='0.1' izz='0.1' ixy='0' ixz='0' iyz='0'/>"
    "</inertial></link>";

std::string link(const std::string& name) {
  return "<link name='" + name + "'><inertial><mass value='0.5'/><inertia ixx='0.01' iyy='0.01' izz='0.01' ixy='0' "
         "ixz='0' iyz='0'/></inertial></link>";
}

std::string joint(const std::string& name, const std::string& type, const std::string& parent, const std::string& child,
                  const std::string& extra = "") {
  const bool limited = (type == "revolute" || type == "prismatic") && extra.find("<limit") == std::string::npos;
  return "<joint name='" + name + "' type='" + type + "'><parent link='" + parent + "'/><child link='" + child +
         "'/><axis xyz='0 0 1'/>" + (limited ? "<limit lower='-1' upper='1' effort='1' velocity='1'/>" : "") + extra +
         "</joint>";
}

}  // namespace

TEST_CASE("a URDF loaded from a string: sizes, joint order, merged fixed links, frames, limits, dynamics") {
  const auto model = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  CHECK(model->nq == 4);
  CHECK(model->nv == 4);
  CHECK(model->n_bodies() == 4);
  // depth-first, children in joint-name order: j1, then under l1 j2 (-> j3) before j4
  CHECK(model->joint_name == std::vector<std::string>{"j1", "j2", "j3", "j4"});
  CHECK(model->total_mass() == doctest::Approx(3 + 2 + 1.5 + 0.8 + 0.3 + 1).epsilon(1e-15));
  CHECK(model->frames[model->frame_id("tool")].body == model->frames[model->frame_id("l3")].body);
  CHECK(model->frames[model->frame_id("base")].body == -1);
  CHECK(model->joint_type[2] == JointType::prismatic);
  CHECK(model->effort_limit[2] == 100.0);
  CHECK(model->velocity_limit[0] == 5.0);
  CHECK(model->lower_position_limit[1] == -3.0);
  CHECK(std::isinf(model->upper_position_limit[3]));  // continuous
  CHECK(model->limits_source == "URDF");
  // the tool frame sits 5 cm along l3's x axis
  Data data(*model);
  forward_kinematics(*model, data, Eigen::VectorXd::Zero(4));
  const Eigen::Matrix4d T_l3 = frame_pose(*model, data, model->frame_id("l3"));
  const Eigen::Matrix4d T_tool = frame_pose(*model, data, model->frame_id("tool"));
  CHECK((T_tool.topRightCorner<3, 1>() - (T_l3.topRightCorner<3, 1>() + 0.05 * T_l3.col(0).head<3>())).norm() < 1e-15);
  // j1 sits 0.3 m above the base, turned by rpy = (0.1, 0, 0.2)
  const Eigen::Matrix4d T_l1 = frame_pose(*model, data, model->frame_id("l1"));
  CHECK((T_l1.topRightCorner<3, 1>() - Vec3(0, 0, 0.3)).norm() < 1e-15);
  CHECK((T_l1.topLeftCorner<3, 3>() - rotation_from_rpy(Vec3(0.1, 0, 0.2))).norm() < 1e-15);
  const auto floating = model_from_urdf(test::tree_urdf, true, Vec3(0, 0, -9.81));
  CHECK(floating->nq == 11);
  CHECK(floating->nv == 10);
  CHECK(floating->joint_type[0] == JointType::free_flyer);
  CHECK(!floating->actuated[0]);
}

TEST_CASE("URDF options: passive joints, joint friction from <dynamics>, gravity") {
  const std::string limits = "<limit lower='-1' upper='1' effort='7' velocity='2'/>";
  const std::string urdf = robot(base_link + link("a") +
                                 joint("ja", "revolute", "base", "a", limits + "<dynamics damping='0.3' friction='0.2'/>"));
  UrdfOptions options;
  options.passive_joints = {"ja"};
  options.joint_friction = true;
  options.gravity = Vec3(0, 0, -1.62);
  const auto model = model_from_urdf(urdf, options);
  CHECK(!model->actuated[0]);
  CHECK(model->joint_friction);
  CHECK(model->damping[0] == 0.3);
  CHECK(model->friction[0] == 0.2);
  CHECK(model->gravity == Vec3(0, 0, -1.62));
  options.passive_joints = {"nope"};
  CHECK_THROWS_WITH_AS(model_from_urdf(urdf, options), doctest::Contains("passive joint 'nope'"), ModelError);
}

TEST_CASE("the test data files load: continuous joints, a massless world root, massless fixed links, a single link") {
  const auto continuous = model_from_urdf(data_dir + "/odd_continuous.urdf", false, Vec3(0, 0, -9.81));
  CHECK(continuous->nq == 3);
  for (int i = 0; i < continuous->n_bodies(); ++i)
    if (continuous->joint_name[i] != "arm_joint") CHECK(std::isinf(continuous->upper_position_limit[continuous->idx_q[i]]));
  const auto world = model_from_urdf(data_dir + "/odd_world_root.urdf", false, Vec3(0, 0, -9.81));
  CHECK(world->nv == 2);
  CHECK(world->frames[world->frame_id("base_link")].body == -1);  // fixed to the world root
  CHECK(world->root_inertia.m == doctest::Approx(5.0));
  const auto massless = model_from_urdf(data_dir + "/odd_massless_fixed.urdf", false, Vec3(0, 0, -9.81));
  CHECK(massless->nv == 2);
  CHECK(massless->total_mass() == doctest::Approx(3.0 + 1.2 + 0.8).epsilon(1e-15));
  for (const char* frame : {"mount", "tool_frame", "sensor", "tip"}) CHECK_NOTHROW(massless->frame_id(frame));
  const auto single = model_from_urdf(data_dir + "/odd_single_link.urdf", false, Vec3(0, 0, -9.81));
  CHECK(single->nq == 0);
  CHECK(single->n_bodies() == 0);
  CHECK(single->total_mass() == doctest::Approx(2.5));
  const auto flying = model_from_urdf(data_dir + "/odd_single_link.urdf", true, Vec3(0, 0, -9.81));
  CHECK(flying->nq == 7);
  CHECK(flying->I[0].m == doctest::Approx(2.5));
}

TEST_CASE("bad URDFs throw ModelError naming the problem") {
  CHECK_THROWS_WITH_AS(model_from_urdf("/no/such/file.urdf", false, Vec3::Zero()), doctest::Contains("not found"),
                       ModelError);
  CHECK_THROWS_WITH_AS(model_from_urdf("   ", false, Vec3::Zero()), doctest::Contains("empty input"), ModelError);
  CHECK_THROWS_AS(model_from_urdf(robot(base_link + joint("j", "revolute", "base", "missing")), false, Vec3::Zero()),
                  ModelError);
  CHECK_THROWS_WITH_AS(
      model_from_urdf(robot(base_link + link("a") + joint("j", "planar", "base", "a")), false, Vec3::Zero()),
      doctest::Contains("planar joints are not supported"), ModelError);
  CHECK_THROWS_WITH_AS(
      model_from_urdf(robot(base_link + link("a") + joint("j", "floating", "base", "a")), false, Vec3::Zero()),
      doctest::Contains("floating joints inside the tree are not supported"), ModelError);
  CHECK_THROWS_AS(model_from_urdf("<robot name='x'><link name='a'", false, Vec3::Zero()), ModelError);  // not XML
  // a non-physical inertia names its link
  const std::string bad_inertia =
      "<link name='a'><inertial><mass value='1'/><inertia ixx='-1' iyy='0.1' izz='0.1' ixy='0' ixz='0' iyz='0'/>"
      "</inertial></link>";
  CHECK_THROWS_WITH_AS(
      model_from_urdf(robot(base_link + bad_inertia + joint("j", "revolute", "base", "a")), false, Vec3::Zero()),
      doctest::Contains("link 'a': inertia is not positive semi-definite"), ModelError);
  // two parents, a loop
  const std::string two = base_link + link("a") + link("b") + joint("j1", "revolute", "base", "a") +
                          joint("j2", "revolute", "b", "a") + joint("j3", "revolute", "a", "b");
  CHECK_THROWS_AS(model_from_urdf(robot(two), false, Vec3::Zero()), ModelError);
}

TEST_CASE("XML nested deeper than a URDF ever is, and geometry urdfdom refuses, are handled without a crash") {
  std::string deep = "<robot name='r'>" + base_link;
  for (int i = 0; i < 200; ++i) deep += "<x>";
  for (int i = 0; i < 200; ++i) deep += "</x>";
  deep += "</robot>";
  CHECK_THROWS_WITH_AS(model_from_urdf(deep, false, Vec3::Zero()), doctest::Contains("nested deeper than"), ModelError);
  // an unknown geometry type: a warning, the dynamics loaded
  const std::string visual =
      "<link name='base'><visual><geometry><blob radius='1'/></geometry></visual><inertial><mass value='1'/>"
      "<inertia ixx='0.1' iyy='0.1' izz='0.1' ixy='0' ixz='0' iyz='0'/></inertial></link>";
  const auto model = model_from_urdf(robot(visual + link("a") + joint("j", "revolute", "base", "a")), false, Vec3::Zero());
  CHECK(model->nv == 1);
  REQUIRE(!model->warnings.empty());
  CHECK(model->warnings[0].find("ignored") != std::string::npos);
}
