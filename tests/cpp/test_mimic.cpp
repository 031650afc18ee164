// Mimic joints (mimic.hpp): the model's dynamics are its tree's mapped by G (rnea = G^T rnea_tree,
// crba = G^T M_tree G), aba inverts rnea, and with_mimic refuses cycles and unknown joints.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/aba.hpp"
#include "pyoptc/crba.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/mimic.hpp"
#include "pyoptc/rnea.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;
using Eigen::MatrixXd;
using Eigen::VectorXd;

TEST_CASE("j3 = 2 j2 + 0.1 (a prismatic joint following a revolute one): G^T (tree dynamics) G") {
  const auto tree = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  const auto model = with_mimic(*tree, {{"j3", "j2", 2.0, 0.1}});
  REQUIRE(model->nv == tree->nv - 1);
  const int nv = model->nv;
  MatrixXd G = MatrixXd::Zero(tree->nv, nv);  // tree dofs j1 j2 j3 j4, model dofs j1 j2 j4
  G(0, 0) = 1, G(1, 1) = 1, G(2, 1) = 2, G(3, 2) = 1;
  Data data(*model), tree_data(*tree);
  test::Rng rng;
  const VectorXd q = rng.normal(nv), v = rng.normal(nv), a = rng.normal(nv);
  VectorXd q_tree = G * q;
  q_tree[2] += 0.1;
  VectorXd tau(nv), tau_tree(tree->nv);
  rnea(*model, data, q, v, a, tau);
  rnea(*tree, tree_data, q_tree, G * v, G * a, tau_tree);
  CHECK((tau - G.transpose() * tau_tree).norm() < 1e-12 * tau.norm());
  MatrixXd M(nv, nv), M_tree(tree->nv, tree->nv);
  crba(*model, data, q, M);
  crba(*tree, tree_data, q_tree, M_tree);
  CHECK((M - G.transpose() * M_tree * G).norm() < 1e-12 * M.norm());
  VectorXd back(nv);
  aba(*model, data, q, v, tau, back);
  CHECK((back - a).norm() < 1e-10);
}

TEST_CASE("with_mimic refuses cycles, unknown joints and a zero multiplier") {
  const auto tree = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  CHECK_THROWS_AS(with_mimic(*tree, {{"j2", "j3", 1, 0}, {"j3", "j2", 1, 0}}), ModelError);
  CHECK_THROWS_AS(with_mimic(*tree, {{"j2", "nope", 1, 0}}), ModelError);
  CHECK_THROWS_AS(with_mimic(*tree, {{"j2", "j1", 0.0, 0}}), ModelError);
}
