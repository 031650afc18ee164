// The immutable model (model.hpp): copies with changed parameters (with_parameters) and their checks,
// frame lookup, total mass, and the derived fields the recursions' shortcuts read.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;
using Eigen::VectorXd;

TEST_CASE("with_parameters: a copy with the changes, the original untouched, a floating base's 6 coordinates kept") {
  const auto model = model_from_urdf(test::tree_urdf, true, Vec3(0, 0, -9.81));
  const int nv = model->nv, nq = model->nq;
  ModelChanges changes;
  changes.gravity = Vec3(0, 0, -1.62);
  changes.damping = VectorXd::Constant(nv, 0.5);
  changes.armature = VectorXd::Constant(nv, 0.1);
  changes.joint_friction = true;
  changes.coulomb_smoothing = 0.01;
  changes.effort_limit = VectorXd::Constant(nv, 9.0);
  changes.upper_position_limit = VectorXd::Constant(nq, 0.5);
  changes.passive_joints = std::vector<std::string>{"j2"};
  const auto copy = with_parameters(*model, changes);
  CHECK(copy->gravity == Vec3(0, 0, -1.62));
  CHECK(model->gravity == Vec3(0, 0, -9.81));
  CHECK(copy->damping.head<6>().norm() == 0.0);  // the free-flyer has no motor
  CHECK(copy->damping.tail(nv - 6) == VectorXd::Constant(nv - 6, 0.5));
  CHECK(copy->armature.head<6>().norm() == 0.0);
  CHECK(model->damping.norm() == 0.0);
  CHECK(copy->joint_friction);
  CHECK(!model->joint_friction);
  CHECK(copy->coulomb_smoothing == 0.01);
  CHECK(std::isinf(copy->effort_limit[0]));  // the base's limits are its own
  CHECK(copy->effort_limit[6] == 9.0);
  CHECK(copy->upper_position_limit[3] == 1.0);  // a quaternion coordinate
  CHECK(copy->upper_position_limit[7] == 0.5);
  CHECK(copy->limits_source == "copy_with");
  CHECK(!copy->actuated[7]);  // j2
  CHECK(copy->actuated[6]);
  CHECK(!copy->actuated.head<6>().any());  // (nor is a floating base)
  // the tree itself is shared by value: same bodies and inertias
  CHECK(copy->parent == model->parent);
  CHECK(copy->I[2].Io == model->I[2].Io);
}

TEST_CASE("with_parameters refuses bad values, naming them") {
  const auto model = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  const auto refuses = [&](const ModelChanges& changes, const char* words) {
    CHECK_THROWS_WITH_AS(with_parameters(*model, changes), doctest::Contains(words), InvalidArgument);
  };
  ModelChanges c;
  c.damping = VectorXd::Ones(3);
  refuses(c, "damping has 3 entries, expected nv = 4");
  c = {}, c.friction = -VectorXd::Ones(4);
  refuses(c, "friction must be finite and >= 0");
  c = {}, c.armature = VectorXd::Constant(4, std::nan(""));
  refuses(c, "armature must be finite");
  c = {}, c.gravity = Vec3(0, 0, 1e60);
  refuses(c, "gravity must be finite");
  c = {}, c.coulomb_smoothing = -1.0;
  refuses(c, "coulomb_smoothing");
  c = {}, c.velocity_limit = VectorXd::Constant(4, std::nan(""));
  refuses(c, "velocity_limit contains NaN");
  c = {}, c.effort_limit = -VectorXd::Ones(4);
  refuses(c, "effort_limit must be >= 0");
  c = {}, c.lower_position_limit = VectorXd::Constant(4, 5.0);
  refuses(c, "joint 'j1': lower position limit");
  c = {}, c.passive_joints = std::vector<std::string>{"j9"};
  refuses(c, "passive joint 'j9' is not a movable joint of the model (joints: j1, j2, j3, j4)");
}

TEST_CASE("frame_id, total_mass, coordinate_axis and the derived fields") {
  const auto model = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  CHECK(model->frames[model->frame_id("branch")].name == "branch");
  CHECK(!model->underactuated());
  ModelChanges passive;
  passive.passive_joints = std::vector<std::string>{"j4"};
  CHECK(with_parameters(*model, passive)->underactuated());
  CHECK_THROWS_WITH_AS(model->frame_id("nope"), doctest::Contains("unknown frame 'nope'"), InvalidArgument);
  CHECK(model->total_mass() == doctest::Approx(8.6).epsilon(1e-15));
  CHECK(coordinate_axis(Vec3(0, -1, 0)) == 1);
  CHECK(coordinate_axis(Vec3(0, 0, 1)) == 2);
  CHECK(coordinate_axis(Vec3(0.6, 0.8, 0)) == -1);
  // S_unit: S = sign e_k found in the [w; v] order; rotation_axis only without a tree rotation
  for (int k = 0; k < model->nv; ++k) {
    const UnitColumn u = model->S_unit[k];
    if (u.e < 0) continue;
    Vec6 s;
    s << model->S[k].w, model->S[k].v;
    CHECK(s == u.sign * Vec6::Unit(u.e));
  }
  CHECK(model->S_unit[1].e == -1);  // j2's general axis
  CHECK(model->S_unit[2].e == 3);   // j3: prismatic along x, the linear part
  for (int i = 0; i < model->n_bodies(); ++i)
    CHECK((model->rotation_axis[i] >= 0) == (model->joint_type[i] == JointType::revolute && model->axis_index[i] >= 0 &&
                                             model->Xtree[i].E == Mat3::Identity()));
  // subtree extents: masses sum over the subtree
  CHECK(model->subtree_extent[0].mass == doctest::Approx(2 + 1.5 + 0.8 + 0.3 + 1).epsilon(1e-15));
  CHECK(model->subtree_extent[1].mass == doctest::Approx(1.5 + 0.8 + 0.3).epsilon(1e-15));
}
