// Building models (builder.hpp): fixed links merged by the parallel-axis theorem, frames, depth-first
// numbering, axes normalized and snapped to +-e_k, continuous limits, the inertia checks (their
// errors, the triangle-inequality warning, the repair), the massless-subtree warning, and every validation
// that throws.
#include <Eigen/Eigenvalues>
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/builder.hpp"
#include "pyoptc/errors.hpp"

using namespace pyoptc;

namespace {

LinkSpec revolute(const std::string& name, const std::string& parent) {
  LinkSpec link;
  link.name = name, link.parent = parent, link.joint = LinkJoint::revolute, link.mass = 1.0;
  link.inertia = 0.01 * Mat3::Identity();
  return link;
}

}  // namespace

TEST_CASE("a fixed link is merged into its parent's body: mass, first moment and inertia by the parallel-axis theorem") {
  ModelBuilder builder("base");
  LinkSpec arm = revolute("arm", "base");
  arm.mass = 2.0, arm.com = Vec3(0.1, 0, 0), arm.inertia = Vec3(0.01, 0.02, 0.02).asDiagonal();
  builder.add_link(arm);
  LinkSpec hand;
  hand.name = "hand", hand.parent = "arm", hand.joint = LinkJoint::fixed, hand.mass = 0.5;
  hand.origin = Transform::from_pose(rotation_from_rpy(Vec3(0, 0, M_PI / 2)), Vec3(0.4, 0, 0));
  hand.com = Vec3(0.05, 0, 0);  // in the hand's frame: along the arm's y axis
  hand.inertia = Vec3(0.001, 0.002, 0.003).asDiagonal();
  builder.add_link(hand);
  const auto model = builder.build(false, Vec3(0, 0, -9.81));
  REQUIRE(model->n_bodies() == 1);
  const Inertia& I = model->I[0];
  CHECK(I.m == doctest::Approx(2.5).epsilon(1e-15));
  const Vec3 c_hand(0.4, 0.05, 0);  // the hand's center of mass in the arm's frame
  CHECK((I.h - (2.0 * Vec3(0.1, 0, 0) + 0.5 * c_hand)).norm() < 1e-15);
  // about the arm's origin: Ic + m (|c|^2 1 - c c^T) per part, the hand's Ic turned by 90 degrees about z
  const auto about_origin = [](double m, const Vec3& c, const Mat3& Ic) {
    return Mat3(Ic + m * (c.squaredNorm() * Mat3::Identity() - c * c.transpose()));
  };
  const Mat3 hand_Ic = Vec3(0.002, 0.001, 0.003).asDiagonal();
  const Mat3 expected = about_origin(2.0, Vec3(0.1, 0, 0), arm.inertia) + about_origin(0.5, c_hand, hand_Ic);
  CHECK((I.Io - expected).norm() < 1e-15);
  // the hand stays a frame on the arm's body, 0.4 m out, turned
  const Frame& frame = model->frames[model->frame_id("hand")];
  CHECK(frame.body == 0);
  CHECK(frame.link_mass == 0.5);
  CHECK((frame.X.r - Vec3(0.4, 0, 0)).norm() < 1e-15);
  CHECK((frame.X.rotation() - rotation_from_rpy(Vec3(0, 0, M_PI / 2))).norm() < 1e-15);
}

TEST_CASE("depth-first numbering, contiguous subtrees, axes normalized and snapped, continuous joints unbounded") {
  ModelBuilder builder("base");
  LinkSpec a = revolute("a", "base"), b = revolute("b", "a"), c = revolute("c", "base"), d = revolute("d", "a");
  a.axis = Vec3(0, 0, 2.0);                   // normalized to e_z
  b.axis = Vec3(-1, 6.123e-17, 0);            // an exporter's -e_x: snapped
  c.axis = Vec3(0, 3, 4), c.joint = LinkJoint::continuous, c.lower = -1, c.upper = 1;
  d.joint = LinkJoint::prismatic, d.axis = Vec3(0, 1e-3, 1);  // not snapped: 1e-3 is not round-off
  for (const LinkSpec& link : {a, b, c, d}) builder.add_link(link);
  const auto model = builder.build(false, Vec3(0, 0, -9.81));
  CHECK(model->body_name == std::vector<std::string>{"a", "b", "d", "c"});  // a's subtree, then c
  CHECK(model->parent == std::vector<int>{-1, 0, 0, -1});
  CHECK(model->subtree_nv == std::vector<int>{3, 1, 1, 1});
  CHECK(model->axis[0] == Vec3::UnitZ());
  CHECK(model->axis[1] == -Vec3::UnitX());
  CHECK(model->axis_index == std::vector<int>{2, 0, -1, -1});
  CHECK((model->axis[3] - Vec3(0, 0.6, 0.8)).norm() < 1e-16);
  CHECK(std::abs(model->axis[2].norm() - 1.0) < 1e-16);
  CHECK(model->S[2].v == model->axis[2]);  // prismatic: a linear column
  CHECK(model->S[3].w == model->axis[3]);
  CHECK(std::isinf(model->lower_position_limit[3]));
  CHECK(std::isinf(model->upper_position_limit[3]));
  CHECK(model->joint_name[0] == "base_to_a");
}

