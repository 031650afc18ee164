#pragma once
// The center-of-mass Jacobian and the centroidal momentum: the robot's total linear momentum and its
// angular momentum about the center of mass, [linear; angular] in world axes (Orin, Goswami and Lee,
// "Centroidal dynamics of a humanoid robot", Autonomous Robots 35, 2013; Pinocchio's ccrba):
//   h_G = A_G(q) v,   dh_G/dt = A_G a + dA_G/dt v.
// The center of mass is center_of_mass's: every link, the ones fixed to the world included.
#include "pyoptc/kinematics.hpp"

namespace pyoptc {

// J_com (3 x nv): d com / dt = J_com v [m/s], world axes, after forward_kinematics (zero for a massless model).
void com_jacobian(const Model& model, Data& data, Eigen::Ref<Eigen::Matrix<double, 3, Eigen::Dynamic>> J);

// A_G (6 x nv), after forward_kinematics: column k the momentum [p; k_G] of the unit velocity v = e_k.
// Uses data.IC (the composite inertias).
void centroidal_momentum_matrix(const Model& model, Data& data, Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> A);

// h_G = A_G v (6), after the second-order forward_kinematics (its velocities).
Vec6 centroidal_momentum(const Model& model, const Data& data);

// dh_G/dt = A_G a + dA_G/dt v (6), after the second-order forward_kinematics (velocities and
// accelerations): the net force on the robot without gravity, its moment about the moving CoM.
// With a = 0 it is the bias dA_G/dt v.
Vec6 centroidal_momentum_rate(const Model& model, const Data& data);

}  // namespace pyoptc
