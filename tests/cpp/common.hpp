#pragma once
// Shared helpers of the C++ tests: random states, a small URDF written here, and Craig's two-link
// planar arm with its equations of motion in closed form (the oracle of several algorithms).
#include <cmath>
#include <memory>
#include <random>
#include <string>

#include <Eigen/Core>

#include "pyoptc/builder.hpp"
#include "pyoptc/contact_dynamics.hpp"
#include "pyoptc/model.hpp"
#include "pyoptc/urdf.hpp"

namespace pyoptc::test {

// A tree with every joint kind: a revolute chain with a general axis, a prismatic joint, a
// branch, a link fixed to its parent (merged) and a tool frame.
inline const std::string tree_urdf = R"(<?xml version="1.0"?>
<robot name="tree">
  <link name="base"><inertial><mass value="3"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3" rpy="0.1 0 0.2"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <link name="l1"><inertial><origin xyz="0.1 0 0.05" rpy="0.3 0.1 0"/><mass value="2"/>
    <inertia ixx="0.02" iyy="0.03" izz="0.025" ixy="0.001" ixz="0" iyz="0.002"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.4 0 0" rpy="0 0.5 0"/><axis xyz="0.3 0.4 0.5"/><limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <link name="l2"><inertial><origin xyz="0.2 0.01 0"/><mass value="1.5"/>
    <inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0.001" iyz="0"/></inertial></link>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.3 0 0"/><axis xyz="1 0 0"/><limit lower="-0.2" upper="0.2" effort="100" velocity="1"/></joint>
  <link name="l3"><inertial><mass value="0.8"/><inertia ixx="0.004" iyy="0.004" izz="0.004" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="fixed_tool" type="fixed"><parent link="l3"/><child link="tool"/><origin xyz="0.05 0 0"/></joint>
  <link name="tool"><inertial><mass value="0.3"/><inertia ixx="0.001" iyy="0.001" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j4" type="continuous"><parent link="l1"/><child link="branch"/>
    <origin xyz="0 0.2 0" rpy="1.2 0 0"/><axis xyz="0 1 0"/></joint>
  <link name="branch"><inertial><origin xyz="0 0.1 0"/><mass value="1"/>
    <inertia ixx="0.01" iyy="0.005" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>)";

struct Rng {
  std::mt19937 engine{12345};
  Eigen::VectorXd normal(int n) {
    std::normal_distribution<double> d;
    Eigen::VectorXd x(n);
    for (int i = 0; i < n; ++i) x[i] = d(engine);
    return x;
  }
  // A configuration: normal joint values, a random unit quaternion for a floating base.
  Eigen::VectorXd configuration(const Model& model) {
    Eigen::VectorXd q = normal(model.nq);
    if (model.floating_base) q.segment<4>(3).normalize();
    return q;
  }
};

// test::tree_urdf with the workspaces of the contact algorithms (a fixture): a floating base under a tilted
// gravity (every component of its wrench excited) unless told otherwise.
struct ContactTree {
  std::shared_ptr<const Model> model;
  Data data;
  ContactData cd;
  Rng rng;
  int n;
  explicit ContactTree(bool floating = true, const Vec3& gravity = Vec3(0.2, -0.1, -9.81))
      : model(model_from_urdf(tree_urdf, floating, gravity)), data(*model), cd(*model), n(model->nv) {}
};

// ||x - y|| / max(1, ||y||), y the reference
inline double relative_error(const Eigen::MatrixXd& x, const Eigen::MatrixXd& y) {
  return (x - y).norm() / std::max(1.0, y.norm());
}

// Craig's two-link planar arm (Introduction to Robotics, 3rd ed., sec. 6.8, eq. 6.58): point masses
// m1, m2 at the distal ends of links l1, l2, joints about z, gravity g along -y, a massless frame
// "tool" at the tip of link 2 (where m2 is). Angles q1, q2 (q2 relative to link 1).
struct CraigArm {
  double l1 = 0.7, l2 = 0.45, m1 = 2.3, m2 = 1.1, g = 9.81;

