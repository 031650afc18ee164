#pragma once
// The bilateral contact system G lambda = -b, G = J M^-1 J^T symmetric positive semi-definite (the Delassus
// operator of held frames, or of sticking contacts): by a Cholesky factor when G is regular, else by
// Pinocchio's proximal algorithm (Carpentier et al., "Proximal and sparse resolution of constrained dynamic
// equations", RSS 2021), which converges to the minimum-norm solution of a redundant set. Linear algebra only.
#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace pyoptc {

// (G + mu 1) lambda_{k+1} = mu lambda_k - b from lambda_0 = 0, mu = rho max diag(G), until
// |G lambda + b| <= tolerance (|b| + |G| |lambda|) (inf-norms). The iterates stay in the range of G, so they
// converge to its minimum-norm solution; a b outside that range (constraints that cannot all hold) never
// meets the tolerance.
struct ProximalSettings {
  double rho = 1e-4;
  double tolerance = 1e-13;
  int max_iterations = 1000;
};

// G is solved directly when every pivot of its Cholesky factor exceeds this of its diagonal entry.
constexpr double regular_pivot_ratio = 1e-10;

class ProximalSolver {
 public:
  // lambda = the solution of G lambda = -b; false when there is none (then residual says how far).
  bool solve(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::VectorXd>& b,
             Eigen::VectorXd& lambda, const ProximalSettings& settings = {});
  int iterations = 0;     // of the last solve (0: G was regular, solved directly)
  double residual = 0.0;  // |G lambda + b| (inf-norm) of the last solve
  bool regular = false;   // whether the last G was solved directly, by its Cholesky factor:
  const Eigen::LLT<Eigen::MatrixXd>& cholesky() const { return llt_; }  // (then G^-1 x = cholesky().solve(x))

 private:
  Eigen::LLT<Eigen::MatrixXd> llt_, llt_prox_;
  Eigen::VectorXd step_;
};

}  // namespace pyoptc
