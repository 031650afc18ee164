#pragma once
// What the robot can touch, for the contact time stepper (time_stepping.hpp): a ContactGeometry turns the
// world placements of the robot's frames into contact points, each with a gap, a normal and a friction
// coefficient. GroundContact is the first one (a sphere at each frame on a flat ground); boxes and meshes
// (through coal, the geometry issue) implement the same interface. Geometry only: no dynamics, no solver.
#include <string>
#include <vector>

#include "pyoptc/data.hpp"

namespace pyoptc {

// A point of a robot body that may touch the environment, at one configuration.
struct ContactPoint {
  Vec3 point = Vec3::Zero();      // world position of the contact point on the body [m]: where the force acts
  Vec3 normal = Vec3::UnitZ();    // unit normal of the environment there, world, pointing into the free space
  double gap = 0.0;               // signed distance along the normal [m]: > 0 apart, < 0 penetrating
  double friction = 0.0;          // Coulomb coefficient mu >= 0
  double restitution = 0.0;       // Newton's coefficient in [0, 1] for an impact
};

// The environment's side of contact. Each contact slot (a column of the results) belongs to one frame, whose
// body carries it. Implementations are immutable and shared between threads.
struct ContactGeometry {
  virtual ~ContactGeometry() = default;
  // The frame of each slot, by name (resolved once per simulation; an unknown name is refused there).
  virtual const std::vector<std::string>& frames() const = 0;
  // The contact point of every slot (frame_ids: the frames() resolved for `model`), after world_placements.
  virtual void points(const Model& model, const Data& data, const std::vector<int>& frame_ids,
                      std::vector<ContactPoint>& out) const = 0;
};

// A sphere of `radius` centred at each frame's origin, against the ground: the half-space z >= height
// (world), normal +z. radius = 0 is a point contact at the frame origin.
struct GroundContact : ContactGeometry {
  std::vector<std::string> frame_names;
  double radius = 0.0, friction = 0.8, restitution = 0.0, height = 0.0;

  // Throws InvalidArgument naming the problem: no frames, a repeated one, a negative or non-finite radius or
  // friction, a restitution outside [0, 1], a non-finite height.
  GroundContact(std::vector<std::string> frames, double radius, double friction, double restitution, double height);
  const std::vector<std::string>& frames() const override { return frame_names; }
  void points(const Model& model, const Data& data, const std::vector<int>& frame_ids,
              std::vector<ContactPoint>& out) const override;
};

// The frames of `geometry` resolved for `model`; throws InvalidArgument naming an unknown frame or one fixed
// to the world (it cannot move, so it cannot touch).
std::vector<int> contact_frame_ids(const Model& model, const ContactGeometry& geometry);

// Largest penetration tolerated at the start of a simulation [m]: deeper is refused (start_below_ground).
constexpr double start_penetration_tolerance = 1e-6;

// Throws InvalidArgument naming the first slot whose gap is below -start_penetration_tolerance at the
// placements in data (after world_placements), with its depth.
void check_start(const Model& model, const Data& data, const ContactGeometry& geometry,
                 const std::vector<int>& frame_ids, std::vector<ContactPoint>& scratch);

}  // namespace pyoptc