  std::shared_ptr<const Model> model() const {
    ModelBuilder builder("base");
    LinkSpec link1;
    link1.name = "link1", link1.parent = "base", link1.joint = LinkJoint::revolute, link1.axis = Vec3::UnitZ();
    link1.mass = m1, link1.com = Vec3(l1, 0, 0), link1.effort = 40.0;
    builder.add_link(link1);
    LinkSpec link2 = link1;
    link2.name = "link2", link2.parent = "link1", link2.mass = m2, link2.com = Vec3(l2, 0, 0), link2.effort = 20.0;
    link2.origin = Transform::from_pose(Mat3::Identity(), Vec3(l1, 0, 0));
    builder.add_link(link2);
    LinkSpec tool;
    tool.name = "tool", tool.parent = "link2", tool.joint = LinkJoint::fixed;
    tool.origin = Transform::from_pose(Mat3::Identity(), Vec3(l2, 0, 0));
    builder.add_link(tool);
    return builder.build(false, Vec3(0, -g, 0));
  }
  // M(q) a + V(q, v) + G(q) = tau
  Eigen::Matrix2d M(const Eigen::VectorXd& q) const {
    const double c2 = std::cos(q[1]);
    Eigen::Matrix2d M;
    M(0, 0) = m2 * l2 * l2 + 2 * m2 * l1 * l2 * c2 + (m1 + m2) * l1 * l1;
    M(0, 1) = M(1, 0) = m2 * l2 * l2 + m2 * l1 * l2 * c2;
    M(1, 1) = m2 * l2 * l2;
    return M;
  }
  Eigen::Vector2d V(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const {
    const double s2 = std::sin(q[1]);
    return {-m2 * l1 * l2 * s2 * v[1] * v[1] - 2 * m2 * l1 * l2 * s2 * v[0] * v[1], m2 * l1 * l2 * s2 * v[0] * v[0]};
  }
  Eigen::Vector2d G(const Eigen::VectorXd& q) const {
    const double c1 = std::cos(q[0]), c12 = std::cos(q[0] + q[1]);
    return {m2 * l2 * g * c12 + (m1 + m2) * l1 * g * c1, m2 * l2 * g * c12};
  }
  // The Coriolis matrix of the Christoffel symbols of M: C v = V.
  Eigen::Matrix2d C(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const {
    const double b = m2 * l1 * l2 * std::sin(q[1]);
    Eigen::Matrix2d C;
    C << -b * v[1], -b * (v[0] + v[1]), b * v[0], 0.0;
    return C;
  }
  // The tip (tool origin) in the base plane, its Jacobian d(x, y)/dq and Jdot v.
  Eigen::Vector2d tip(const Eigen::VectorXd& q) const {
    return {l1 * std::cos(q[0]) + l2 * std::cos(q[0] + q[1]), l1 * std::sin(q[0]) + l2 * std::sin(q[0] + q[1])};
  }
  Eigen::Matrix2d J(const Eigen::VectorXd& q) const {
    const double s1 = std::sin(q[0]), c1 = std::cos(q[0]), s12 = std::sin(q[0] + q[1]), c12 = std::cos(q[0] + q[1]);
    Eigen::Matrix2d J;
    J << -l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12;
    return J;
  }
  Eigen::Vector2d Jdot_v(const Eigen::VectorXd& q, const Eigen::VectorXd& v) const {
    const double w1 = v[0], w12 = v[0] + v[1];
    return {-l1 * std::cos(q[0]) * w1 * w1 - l2 * std::cos(q[0] + q[1]) * w12 * w12,
            -l1 * std::sin(q[0]) * w1 * w1 - l2 * std::sin(q[0] + q[1]) * w12 * w12};
  }
  // U = sum m g y (gravity along -y), T = 1/2 v^T M v
  double potential(const Eigen::VectorXd& q) const {
    const double y1 = l1 * std::sin(q[0]);
    return g * (m1 * y1 + m2 * tip(q)[1]);
  }
};

}  // namespace pyoptc::test
