#pragma once
// Constrained and impulse dynamics of frames held by rigid bilateral contacts (a stance, a grasp): the
// KKT system of M a + h = tau + J^T lambda with J a + Jdot v = 0 (Featherstone, RBDA sec. 8.1; Pinocchio's
// constraintDynamics / impulseDynamics), and the pieces the contact time stepper (time_stepping.hpp) shares:
// M factored with the tree's sparsity, the free acceleration M^-1 (tau - h), the Delassus operator
// G = J M^-1 J^T and the response M^-1 J^T lambda. Bilateral only: no unilaterality, no friction cone
// (cone_solver.hpp), no contact detection (contact.hpp); derivatives in contact_derivatives.hpp.
#include <string>
#include <vector>

#include "pyoptc/data.hpp"
#include "pyoptc/joint.hpp"
#include "pyoptc/proximal.hpp"

namespace pyoptc {

enum class ContactKind {
  point,    // the frame origin is held (3 rows): force [fx fy fz]
  surface,  // the frame is held (6 rows): wrench [fx fy fz tx ty tz] about its origin
};

inline int contact_rows(ContactKind kind) { return kind == ContactKind::point ? 3 : 6; }

// Frames held fixed, all of one kind. Rows of J and entries of lambda are world-aligned: per frame
// [velocity of the origin] (point) or [velocity of the origin; angular velocity] (surface), and lambda is
// what the environment exerts on the robot, at the frame origin, in world axes.
struct HeldFrames {
  std::vector<int> frames;
  ContactKind kind = ContactKind::point;
  int rows() const { return int(frames.size()) * contact_rows(kind); }
};

// Throws InvalidArgument naming the problem: no frames, a frame listed twice or fixed to the world.
void check_held_frames(const Model& model, const HeldFrames& held);

// The held frames' names, quoted and comma-separated (for messages).
std::string frame_list(const Model& model, const HeldFrames& held);

// Workspace of the contact algorithms (sized per call: rows m of the held set).
struct ContactData {
  Eigen::MatrixXd M;                // (nv, nv) mass matrix, then its factor L^T D L (tree_factorization.hpp)
  std::vector<int> dof_parent, dof_body;  // the tree's sparsity (dof_tree)
  Eigen::VectorXd rigid;            // M's diagonal before factoring
  Eigen::VectorXd h, a_free;        // rnea(q, v, 0); M^-1 (tau - h)
  Eigen::Matrix<double, 6, Eigen::Dynamic> J6;  // one frame's world-aligned Jacobian
  Eigen::MatrixXd J, W, G;          // (m, nv) contact Jacobian, (m, nv) W = J L^-1 D^-1/2, (m, m) G = W W^T
  ProximalSolver system;            // G lambda = -b
  Eigen::VectorXd b, lambda, response;

  explicit ContactData(const Model& model) { resize(model); }
  void resize(const Model& model);
};

// The classical acceleration of a frame's origin at a = 0 [m/s^2], world axes: after rnea(q, v, 0) into `motion`
// (its body accelerations carry gravity as the base acceleration -g, taken out here) and world_placements into
// `placements` (at the same q; they may be the same Data).
Vec3 origin_drift(const Model& model, const Data& placements, const Data& motion, int frame);

// Contacts work on the model's own coordinates, one per tree joint: a model with mimic joints (model.tree) is
// refused with this message (its coordinate map is not applied to the contact Jacobians yet).
inline const char* const mimic_not_supported =
    "contacts on a model with mimic joints are not supported yet: load it without mimic=True (its mimic joints "
    "independent) to simulate or hold contacts";

// Rows (contact_rows(kind), nv) of the contact Jacobian of `frame` (world-aligned, see HeldFrames) into J,
// after world_placements (data.X0); cd.J6 is scratch.
void held_frame_jacobian(const Model& model, Data& data, ContactData& cd, int frame, ContactKind kind,
                         Eigen::Ref<Eigen::MatrixXd> J);

// The held frames' rows (held.rows(), nv) of the contact Jacobian into J (it may be cd.J), after world_placements;
// cd.J6 is scratch.
void held_jacobian(const Model& model, Data& data, ContactData& cd, const HeldFrames& held, Eigen::MatrixXd& J);

// cd.M = crba(q) factored as L^T D L (data is crba's scratch). Throws InvalidArgument naming the joint for a
// singular M (aba's rule).
void factor_mass_matrix(const Model& model, Data& data, ContactData& cd, const ConstVec& q);

// factor_mass_matrix, then cd.a_free = M^-1 (tau - cd.h), cd.h from the caller (rnea(q, v, 0)).
void free_acceleration(const Model& model, Data& data, ContactData& cd, const ConstVec& q, const ConstVec& tau);
// cd.a_free = M^-1 (tau - cd.h) with the factor already in cd.M.
void free_acceleration_from_factor(ContactData& cd, const ConstVec& tau);

// For the rows cd.J, after factor_mass_matrix: cd.W = J L^-1 D^-1/2 and the Delassus operator
// cd.G = J M^-1 J^T = W W^T (symmetric).
void delassus(ContactData& cd);

// out += scale M^-1 J^T lambda = scale L^-1 D^-1/2 W^T lambda, after delassus (cd.response is scratch).
void add_contact_response(ContactData& cd, const Eigen::Ref<const Eigen::VectorXd>& lambda, double scale, OutVec out);

// Constrained forward dynamics: a = M^-1 (tau - h + J^T lambda) with J a + Jdot v = 0 for the held frames,
// Jdot v the frames' acceleration at a = 0 (point: the classical acceleration of the origin; surface: the
// frame's spatial acceleration, the rate of its twist in its own axes, as Pinocchio's CONTACT_6D; for frames
// at rest, J v = 0, both are J a = -d/dt(J) v in any axes). lambda (held.rows()): force / wrench per frame.
// Redundant or singular sets by the proximal algorithm (proximal.hpp: the minimum-norm forces). Joint friction
// and armature act as in aba. Throws InvalidArgument as check_held_frames, when the constraints cannot all hold
// (no solution of G lambda = -b), and as aba for a singular M.
void constrained_dynamics(const Model& model, Data& data, ContactData& cd, const ConstVec& q, const ConstVec& v,
                          const ConstVec& tau, const HeldFrames& held, OutVec a, OutVec lambda,
                          const ProximalSettings& settings = {});

// Impulse dynamics of an impact (Featherstone sec. 11.3): v_plus = v_minus + M^-1 J^T Lambda with
// J v_plus = -restitution J v_minus, restitution in [0, 1]; Lambda (held.rows()) the impulses [N s | N m s].
void impulse_dynamics(const Model& model, Data& data, ContactData& cd, const ConstVec& q, const ConstVec& v_minus,
                      const HeldFrames& held, double restitution, OutVec v_plus, OutVec impulses,
                      const ProximalSettings& settings = {});

}  // namespace pyoptc
