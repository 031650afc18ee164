#pragma once
// Operational-space (Cartesian) dynamics of one frame: F = Mx xdd + Vx + Gx (Craig 3rd ed. sec. 6.9;
// Khatib, "A unified approach for motion and force control of robot manipulators: the operational
// space formulation", IEEE J. Robot. Autom. 3(1), 1987).
#include <vector>

#include "pyoptc/coriolis.hpp"
#include "pyoptc/kinematics.hpp"

namespace pyoptc {

struct OperationalSpace {
  Eigen::MatrixXd Mx;      // (m, m) Lambda = (J M^-1 J^T + damping^2 1)^-1
  Eigen::VectorXd Vx;      // (m,)   Jbar^T C(q, v) v - Lambda Jdot_v
  Eigen::VectorXd Gx;      // (m,)   Jbar^T g(q)
  Eigen::MatrixXd J;       // (m, nv) rows of the frame Jacobian
  Eigen::VectorXd Jdot_v;  // (m,)   classical acceleration of the frame at a = 0:  xdd = J a + Jdot_v
  double condition = 0.0;  // condition number of J M^-1 J^T
};

// rows: indices into [vx, vy, vz, wx, wy, wz] (the task coordinates). reference: world_aligned or
// local (both: linear = classical acceleration of the frame origin). Throws InvalidArgument naming
// the frame and the condition number when J M^-1 J^T is singular (condition > max_condition)
// and damping == 0.
void operational_space(const Model& model, Data& data, CoriolisData& cd, const ConstVec& q, const ConstVec& v,
                       int frame, Reference reference, const std::vector<int>& rows, double damping,
                       OperationalSpace& out);

constexpr double max_condition = 1e12;  // = cond(L^-1 J^T)^2 <= 1e6: Lambda still has ~4 correct digits

}  // namespace pyoptc
