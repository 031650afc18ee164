#pragma once
// Shared helpers of the C++ tests: random states and a small URDF written here.
#include <random>
#include <string>

#include <Eigen/Core>

#include "pyoptc/model.hpp"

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

}  // namespace pyoptc::test
