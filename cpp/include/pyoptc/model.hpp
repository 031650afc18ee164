#pragma once
// The kinematic-tree model: immutable once built (see builder.hpp), shared freely between threads.
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "pyoptc/spatial.hpp"

namespace pyoptc {

// revolute, prismatic: 1 coordinate; free_flyer (the floating base): q [x y z qx qy qz qw], v [linear;
// angular] in the body frame; spherical (ball): q the unit quaternion [qx qy qz qw] of the body in the
// joint frame, v its angular velocity in the body frame.
enum class JointType { revolute, prismatic, free_flyer, spherical };

// q and v coordinates of a joint type.
inline int joint_nq(JointType t) { return t == JointType::free_flyer ? 7 : t == JointType::spherical ? 4 : 1; }
inline int joint_nv(JointType t) { return t == JointType::free_flyer ? 6 : t == JointType::spherical ? 3 : 1; }

// A named frame: one per URDF link, rigidly attached to a body.
struct Frame {
  std::string name;
  int body = -1;          // moving body it is attached to; -1: the fixed root (world)
  Transform X;            // body frame -> this frame
  double link_mass = 0.;  // mass of this URDF link alone [kg]
};

// A mimic joint (URDF <mimic>): joint `joint` follows `mimicked`, q = multiplier q_mimicked + offset.
struct MimicJoint {
  std::string joint, mimicked;
  double multiplier = 1.0, offset = 0.0;
};

// Bounds, over every q, of body i's subtree about i's origin (set_derived_fields): mass [kg],
// sum of tr(Io_b) [kg m^2], and a radius [m] that every centre of mass of the subtree stays within
// once `slide`, the sum of |q_j| of the subtree's prismatic joints, is added to it.
struct SubtreeExtent {
  double mass = 0.0, trace = 0.0, radius = 0.0;
  // An upper bound of S^T IC S, IC the subtree's composite inertia about i's origin, for a
  // unit-length S (pure rotation or translation, as every column of Model::S). A body b of the
  // subtree at distance rho_b <= radius + slide from i's origin has a moment of inertia about any
  // axis through it of at most tr(Io_b) + m_b rho_b^2 (parallel axes; Ic_b <= tr(Ic_b) <= tr(Io_b)),
  // and S^T IC S <= 2 (|S.w|^2 W + |S.v|^2 m) for IC positive semi-definite (Cauchy-Schwarz).
  double bound(const Motion& S, double slide) const {
    const double r = radius + slide;
    return 2.0 * (S.w.squaredNorm() * (trace + mass * r * r) + S.v.squaredNorm() * mass);
  }
};

// k when the unit axis u is +e_k or -e_k exactly, else -1.
inline int coordinate_axis(const Vec3& u) {
  for (int k = 0; k < 3; ++k)
    if (u.cwiseAbs() == Vec3::Unit(k)) return k;
  return -1;
}

// Bodies are numbered in depth-first order, so parent[i] < i. Fixed joints are merged:
// a body is a movable joint's child link plus every link fixed to it.
struct Model {
  int nq = 0, nv = 0;
  bool floating_base = false;
  Vec3 gravity{0.0, 0.0, -9.81};  // [m/s^2], world frame

  // per body i (n_bodies of them)
  std::vector<int> parent;          // parent body, -1 for the root (world)
  std::vector<JointType> joint_type;
  std::vector<std::string> joint_name, body_name;
  std::vector<Vec3> axis;           // unit joint axis in the body frame (1-dof joints)
  std::vector<int> axis_index;      // k when axis is +-e_k (cheaper XJ, coordinate_axis); else -1
  std::vector<Transform> Xtree;     // parent body frame -> joint frame at q = 0
  std::vector<Inertia> I;           // body inertia (fixed children merged), body frame
  std::vector<int> idx_q, idx_v, nv_joint;
  std::vector<int> subtree_nv;      // dofs of body i and its descendants: v[idx_v[i] .. + subtree_nv[i])
  // Derived from the fields above (set_derived_fields), for the recursions' shortcuts:
  std::vector<SubtreeExtent> subtree_extent;
  // k when Xup(q).E is a rotation about coordinate axis k for every q (a revolute joint along +-e_k
  // whose tree rotation Xtree.E is exactly the identity); else -1. The angle about +e_k is axis[k] q.
  std::vector<int> rotation_axis;
  std::vector<int> quaternion_q;    // where each unit quaternion starts in q (free flyer, spherical joints)

  // per velocity coordinate k (nv of them): column of the motion subspace S, body frame
  std::vector<Motion> S;
  std::vector<UnitColumn> S_unit;   // S_k = sign e_k as unit_column finds it (derived)

  Inertia root_inertia;             // links fixed to the world (fixed base only)
  std::vector<Frame> frames;
  std::unordered_map<std::string, int> frame_index;

  // limits (nq / nv); +-inf where there is none
  Eigen::VectorXd lower_position_limit, upper_position_limit;
  Eigen::VectorXd velocity_limit, effort_limit;

