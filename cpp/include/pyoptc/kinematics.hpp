#pragma once
#include <string>

#include "pyoptc/data.hpp"
#include "pyoptc/joint.hpp"

namespace pyoptc {

// Xup[i] = XJ(q_i) Xtree[i];  X0[i] = Xup[i] X0[parent]  (world -> body).
void forward_kinematics(const Model& model, Data& data, const ConstVec& q);

// Second order: also the spatial velocity and acceleration of every body, body coordinates, gravity
// not included (Featherstone 2008, eq. 5.7-5.8; S is constant in the body frame):
//   v_i = Xup v_p + S qd,   a_i = Xup a_p + S qdd + v_i x (S qd)   (data.v, data.a)
void forward_kinematics(const Model& model, Data& data, const ConstVec& q, const ConstVec& v, const ConstVec& a);

// X0[i] = Xup[i] X0[parent] from the Xup an algorithm left in data (forward_kinematics, rnea, aba).
void world_placements(const Model& model, Data& data);

// Pose of frame `frame` in the world (4x4), after forward_kinematics.
Eigen::Matrix4d frame_pose(const Model& model, const Data& data, int frame);

// world_aligned: Pinocchio's LOCAL_WORLD_ALIGNED (at the frame origin, world axes); local: LOCAL (at the
// frame origin, frame axes); world: WORLD (at the world origin, world axes).
enum class Reference { world_aligned, local, world };

// Frame Jacobian (6 x nv, rows [linear; angular]) after forward_kinematics.
//   world_aligned: velocity of the frame origin and angular velocity, world axes;
//   local: the same in the frame's axes; world: spatial velocity at the world origin.
void frame_jacobian(const Model& model, Data& data, int frame, Reference reference,
                    Eigen::Ref<Eigen::Matrix<double, 6, Eigen::Dynamic>> J);

// Spatial velocity [linear; angular] of a frame (the body's, seen at the frame), after the second-order
// forward_kinematics: local: velocity of the frame origin and angular velocity, frame axes;
// world_aligned: the same in world axes; world: the spatial velocity at the world origin.
Vec6 frame_velocity(const Model& model, const Data& data, int frame, Reference reference);

// Spatial acceleration [linear; angular] of a frame in the same references, after the second-order
// forward_kinematics; classical: the linear part plus w x v in that reference (for local and
// world_aligned, the acceleration of the frame origin: d/dt of its velocity in the world).
Vec6 frame_acceleration(const Model& model, const Data& data, int frame, Reference reference, bool classical);

// Center of mass of all links in the world [m], after forward_kinematics.
Vec3 center_of_mass(const Model& model, const Data& data);

}  // namespace pyoptc
