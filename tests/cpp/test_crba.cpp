// The mass matrix (crba.hpp): rnea's columns, Craig's closed form, the armature on the diagonal, the
// plane-rotation carry against the general one, and the subtree bounds aba's singularity test uses.
#include <cmath>

#include <Eigen/Cholesky>
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/crba.hpp"
#include "pyoptc/rnea.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;
using test::relative_error;

TEST_CASE("crba: Craig's two-link arm, M(q) in closed form; the armature adds to the diagonal only") {
  const test::CraigArm arm;
  const auto model = arm.model();
  ModelChanges changes;
  changes.armature = Eigen::Vector2d(0.3, 0.07);
  const auto geared = with_parameters(*model, changes);
  Data data(*model);
  test::Rng rng;
  for (int s = 0; s < 20; ++s) {
    const Eigen::VectorXd q = rng.normal(2);
    Eigen::MatrixXd M(2, 2), M_geared(2, 2);
    crba(*model, data, q, M);
    CHECK(relative_error(M, arm.M(q)) < 1e-13);
    crba(*geared, data, q, M_geared);
    CHECK(relative_error(M_geared, arm.M(q) + Eigen::Matrix2d(Eigen::Vector2d(0.3, 0.07).asDiagonal())) < 1e-13);
  }
}

TEST_CASE("M from crba equals rnea column by column: M e_j = rnea(q, 0, e_j) - g(q)") {
  for (const bool floating : {false, true}) {
    CAPTURE(floating);
    const auto model = model_from_urdf(test::tree_urdf, floating, Vec3(0.3, -0.2, -9.81));
    Data data(*model);
    test::Rng rng;
    const int nv = model->nv;
    for (int s = 0; s < 10; ++s) {
      const Eigen::VectorXd q = rng.configuration(*model);
      Eigen::MatrixXd M(nv, nv), M_rnea(nv, nv);
      crba(*model, data, q, M);
      Eigen::VectorXd g(nv), column(nv);
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(nv);
      rnea(*model, data, q, zero, zero, g);
      for (int j = 0; j < nv; ++j) {
        rnea(*model, data, q, zero, Eigen::VectorXd::Unit(nv, j), column);
        M_rnea.col(j) = column - g;
      }
      CHECK(relative_error(M, M_rnea) < 1e-12);
      CHECK((M - M.transpose()).norm() == 0.0);
      CHECK(Eigen::LLT<Eigen::MatrixXd>(M).info() == Eigen::Success);
    }
  }
}

// Revolute joints about x, y and z without a tree rotation (Model::rotation_axis, crba's plane
// rotation carry), beside ones with a tree rotation and a branch.
const std::string axes_urdf = R"(<?xml version="1.0"?>
<robot name="axes">
  <link name="base"><inertial><mass value="3"/><inertia ixx="0.1" iyy="0.2" izz="0.3" ixy="0.01" ixz="0" iyz="0"/></inertial></link>
  <joint name="jz" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <link name="a"><inertial><origin xyz="0.1 0.02 0.05" rpy="0.3 0.1 0"/><mass value="2"/>
    <inertia ixx="0.02" iyy="0.03" izz="0.04" ixy="0.001" ixz="0.002" iyz="0.003"/></inertial></link>
  <joint name="jy" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.4 0.1 0"/><axis xyz="0 -1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <link name="b"><inertial><origin xyz="0.2 -0.03 0.01" rpy="0 0.4 0.2"/><mass value="1.5"/>
    <inertia ixx="0.01" iyy="0.02" izz="0.025" ixy="0.002" ixz="0.001" iyz="0.001"/></inertial></link>
  <joint name="jx" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.3 0 0.05"/><axis xyz="1 0 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <link name="c"><inertial><origin xyz="0.05 0.1 0"/><mass value="1"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="jr" type="revolute"><parent link="c"/><child link="d"/><origin xyz="0 0.2 0" rpy="0.7 -0.2 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <link name="d"><inertial><origin xyz="0 0.1 0.02"/><mass value="0.5"/>
    <inertia ixx="0.004" iyy="0.003" izz="0.002" ixy="0" ixz="0.0005" iyz="0"/></inertial></link>
  <joint name="jb" type="revolute"><parent link="a"/><child link="e"/><origin xyz="-0.2 0 0.1"/><axis xyz="-1 0 6.123e-17"/>
    <limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <link name="e"><inertial><origin xyz="-0.1 0 0.03"/><mass value="0.8"/>
    <inertia ixx="0.003" iyy="0.004" izz="0.005" ixy="0" ixz="0" iyz="0.0002"/></inertial></link>
