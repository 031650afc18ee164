#pragma once
#include <string>

#include "pyoptc/data.hpp"
#include "pyoptc/joint.hpp"

namespace pyoptc {

// Xup[i] = XJ(q_i) Xtree[i];  X0[i] = Xup[i] X0[parent]  (world -> body).
void forward_kinematics(const Model& model, Data& data, const ConstVec& q);

// X0[i] = Xup[i] X0[parent] from the Xup an algorithm left in data (forward_kinematics, rnea, aba).
void world_placements(const Model& model, Data& data);

// Pose of frame `frame` in the world (4x4), after forward_kinematics.
Eigen::Matrix4d frame_pose(const Model& model, const Data& data, int frame);

enum class Reference { world_aligned, local, world };

// Frame Jacobian (6 x nv, rows [linear; angular]) after forward_kinematics.
//   world_aligned: velocity of the frame origin and angular velocity, world axes;
//   local: the same in the frame's axes; world: spatial velocity at the world origin.
void frame_jacobian(const Model& model, const Data& data, int frame, Reference reference,
                    Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J);

// Center of mass of all links in the world [m], after forward_kinematics.
Vec3 center_of_mass(const Model& model, const Data& data);

}  // namespace pyoptc
