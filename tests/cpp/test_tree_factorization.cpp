// M = L^T D L with the tree's sparsity: the factor reconstructs CRBA's M, the solve applies M^-1.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/contact_dynamics.hpp"
#include "pyoptc/crba.hpp"
#include "pyoptc/tree_factorization.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;

TEST_CASE("tree factorization: L^T D L = M, and solve_ltdl applies M^-1") {
  for (const bool floating : {false, true}) {
    CAPTURE(floating);
    const auto model = model_from_urdf(test::tree_urdf, floating, Vec3(0, 0, -9.81));
    const int n = model->nv;
    Data data(*model);
    ContactData cd(*model);
    test::Rng rng;
    const Eigen::VectorXd q = rng.configuration(*model);
    Eigen::MatrixXd M(n, n);
    crba(*model, data, q, M);
    factor_mass_matrix(*model, data, cd, q);
    Eigen::MatrixXd L = Eigen::MatrixXd::Identity(n, n), D = Eigen::MatrixXd::Zero(n, n);
    for (int k = 0; k < n; ++k) {
      D(k, k) = cd.M(k, k);
      for (int i = cd.dof_parent[size_t(k)]; i >= 0; i = cd.dof_parent[size_t(i)]) L(k, i) = cd.M(k, i);
    }
    CHECK((L.transpose() * D * L - M).norm() < 1e-12 * M.norm());
    Eigen::MatrixXd X = Eigen::MatrixXd::Identity(n, n);  // rows of X replaced by those of M^-1 X
    solve_ltdl(cd.dof_parent, cd.M, X);
    CHECK((X * M - Eigen::MatrixXd::Identity(n, n)).norm() < 1e-10);
  }
}
