// Forward dynamics (aba.hpp): the inverse of rnea, M a = tau - h with Craig's closed form, external
// forces, and the singular mass matrix refused with the joint's name.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/aba.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/rnea.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;
using Eigen::VectorXd;

TEST_CASE("aba(q, v, rnea(q, v, a)) == a, fixed and floating base, with an external force and armature") {
  for (const bool floating : {false, true}) {
    CAPTURE(floating);
    const auto loaded = model_from_urdf(test::tree_urdf, floating, Vec3(0, 0, -9.81));
    ModelChanges changes;
    changes.armature = VectorXd::Constant(loaded->nv, 0.05);
    const auto model = with_parameters(*loaded, changes);
    Data data(*model);
    test::Rng rng;
    std::vector<Force> fext(model->n_bodies());
    add_frame_force(*model, model->frame_id("tool"), Force(Vec3(0.3, -1, 2), Vec3(4, 5, -6)), fext.data());
    for (int s = 0; s < 20; ++s) {
      const VectorXd q = rng.configuration(*model), v = rng.normal(model->nv), a = rng.normal(model->nv);
      VectorXd tau(model->nv), a2(model->nv);
      rnea(*model, data, q, v, a, tau, s % 2 ? fext.data() : nullptr);
      aba(*model, data, q, v, tau, a2, s % 2 ? fext.data() : nullptr);
      CHECK(test::relative_error(a2, a) < 1e-11);
    }
  }
}

TEST_CASE("aba: Craig's two-link arm, a = M^-1 (tau - V - G) in closed form") {
  const test::CraigArm arm;
  const auto model = arm.model();
  Data data(*model);
  test::Rng rng;
  for (int s = 0; s < 20; ++s) {
    const VectorXd q = rng.normal(2), v = rng.normal(2), tau = rng.normal(2);
    VectorXd a(2);
    aba(*model, data, q, v, tau, a);
    const Eigen::Vector2d expected = arm.M(q).inverse() * (tau - arm.V(q, v) - arm.G(q));
    CHECK(test::relative_error(a, expected) < 1e-12);
  }
}

TEST_CASE("aba refuses a singular mass matrix, naming the joint") {
  // a massless link whose joint carries nothing
  const std::string urdf = R"(<robot name="r">
    <link name="base"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
    <joint name="moves_nothing" type="revolute"><parent link="base"/><child link="empty"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    <link name="empty"/></robot>)";
  const auto model = model_from_urdf(urdf, false, Vec3(0, 0, -9.81));
  Data data(*model);
  VectorXd a(1);
  CHECK_THROWS_WITH_AS(aba(*model, data, VectorXd::Zero(1), VectorXd::Zero(1), VectorXd::Ones(1), a),
                       doctest::Contains("singular mass matrix at joint 'moves_nothing'"), InvalidArgument);
  // with a rotor inertia the same joint moves: a = tau / armature
  ModelChanges changes;
  changes.armature = VectorXd::Constant(1, 0.5);
  const auto geared = with_parameters(*model, changes);
  aba(*geared, data, VectorXd::Zero(1), VectorXd::Zero(1), VectorXd::Ones(1), a);
  CHECK(a[0] == doctest::Approx(2.0).epsilon(1e-14));
}