TEST_CASE("rotation_from_rpy is Rz(yaw) Ry(pitch) Rx(roll)") {
  const double r = 0.3, p = -0.7, y = 1.9;
  Mat3 Rx, Ry, Rz;
  Rx << 1, 0, 0, 0, std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r);
  Ry << std::cos(p), 0, std::sin(p), 0, 1, 0, -std::sin(p), 0, std::cos(p);
  Rz << std::cos(y), -std::sin(y), 0, std::sin(y), std::cos(y), 0, 0, 0, 1;
  CHECK((rotation_from_rpy(Vec3(r, p, y)) - Rz * Ry * Rx).norm() < 1e-15);
}

TEST_CASE("checked_inertia: not PSD throws, the triangle inequality warns, repair gives the nearest physical inertia") {
  std::vector<std::string> warnings;
  const Mat3 good = Vec3(1, 2, 2.5).asDiagonal();
  CHECK(checked_inertia("link 'x'", 1.0, Vec3::Zero(), good, false, warnings) == good);
  CHECK(warnings.empty());
  const Mat3 negative = Vec3(1, 2, -0.5).asDiagonal();
  CHECK_THROWS_WITH_AS(checked_inertia("link 'x'", 1.0, Vec3::Zero(), negative, false, warnings),
                       doctest::Contains("link 'x': inertia is not positive semi-definite"), ModelError);
  const Mat3 thin = Vec3(1, 1, 3).asDiagonal();  // 1 + 1 < 3
  CHECK(checked_inertia("link 'x'", 1.0, Vec3::Zero(), thin, false, warnings) == thin);
  REQUIRE(warnings.size() == 1);
  CHECK(warnings[0].find("triangle inequality") != std::string::npos);
  const Mat3 repaired = checked_inertia("link 'x'", 1.0, Vec3::Zero(), thin, true, warnings);
  const Vec3 l = Eigen::SelfAdjointEigenSolver<Mat3>(repaired).eigenvalues();
  CHECK(l[0] + l[1] >= l[2] - 1e-12);  // physical now,
  CHECK((l - Vec3(4.0 / 3, 4.0 / 3, 8.0 / 3)).norm() < 1e-12);  // the projection of (1, 1, 3) on l1 + l2 = l3
  CHECK_THROWS_WITH_AS(checked_inertia("link 'x'", -1.0, Vec3::Zero(), good, false, warnings),
                       doctest::Contains("negative mass"), ModelError);
  Mat3 skewed = good;
  skewed(0, 1) = 0.1;
  CHECK_THROWS_WITH_AS(checked_inertia("link 'x'", 1.0, Vec3::Zero(), skewed, false, warnings),
                       doctest::Contains("not symmetric"), ModelError);
  CHECK_THROWS_WITH_AS(checked_inertia("link 'x'", 1e51, Vec3::Zero(), good, false, warnings),
                       doctest::Contains("beyond 1e50"), ModelError);
}

TEST_CASE("the builder validates at the boundary") {
  ModelBuilder builder("base");
  LinkSpec link = revolute("l1", "base");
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
  SUBCASE("a rotation that is not one") {
    link.origin.E = 2.0 * Mat3::Identity();
    CHECK_THROWS_WITH_AS(builder.add_link(link), doctest::Contains("not orthonormal"), ModelError);
  }
  SUBCASE("negative effort, NaN limit, negative damping") {
    LinkSpec bad = link;
    bad.effort = -1.0;
    CHECK_THROWS_WITH_AS(builder.add_link(bad), doctest::Contains("effort limit must be >= 0"), ModelError);
    bad = link, bad.lower = std::nan("");
    CHECK_THROWS_WITH_AS(builder.add_link(bad), doctest::Contains("position limit is NaN"), ModelError);
    bad = link, bad.damping = -0.1;
    CHECK_THROWS_WITH_AS(builder.add_link(bad), doctest::Contains("damping must be finite and >= 0"), ModelError);
  }
  SUBCASE("gravity beyond 1e50") {
    builder.add_link(link);
    CHECK_THROWS_WITH_AS(builder.build(false, Vec3(0, 0, 1e51)), doctest::Contains("beyond 1e50"), ModelError);
  }
}

TEST_CASE("a joint that moves only massless links is warned about once, at the top of its massless subtree") {
  ModelBuilder builder("base");
  LinkSpec a = revolute("a", "base"), ghost = revolute("ghost", "a"), tip = revolute("tip", "ghost"),
           c = revolute("c", "base");
  ghost.joint_name = "wrist", ghost.mass = 0.0, ghost.inertia = Mat3::Zero();
  tip.joint_name = "finger", tip.mass = 0.0, tip.inertia = Mat3::Zero();
  for (const LinkSpec& link : {a, ghost, tip, c}) builder.add_link(link);
  const auto model = builder.build(false, Vec3(0, 0, -9.81));
  CHECK(massless_subtrees(*model) == std::vector<char>{0, 1, 1, 0});  // a, ghost, tip, c (depth-first)
  int named = 0;
  for (const std::string& w : model->warnings) {
    if (w.rfind(massless_warning_start("wrist"), 0) == 0) {
      ++named;
      CHECK(w.find("('ghost', 'tip')") != std::string::npos);
    }
    CHECK(w.rfind(massless_warning_start("finger"), 0) != 0);  // (below the top: not named again)
  }
  CHECK(named == 1);
  ModelBuilder massive("base");
  for (const LinkSpec& link : {a, c}) massive.add_link(link);
  CHECK(massive.build(false, Vec3(0, 0, -9.81))->warnings.empty());
}
