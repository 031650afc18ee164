// Projected Gauss-Seidel on the velocity-level contact problem with the Coulomb cone (cone_solver.hpp).
#include "pyoptc/cone_solver.hpp"

#include <algorithm>
#include <cmath>

namespace pyoptc {
namespace {

// An orthonormal basis (t1, t2) of the plane orthogonal to the unit vector n.
void tangent_basis(const Vec3& n, Vec3& t1, Vec3& t2) {
  t1 = (std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
  t2 = n.cross(t1);
}

// The largest eigenvalue of the tangential 2x2 block T^T G_ii T, T = [t1 t2]: the step 1 / g_t of the projected
// gradient on lambda_t is then a descent step for the contact's own quadratic.
double tangential_stiffness(const Mat3& Gii, const Vec3& n) {
  Vec3 t1, t2;
  tangent_basis(n, t1, t2);
  const double a = t1.dot(Gii * t1), c = t2.dot(Gii * t2), b = t1.dot(Gii * t2);
  return 0.5 * (a + c) + std::sqrt(0.25 * (a - c) * (a - c) + b * b);
}

constexpr double inside_cone = 1.0 - 1e-9;  // |lambda_t| below this of mu lambda_n: sticking, not sliding
// A redundant sticking set (a box on its corners) is solved in a few proximal iterations when its targets are
// consistent; when they are not, the guess is dropped after these many.
constexpr ProximalSettings guess_settings{1e-4, 1e-13, 100};

}  // namespace

// The warm start's modes: apart (lambda = 0) or sticking (strictly inside the cone); then the sticking
// contacts' velocities u_i = b_i n_i solved exactly, and accepted if every impulse is in its cone and every
// apart contact has u_n >= b. False (lambda untouched) for any other warm start.
bool ConeSolver::solve_guessed_modes(const Eigen::Ref<const Eigen::MatrixXd>& G,
                                     const Eigen::Ref<const Eigen::VectorXd>& u_free,
                                     const std::vector<ConeContact>& contacts, Eigen::Ref<Eigen::VectorXd> lambda) {
  const int m = int(contacts.size());
  sticking_.clear();
  for (int i = 0; i < m; ++i) {
    const ConeContact& c = contacts[size_t(i)];
    const Vec3 li = lambda.segment<3>(3 * i);
    const double ln = c.normal.dot(li);
    if (li.isZero(0.0)) continue;  // apart
    if (!(ln > 0.0) || c.friction == 0.0 || !((li - ln * c.normal).norm() < inside_cone * c.friction * ln)) return false;
    sticking_.push_back(i);
  }
  const int s = int(sticking_.size());
  if (s == 0) return false;
  rhs_.resize(3 * s);  // G_SS lambda_S = -(u_free_S - b_S n_S)
  for (int a = 0; a < s; ++a) {
    const int i = sticking_[size_t(a)];
    rhs_.segment<3>(3 * a) = u_free.segment<3>(3 * i) - contacts[size_t(i)].target * contacts[size_t(i)].normal;
  }
  if (s < m) {  // the sticking contacts' rows and columns of G
    G_stick_.resize(3 * s, 3 * s);
    for (int a = 0; a < s; ++a)
      for (int b = 0; b < s; ++b)
        G_stick_.block<3, 3>(3 * a, 3 * b) = G.block<3, 3>(3 * sticking_[size_t(a)], 3 * sticking_[size_t(b)]);
  }
  if (!system_.solve(s < m ? Eigen::Ref<const Eigen::MatrixXd>(G_stick_) : G, rhs_, lambda_stick_, guess_settings)) return false;
  for (int a = 0; a < s; ++a) {
    const ConeContact& c = contacts[size_t(sticking_[size_t(a)])];
    const Vec3 li = lambda_stick_.segment<3>(3 * a);
    const double ln = c.normal.dot(li);
    if (!(ln > 0.0) || !((li - ln * c.normal).norm() <= c.friction * ln)) return false;
  }
  u_check_ = u_free;
  for (int a = 0; a < s; ++a) u_check_.noalias() += G.middleCols<3>(3 * sticking_[size_t(a)]) * lambda_stick_.segment<3>(3 * a);
  for (int i = 0, a = 0; i < m; ++i) {
    if (a < s && sticking_[size_t(a)] == i) {
      ++a;
      continue;
    }
    const ConeContact& c = contacts[size_t(i)];
    if (!(c.normal.dot(u_check_.segment<3>(3 * i)) - c.target >= -settings_.tolerance)) return false;
  }
  lambda.setZero();
  for (int a = 0; a < s; ++a) lambda.segment<3>(3 * sticking_[size_t(a)]) = lambda_stick_.segment<3>(3 * a);
  return true;
}

ConeSolverResult ConeSolver::solve(const Eigen::Ref<const Eigen::MatrixXd>& G,
                                   const Eigen::Ref<const Eigen::VectorXd>& u_free,
                                   const std::vector<ConeContact>& contacts, Eigen::Ref<Eigen::VectorXd> lambda,
                                   Eigen::Ref<Eigen::VectorXd> u) {
  const int m = int(contacts.size());
  assert(G.rows() == 3 * m && G.cols() == 3 * m && u_free.size() == 3 * m && lambda.size() == 3 * m && u.size() == 3 * m);
  stiffness_.resize(size_t(m));
  for (int i = 0; i < m; ++i) {
    const Mat3 Gii = G.block<3, 3>(3 * i, 3 * i);
    const Vec3& n = contacts[size_t(i)].normal;
    stiffness_[size_t(i)] = {n.dot(Gii * n), tangential_stiffness(Gii, n)};
  }
  ConeSolverResult result;
  result.guessed = solve_guessed_modes(G, u_free, contacts, lambda);
  u = u_free;
  u.noalias() += G * lambda;
  result.converged = result.guessed;  // (both laws hold: no sweep needed)
  while (!result.converged && result.iterations < settings_.max_iterations) {
    ++result.iterations;
    double change = 0.0;
    for (int i = 0; i < m; ++i) {
      const ConeContact& c = contacts[size_t(i)];
      const Vec3& n = c.normal;
      const Stiffness& k = stiffness_[size_t(i)];
      const Vec3 before = lambda.segment<3>(3 * i);
      Vec3 ui = u.segment<3>(3 * i);
      // normal: lambda_n <- max(0, lambda_n - (u_n - b) / g_n)
      const double ln = n.dot(before), ln_new = std::max(0.0, ln - (n.dot(ui) - c.target) / k.normal);
      ui += G.block<3, 3>(3 * i, 3 * i) * ((ln_new - ln) * n);
      // tangent: lambda_t <- proj_{|.| <= mu lambda_n} (lambda_t - u_t / g_t)
      Vec3 lt = Vec3::Zero();
      if (c.friction > 0.0 && ln_new > 0.0) {
        lt = before - ln * n - (ui - n.dot(ui) * n) / k.tangential;
        const double norm = lt.norm(), cap = c.friction * ln_new;
        if (norm > cap) lt *= cap / norm;
      }
      const Vec3 delta = ln_new * n + lt - before;
      if (delta.isZero(0.0)) continue;
      lambda.segment<3>(3 * i) += delta;
      u.noalias() += G.middleCols<3>(3 * i) * delta;
      change = std::max(change, (G.block<3, 3>(3 * i, 3 * i) * delta).lpNorm<Eigen::Infinity>());
    }
    result.residual = change;
    result.converged = change <= settings_.tolerance;
  }
  return result;
}

}  // namespace pyoptc
