// G lambda = -b directly or by the proximal algorithm (proximal.hpp).
#include "pyoptc/proximal.hpp"

#include <algorithm>

namespace pyoptc {

bool ProximalSolver::solve(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::VectorXd>& b,
                           Eigen::VectorXd& lambda, const ProximalSettings& s) {
  const long m = G.rows();
  iterations = 0, residual = 0.0;
  llt_.compute(G);
  regular = llt_.info() == Eigen::Success;
  const auto& L = llt_.matrixLLT();
  for (long k = 0; regular && k < m; ++k) regular = L(k, k) * L(k, k) > regular_pivot_ratio * G(k, k);
  if (regular) {
    lambda = -llt_.solve(b);
    return true;
  }
  // (G + mu 1) lambda_{k+1} = mu lambda_k - b, i.e. lambda_{k+1} = lambda_k - (G + mu 1)^-1 (G lambda_k + b)
  const double mu = s.rho * std::max(G.diagonal().maxCoeff(), 0.0);
  const double b_norm = b.lpNorm<Eigen::Infinity>(), G_norm = G.cwiseAbs().rowwise().sum().maxCoeff();
  lambda.setZero(m);
  if (mu > 0.0) llt_prox_.compute(G + mu * Eigen::MatrixXd::Identity(m, m));
  for (int k = 0; k <= s.max_iterations; ++k) {
    step_.noalias() = G * lambda;
    step_ += b;  // G lambda + b
    residual = step_.lpNorm<Eigen::Infinity>();
    iterations = k;
    if (residual <= s.tolerance * (b_norm + G_norm * lambda.lpNorm<Eigen::Infinity>())) return true;
    if (mu == 0.0 || k == s.max_iterations) break;
    lambda -= llt_prox_.solve(step_);
  }
  return false;
}

}  // namespace pyoptc