</robot>)";

// jy and jb turn about -e_k (jb's axis as exporters write it: -1 0 6.123e-17, round-off snapped)
TEST_CASE("crba's plane-rotation carry (rotation_axis) equals the general carry and rnea's columns") {
  for (const bool floating : {false, true}) {
    CAPTURE(floating);
    const auto model = model_from_urdf(axes_urdf, floating, Vec3(0, 0, -9.81));
    int about_axis = 0;
    for (const int k : model->rotation_axis) about_axis += k >= 0;
    CHECK(about_axis == 4);  // jz, jy, jx, jb; jr has a tree rotation, the free-flyer is not revolute
    CHECK(model->axis[model->frames[model->frame_index.at("e")].body] == Vec3(-1, 0, 0));
    Model general = *model;  // Rodrigues' formula for every XJ, the general carry for every body
    general.rotation_axis.assign(general.rotation_axis.size(), -1);
    general.axis_index.assign(general.axis_index.size(), -1);
    Data data(*model);
    test::Rng rng;
    const int nv = model->nv;
    for (int s = 0; s < 10; ++s) {
      const Eigen::VectorXd q = rng.configuration(*model), zero = Eigen::VectorXd::Zero(nv);
      Eigen::MatrixXd M(nv, nv), M_general(nv, nv), M_rnea(nv, nv);
      Eigen::VectorXd g(nv), column(nv);
      crba(*model, data, q, M);
      crba(general, data, q, M_general);
      rnea(*model, data, q, zero, zero, g);
      for (int j = 0; j < nv; ++j) {
        rnea(*model, data, q, zero, Eigen::VectorXd::Unit(nv, j), column);
        M_rnea.col(j) = column - g;
      }
      CHECK(relative_error(M, M_general) < 1e-15);
      CHECK(relative_error(M, M_rnea) < 1e-12);
    }
  }
}

TEST_CASE("SubtreeExtent::bound is above S_k^T IC S_k = M_kk - armature_k (crba) at every q, prismatic slides included") {
  for (const bool floating : {false, true}) {
    CAPTURE(floating);
    const auto model = model_from_urdf(test::tree_urdf, floating, Vec3(0, 0, -9.81));
    Data data(*model);
    test::Rng rng;
    const int nb = model->n_bodies();
    for (int s = 0; s < 200; ++s) {
      Eigen::VectorXd q = rng.configuration(*model);
      q += (s % 2 ? 10.0 : 0.0) * Eigen::VectorXd::Ones(model->nq);  // far outside the limits, too
      if (floating) q.segment<4>(3).normalize();
      Eigen::MatrixXd M(model->nv, model->nv);
      crba(*model, data, q, M);
      for (int i = 0; i < nb; ++i) {
        double slide = 0.0;  // sum of |q| of the prismatic joints strictly below i
        for (int b = i + 1; b < nb; ++b)
          if (model->idx_v[b] < model->idx_v[i] + model->subtree_nv[i] && model->joint_type[b] == JointType::prismatic)
            slide += std::abs(q[model->idx_q[b]]);
        for (int k = model->idx_v[i]; k < model->idx_v[i] + model->nv_joint[i]; ++k) {
          CAPTURE(k);
          CHECK(M(k, k) - model->armature[k] <= model->subtree_extent[i].bound(model->S[k], slide));
          CHECK(M(k, k) - model->armature[k] > 0.0);
        }
      }
    }
  }
}