  // Actuation (nv): false for a passive joint (no motor: its generalized force is always 0) and
  // for the 6 coordinates of a floating base.
  Eigen::Matrix<bool, Eigen::Dynamic, 1> actuated;
  // Where the limits were given, for messages: "URDF" (<limit> attributes), "ModelBuilder"
  // (add_link arguments) or "copy_with".
  std::string limits_source = "ModelBuilder";
  bool underactuated() const { return !actuated.all(); }

  // Joint friction and rotor inertia (nv): tau = M a + h + b v + c sign(v) + armature a.
  Eigen::VectorXd damping, friction;  // viscous b [N m s/rad], Coulomb c [N m] (URDF <dynamics>)
  Eigen::VectorXd armature;           // reflected rotor inertia [kg m^2], added to M's diagonal
  bool joint_friction = false;        // apply damping and friction in the dynamics
  double coulomb_smoothing = 0.0;     // eps > 0: c tanh(v / eps) instead of c sign(v) [rad/s]

  std::vector<std::string> warnings;  // doubtful but usable input found while building

  // Mimic joints (mimic.hpp): a joint that copies another, q_m = multiplier q_j + offset. Set (tree
  // non-null) only on a model that has some: its coordinates q, v (nq, nv) are the independent ones and
  // its per-body fields are those of `tree`, the same tree with every joint its own coordinate:
  //   q_tree = mimic_offset + diag(mimic_multiplier_q) q[mimic_source_q],  v_tree = G v, G_kr = multiplier
  // for r = mimic_source_v[k]. The algorithms expand their arguments, run on the tree, and map back.
  std::shared_ptr<const Model> tree;
  std::vector<MimicJoint> mimic;                 // as given (joint names), for with_mimic and the state
  std::vector<int> mimic_source_q, mimic_source_v;   // per tree coordinate: the independent one it follows
  std::vector<double> mimic_multiplier_q, mimic_multiplier_v;
  Eigen::VectorXd mimic_offset;                  // per tree q coordinate (0 but on mimic joints)
  std::vector<int> independent_q, independent_v; // per independent coordinate: its tree coordinate
  std::vector<int> independent_body;             // the bodies whose joints are independent

  int n_bodies() const { return static_cast<int>(parent.size()); }
  // The name of the joint that velocity coordinate k (of this model's v) belongs to.
  const std::string& dof_joint_name(int k) const;
  // The model the algorithms run on: the tree of a model with mimic joints, else the model itself.
  const Model& kinematic_tree() const { return tree ? *tree : *this; }
  // Index of a frame by name; throws InvalidArgument naming it when unknown.
  int frame_id(const std::string& name) const;
  double total_mass() const;
};

// Fills the derived fields (subtree_extent, rotation_axis, S_unit, quaternion_q) from the others. The extents'
// radius grows by |Xtree.r| per joint (a revolute or free joint's translation is fixed; a prismatic
// one's adds |q|, counted in the slide).
void set_derived_fields(Model& model);

// Masses [kg], lengths [m], inertias [kg m^2], gravity and joint parameters beyond 1e50 describe
// no robot; refusing them keeps every product of the recursions (m |r|^2 |v|^2 summed over the
// tree) far below the double range (1.8e308), so that a model never gives inf or NaN dynamics.
constexpr double max_magnitude = 1e50;

// Parameters that may differ in a copy of an immutable model (with_parameters); unset ones
// keep the model's value.
struct ModelChanges {
  std::optional<Vec3> gravity;                             // [m/s^2], finite, |g_k| <= 1e50
  std::optional<Eigen::VectorXd> damping, friction, armature;  // (nv,), in [0, 1e50]
  std::optional<bool> joint_friction;                      // apply damping and friction in rnea/aba
  std::optional<double> coulomb_smoothing;                 // eps >= 0 [rad/s], finite
  // Limits (inf: none; NaN refused): effort and velocity (nv,) >= 0, positions (nq,) with
  // lower <= upper. A floating base's coordinates keep theirs.
  std::optional<Eigen::VectorXd> effort_limit, velocity_limit, lower_position_limit, upper_position_limit;
  // The joints without a motor (all others actuated); each must be a movable joint of the model.
  std::optional<std::vector<std::string>> passive_joints;
};

// A copy of `model` with `changes` applied; throws InvalidArgument naming a bad value. The
// free-flyer's 6 coordinates of damping, friction and armature stay 0 (no motor drives them).
std::shared_ptr<const Model> with_parameters(const Model& model, const ModelChanges& changes);

// A copy of `model` with one more frame, `name`, rigidly attached to the existing frame `parent` at
// `placement` (parent frame -> new frame: E rotates parent coordinates into the new frame's, r its
// origin in the parent frame), so on the parent's body; massless (frame_mass 0). Throws
// InvalidArgument for an empty or taken name, an unknown parent, or a placement that is not finite,
// beyond 1e50 m or not a rotation.
std::shared_ptr<const Model> with_frame(const Model& model, const std::string& name, const std::string& parent,
                                        const Transform& placement);

}  // namespace pyoptc
