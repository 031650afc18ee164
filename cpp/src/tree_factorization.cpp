// M = L^T D L with the tree's sparsity (tree_factorization.hpp).
#include "pyoptc/tree_factorization.hpp"

#include "pyoptc/aba.hpp"
#include "pyoptc/errors.hpp"

namespace pyoptc {

void dof_tree(const Model& model, std::vector<int>& parent, std::vector<int>& body) {
  parent.resize(size_t(model.nv)), body.resize(size_t(model.nv));
  for (int i = 0; i < model.n_bodies(); ++i) {
    const int p = model.parent[i], k0 = model.idx_v[i];
    for (int k = k0; k < k0 + model.nv_joint[i]; ++k) {
      parent[size_t(k)] = k > k0 ? k - 1 : p < 0 ? -1 : model.idx_v[p] + model.nv_joint[p] - 1;
      body[size_t(k)] = i;
    }
  }
}

void factor_ltdl(const Model& model, const std::vector<int>& parent, const std::vector<int>& body,
                 const Eigen::VectorXd& rigid, Eigen::MatrixXd& M) {
  for (int k = model.nv - 1; k >= 0; --k) {
    if (!(M(k, k) > singular_pivot_ratio * rigid[k]))
      throw InvalidArgument("singular mass matrix at joint '" + model.joint_name[size_t(body[size_t(k)])] +
                            "': the inertia it moves vanishes in some direction (a massless subtree, or a "
                            "massless body whose child joint spins about the same axis)");
    // L_ki = M_ki / D_k, then M_ij -= L_ki M_kj for i, j on k's path (j = i or above it)
    for (int i = parent[size_t(k)]; i >= 0; i = parent[size_t(i)]) {
      const double x = M(k, i) / M(k, k);
      for (int j = i; j >= 0; j = parent[size_t(j)]) M(i, j) -= x * M(k, j);
      M(k, i) = x;
    }
  }
}

// (On raw columns: an Eigen expression per column costs more than the few rows it updates; one row, the
// common case of a vector, as scalars.)
void solve_lt(const std::vector<int>& parent, const Eigen::MatrixXd& LD, OutMat W) {
  const long m = W.rows(), stride = W.outerStride();
  double* w = W.data();
  for (int k = int(LD.rows()) - 1; k >= 0; --k) {
    const double* wk = w + k * stride;
    if (m == 1) {
      if (*wk != 0.0)
        for (int i = parent[size_t(k)]; i >= 0; i = parent[size_t(i)]) w[i * stride] -= LD(k, i) * *wk;
      continue;
    }
    for (int i = parent[size_t(k)]; i >= 0; i = parent[size_t(i)]) {
      const double l = LD(k, i);
      double* wi = w + i * stride;
      for (long r = 0; r < m; ++r) wi[r] -= l * wk[r];
    }
  }
}

void solve_l(const std::vector<int>& parent, const Eigen::MatrixXd& LD, OutMat W) {
  const long m = W.rows(), stride = W.outerStride();
  double* w = W.data();
  for (int k = 0; k < int(LD.rows()); ++k) {
    double* wk = w + k * stride;
    if (m == 1) {
      double x = *wk;
      for (int i = parent[size_t(k)]; i >= 0; i = parent[size_t(i)]) x -= LD(k, i) * w[i * stride];
      *wk = x;
      continue;
    }
    for (int i = parent[size_t(k)]; i >= 0; i = parent[size_t(i)]) {
      const double l = LD(k, i);
      const double* wi = w + i * stride;
      for (long r = 0; r < m; ++r) wk[r] -= l * wi[r];
    }
  }
}

void solve_ltdl(const std::vector<int>& parent, const Eigen::MatrixXd& LD, OutMat W) {
  solve_lt(parent, LD, W);
  for (int k = 0; k < int(LD.rows()); ++k) {
    double* wk = W.data() + k * W.outerStride();
    for (long r = 0; r < W.rows(); ++r) wk[r] /= LD(k, k);
  }
  solve_l(parent, LD, W);
}

// On the identity, the first two steps of solve_ltdl leave row k of L^-T nonzero only on the dofs of k's
// subtree, a contiguous range [k, end_k) in depth-first order.
void inverse_ltdl(const Model& model, const std::vector<int>& parent, const std::vector<int>& body,
                  const Eigen::MatrixXd& LD, OutMat Minv) {
  const int n = model.nv;
  set_zero(Minv);
  Minv.diagonal().setOnes();
  const auto end = [&](int k) { const int b = body[size_t(k)]; return model.idx_v[b] + model.subtree_nv[b]; };
  for (int k = n - 1; k >= 0; --k) {
    const int m = end(k) - k;
    for (int i = parent[size_t(k)]; i >= 0; i = parent[size_t(i)]) Minv.col(i).segment(k, m) -= LD(k, i) * Minv.col(k).segment(k, m);
    Minv.col(k).segment(k, m) /= LD(k, k);
  }
  for (int k = 0; k < n; ++k)
    for (int i = parent[size_t(k)]; i >= 0; i = parent[size_t(i)]) Minv.col(k) -= LD(k, i) * Minv.col(i);
}

}  // namespace pyoptc
