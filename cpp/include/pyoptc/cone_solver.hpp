#pragma once
// The contact problem of one time step at the velocity level (Moreau 1988; Stewart & Trinkle 1996; Jean 1999):
// m contact points with impulses lambda_i (world axes) change their velocities to
//   u = u_free + G lambda        (G = J M^-1 J^T, the Delassus operator; u, lambda in R^3m)
// subject to, per contact i with unit normal n_i, friction coefficient mu_i and normal velocity target b_i
// (position stabilization, restitution: time_stepping.cpp),
//   Signorini:  u_n - b >= 0,  lambda_n >= 0,  (u_n - b) lambda_n = 0,      u_n = n . u_i, lambda_n = n . lambda_i
//   Coulomb:    |lambda_t| <= mu lambda_n (the true cone, not a pyramid), and either u_t = 0 (sticking) or
//               lambda_t = -mu lambda_n u_t / |u_t| (sliding: maximal dissipation).
// Solved by projected Gauss-Seidel (Jean & Moreau 1992; Le Lidec et al., "Contact models in robotics: a
// comparative analysis", IEEE T-RO 2024): contact by contact, the normal impulse projected on lambda_n >= 0,
// then the tangential one by a projected gradient step on the disk of radius mu lambda_n; its fixed points are
// exactly the two laws above. Warm started from the impulses given, and, when they say which contacts stick
// and which are apart (none sliding), from the exact solution of that guess if it satisfies both laws (one
// linear solve, proximal.hpp, the minimum-norm impulses of a redundant set such as a box on its corners: a
// standing robot converges in one sweep). Mathematics only: no robot here.
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "pyoptc/proximal.hpp"
#include "pyoptc/spatial.hpp"

namespace pyoptc {

struct ConeSolverSettings {
  double tolerance = 1e-10;  // [m/s]: stop when a sweep changes no contact velocity by more
  int max_iterations = 500;  // sweeps
};

struct ConeSolverResult {
  int iterations = 0;      // sweeps made (0 when guessed)
  double residual = 0.0;   // the last sweep's largest change of a contact's velocity |G_ii d lambda_i| [m/s]
  bool converged = false;  // guessed, or residual <= tolerance
  bool guessed = false;    // the warm start's stick / apart modes solved the problem exactly
};

// The contacts of one problem: normal n_i (unit), mu_i, b_i [m/s].
struct ConeContact {
  Vec3 normal = Vec3::UnitZ();
  double friction = 0.0, target = 0.0;
};

class ConeSolver {
 public:
  explicit ConeSolver(ConeSolverSettings settings = {}) : settings_(settings) {}
  // lambda (3m): the warm start on entry, the impulses on return; u (3m): u_free + G lambda on return.
  // G (3m, 3m) symmetric positive semi-definite with positive diagonal 3x3 blocks along the normals.
  ConeSolverResult solve(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::VectorXd>& u_free,
                         const std::vector<ConeContact>& contacts, Eigen::Ref<Eigen::VectorXd> lambda,
                         Eigen::Ref<Eigen::VectorXd> u);

 private:
  // Per contact: g_n = n^T G_ii n and g_t, the largest eigenvalue of G_ii on the tangent plane.
  struct Stiffness {
    double normal = 0.0, tangential = 0.0;
  };
  bool solve_guessed_modes(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::VectorXd>& u_free,
                           const std::vector<ConeContact>& contacts, Eigen::Ref<Eigen::VectorXd> lambda);
  ConeSolverSettings settings_;
  std::vector<Stiffness> stiffness_;
  std::vector<int> sticking_;
  Eigen::MatrixXd G_stick_;
  Eigen::VectorXd rhs_, lambda_stick_, u_check_;
  ProximalSolver system_;
};

}  // namespace pyoptc
