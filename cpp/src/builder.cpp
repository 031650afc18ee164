#include "pyoptc/builder.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "pyoptc/errors.hpp"
#include "pyoptc/validate.hpp"

namespace pyoptc {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();


}  // namespace

Mat3 rotation_from_rpy(const Vec3& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
      .toRotationMatrix();
}

namespace {

// The cone of physical principal moments: lambda = A d with d >= 0 the second moments of the
// mass about the principal planes, A = [0 1 1; 1 0 1; 1 1 0] (so d_k = (l_i + l_j - l_k) / 2:
// the triangle inequality, which implies lambda >= 0).
Vec3 project_on_physical_moments(const Vec3& l) {
  Mat3 A;
  A << 0, 1, 1, 1, 0, 1, 1, 1, 0;
  // Euclidean projection = non-negative least squares min |A d - l|, d >= 0: the best of the
  // least-squares solutions on each subset of free d_k that is feasible (convex problem, 8 subsets).
  Vec3 best = Vec3::Zero();
  double best_residual = l.squaredNorm();  // d = 0
  for (int subset = 1; subset < 8; ++subset) {
    std::vector<int> free;
    for (int k = 0; k < 3; ++k)
      if (subset & (1 << k)) free.push_back(k);
    Eigen::MatrixXd As(3, free.size());
    for (size_t c = 0; c < free.size(); ++c) As.col(c) = A.col(free[c]);
    const Eigen::VectorXd ds = As.colPivHouseholderQr().solve(l);
    if (ds.minCoeff() < 0.0) continue;
    const Vec3 lambda = As * ds;
    const double residual = (lambda - l).squaredNorm();
    if (residual < best_residual) best_residual = residual, best = lambda;
  }
  return best;
}

}  // namespace

double inertia_tolerance(const Mat3& inertia) {
  return 1e-9 * inertia.cwiseAbs().maxCoeff() + 1e-12;
}

Mat3 checked_inertia(const std::string& what, double mass, const Vec3& com, const Mat3& inertia, bool repair,
                     std::vector<std::string>& warnings) {
  const double tol = inertia_tolerance(inertia);
  check_mass_properties(what, mass, com, inertia, tol);
  check_moments(what, inertia);
  const PrincipalMoments p = principal_moments(inertia, tol);
  if (p.psd && p.triangle) return inertia;
  if (repair) {
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(0.5 * (inertia + inertia.transpose()));
    const Vec3 fixed = project_on_physical_moments(eig.eigenvalues());
    warnings.push_back(what + ": inertia repaired (repair_inertia=True): principal moments " + str(p.l) + " -> " +
                       str(fixed) + ", the nearest physical inertia");
    return eig.eigenvectors() * fixed.asDiagonal() * eig.eigenvectors().transpose();
  }
  require(p.psd, what + ": inertia is not positive semi-definite (principal moments " + str(p.l) +
                     "); no rigid body has it. Fix the URDF, or load with Model.from_urdf(..., repair_inertia=True) "
                     "to project each such inertia onto the nearest physical one (with a warning per link)");
  warnings.push_back(what + ": inertia violates the triangle inequality I1 + I2 >= I3 (principal moments " + str(p.l) +
                     "): no physical rigid body has it (repair_inertia=True projects it onto the nearest one)");
  return inertia;
}

std::vector<char> massless_subtrees(const Model& m) {
  const int n = m.n_bodies();
  std::vector<char> massless(n, 1);
  for (int i = n - 1; i >= 0; --i) {  // children come after their parent (depth-first)
    const Inertia& I = m.I[i];
    if (I.m != 0.0 || !I.h.isZero(0.0) || !I.Io.isZero(0.0)) massless[i] = 0;
    if (!massless[i] && m.parent[i] >= 0) massless[m.parent[i]] = 0;
  }
  return massless;
}

std::string massless_warning_start(const std::string& joint) { return "joint '" + joint + "' moves only massless links"; }

namespace {

// Warnings for what loads but cannot move: a model without any mass, and each joint whose subtree
// (the bodies it moves, fixed links merged) has no mass and no inertia, whose column of M is zero
// (aba and simulate refuse it as singular). Only the topmost joint of a massless subtree is named.
void warn_massless(Model& m, const std::vector<LinkSpec>& links, const std::vector<int>& body_of) {
  const int n = m.n_bodies();
  if (n == 0) return;  // nothing moves (a static massless link, like pybullet's plane, is fine)
  const std::vector<char> massless = massless_subtrees(m);
  bool any_mass = m.root_inertia.m != 0.0;
  for (int i = 0; i < n; ++i) any_mass = any_mass || !massless[i];
  if (!any_mass) {
    m.warnings.push_back("no link has a mass (a URDF without <inertial> elements?): the total mass is 0, so every "
                         "dynamics result is 0 and the mass matrix is singular (aba, simulate and the OCP refuse it)");
    return;
  }
  for (int i = 0; i < n; ++i) {
    if (!massless[i] || (m.parent[i] >= 0 && massless[m.parent[i]])) continue;
    std::string moved;
    for (size_t l = 0; l < links.size(); ++l) {
      int b = body_of[l];
      while (b > i) b = m.parent[b];
      if (b == i) moved += (moved.empty() ? "'" : ", '") + links[l].name + "'";
    }
    m.warnings.push_back(massless_warning_start(m.joint_name[i]) + " (" + moved +
                         "): no mass or inertia, so the mass matrix is singular there (aba and simulate refuse it); "
                         "give the links an <inertial>, or make the joint fixed");
  }
}

}  // namespace

ModelBuilder::ModelBuilder(const std::string& root, double mass, const Vec3& com, const Mat3& inertia,
                           bool repair_inertia)
    : repair_inertia_(repair_inertia) {
  require(!root.empty(), "the root link needs a name");
  LinkSpec spec;
  spec.name = root;
  spec.mass = mass;
  spec.com = com;
  spec.inertia = checked_inertia("link '" + root + "'", mass, com, inertia, repair_inertia_, warnings_);
  links_.push_back(spec);
  index_[root] = 0;
}

void ModelBuilder::add_link(LinkSpec link) {
  const std::string what = "link '" + link.name + "'";
  require(!link.name.empty(), "a link needs a name");
  require(!index_.count(link.name), "duplicate link name '" + link.name + "'");
  require(index_.count(link.parent), what + ": unknown parent link '" + link.parent + "'");
  if (link.joint_name.empty()) link.joint_name = link.parent + "_to_" + link.name;
  const std::string joint = "joint '" + link.joint_name + "'";
  require(!joint_names_.count(link.joint_name), "duplicate joint name '" + link.joint_name + "'");
  link.inertia = checked_inertia(what, link.mass, link.com, link.inertia, repair_inertia_, warnings_);
  check_placement(joint + ": origin", link.origin);
  if (link.joint == LinkJoint::spherical) {
    link.axis = Vec3::Zero();  // (three axes: the body frame's)
    require(std::isinf(link.lower) && std::isinf(link.upper), joint + ": a spherical joint has no position limits");
  } else if (link.joint != LinkJoint::fixed) {
    require(link.axis.allFinite(), joint + ": axis is not finite " + str(link.axis));
    const double norm = link.axis.norm();
    require(norm > 1e-12, joint + ": zero joint axis " + str(link.axis));
    link.axis /= norm;
    // An axis within round-off of +-e_k is +-e_k: exporters write cos(pi/2) = 6.1e-17 for 0. The angle
    // between the two, below 1e-15 rad, changes no result beyond round-off, and the joint takes the
    // coordinate-axis paths (joint.hpp, crba.cpp) and gives the CasADi twin smaller graphs.
    for (int k = 0; k < 3; ++k)
      if (std::abs(link.axis[(k + 1) % 3]) <= 1e-15 && std::abs(link.axis[(k + 2) % 3]) <= 1e-15)
        link.axis = std::copysign(1.0, link.axis[k]) * Vec3::Unit(k);
    if (link.joint == LinkJoint::continuous) link.lower = -inf, link.upper = inf;
    require(!std::isnan(link.lower) && !std::isnan(link.upper), joint + ": position limit is NaN");
    require(link.lower <= link.upper, joint + ": lower limit " + std::to_string(link.lower) +
                                          " is above upper limit " + std::to_string(link.upper));
  }
  if (link.joint != LinkJoint::fixed) {
    require(!std::isnan(link.velocity) && link.velocity >= 0,
            joint + ": velocity limit must be >= 0, got " + std::to_string(link.velocity));
    require(!std::isnan(link.effort) && link.effort >= 0,
            joint + ": effort limit must be >= 0, got " + std::to_string(link.effort));
    require(link.damping >= 0 && link.damping <= max_magnitude,
            joint + ": damping must be finite and >= 0 (at most 1e50), got " + num(link.damping));
    require(link.friction >= 0 && link.friction <= max_magnitude,
            joint + ": friction must be finite and >= 0 (at most 1e50), got " + num(link.friction));
  }
  joint_names_[link.joint_name] = static_cast<int>(links_.size());
  index_[link.name] = static_cast<int>(links_.size());
  links_.push_back(std::move(link));
}

std::shared_ptr<const Model> ModelBuilder::build(bool floating_base, const Vec3& gravity) const {
  require(gravity.allFinite(), "gravity is not finite " + str(gravity));
  require(gravity.cwiseAbs().maxCoeff() <= max_magnitude, "gravity " + str(gravity) + " is beyond 1e50 m/s^2");
  auto model = std::make_shared<Model>();
  Model& m = *model;
  m.floating_base = floating_base;
  m.gravity = gravity;
  m.warnings = warnings_;
  m.limits_source = limits_source_;

  const int n_links = static_cast<int>(links_.size());
  std::vector<std::vector<int>> children(n_links);
  for (int l = 1; l < n_links; ++l) children[index_.at(links_[l].parent)].push_back(l);

  std::vector<double> lower, upper, velocity, effort, damping, friction;
  std::vector<bool> actuated;
  auto add_body = [&](const std::string& body, const std::string& joint, JointType type, int parent,
                      const Transform& Xtree, const Vec3& axis) {
    m.parent.push_back(parent);
    m.joint_type.push_back(type);
    m.body_name.push_back(body);
    m.joint_name.push_back(joint);
    m.axis.push_back(axis);
    m.axis_index.push_back(joint_nq(type) == 1 ? coordinate_axis(axis) : -1);
    m.Xtree.push_back(Xtree);
    m.I.emplace_back();
    m.idx_q.push_back(m.nq);
    m.idx_v.push_back(m.nv);
    const int nq = joint_nq(type), nv = joint_nv(type);
    m.nv_joint.push_back(nv);
    m.nq += nq;
    m.nv += nv;
    return m.n_bodies() - 1;
  };

  // Depth-first over the links; body_of[l] and X_body[l] place link l on its body.
  std::vector<int> body_of(n_links, -1);
  std::vector<Transform> X_body(n_links);
  if (floating_base) {
    add_body(links_[0].name, "root_joint", JointType::free_flyer, -1, Transform(), Vec3::Zero());
    for (int k = 0; k < 3; ++k) m.S.emplace_back(Vec3::Zero(), Vec3::Unit(k));  // linear
    for (int k = 0; k < 3; ++k) m.S.emplace_back(Vec3::Unit(k), Vec3::Zero());  // angular
    for (int k = 0; k < 7; ++k) {
      lower.push_back(k < 3 ? -inf : -1.0);
      upper.push_back(k < 3 ? inf : 1.0);
    }
    for (int k = 0; k < 6; ++k) {
      velocity.push_back(inf), effort.push_back(inf), damping.push_back(0), friction.push_back(0);
      actuated.push_back(false);  // the floating base has no motor
    }
    body_of[0] = 0;
  }
  std::vector<int> stack{0};
  std::vector<int> order;
  while (!stack.empty()) {
    const int l = stack.back();
    stack.pop_back();
    order.push_back(l);
    for (auto c = children[l].rbegin(); c != children[l].rend(); ++c) stack.push_back(*c);
  }
  for (const int l : order) {
    const LinkSpec& link = links_[l];
    if (l > 0) {
      const int p = index_.at(link.parent);
      const Transform X_body_joint = link.origin * X_body[p];  // parent body -> this link's joint frame
      if (link.joint == LinkJoint::fixed) {
        body_of[l] = body_of[p];
        X_body[l] = X_body_joint;
      } else {
        const JointType type = link.joint == LinkJoint::prismatic   ? JointType::prismatic
                               : link.joint == LinkJoint::spherical ? JointType::spherical
                                                                     : JointType::revolute;
        body_of[l] = add_body(link.name, link.joint_name, type, body_of[p], X_body_joint, link.axis);
        X_body[l] = Transform();
        if (type == JointType::spherical) {  // S = (e_k, 0): the angular velocity in the body frame
          for (int k = 0; k < 3; ++k) m.S.emplace_back(Vec3::Unit(k), Vec3::Zero());
          for (int k = 0; k < 4; ++k) lower.push_back(-1.0), upper.push_back(1.0);  // (as a floating base's)
        } else {
          m.S.push_back(type == JointType::revolute ? Motion(link.axis, Vec3::Zero()) : Motion(Vec3::Zero(), link.axis));
          lower.push_back(link.lower), upper.push_back(link.upper);
        }
        for (int k = 0; k < joint_nv(type); ++k) {
          velocity.push_back(link.velocity), effort.push_back(link.effort);
          damping.push_back(link.damping), friction.push_back(link.friction);
          actuated.push_back(link.actuated);
        }
      }
    }
    // I_body += X^T I_link X, with X : body frame -> link frame
    const Inertia I_body = transform_to_parent(X_body[l], Inertia::from_com(link.mass, link.com, link.inertia));
    Inertia& merged = body_of[l] < 0 ? m.root_inertia : m.I[body_of[l]];
    merged += I_body;
    // Each input is bounded, but merging through fixed joints multiplies them (m |r|^2).
    require(X_body[l].E.allFinite() && X_body[l].r.allFinite() && std::isfinite(merged.m) && merged.h.allFinite() &&
                merged.Io.allFinite(),
            "link '" + link.name + "': merged through fixed joints into body '" +
                (body_of[l] < 0 ? links_[0].name : m.body_name[body_of[l]]) +
                "', its inertia or placement is not finite (numbers too large to combine)");
    m.frame_index[link.name] = static_cast<int>(m.frames.size());
    m.frames.push_back(Frame{link.name, body_of[l], X_body[l], link.mass});
  }

  warn_massless(m, links_, body_of);

  // Depth-first numbering makes every subtree a contiguous range of bodies and dofs.
  m.subtree_nv = m.nv_joint;
  for (int i = m.n_bodies() - 1; i > 0; --i)
    if (m.parent[i] >= 0) m.subtree_nv[m.parent[i]] += m.subtree_nv[i];
  set_derived_fields(m);

  auto to_vector = [](const std::vector<double>& x) {
    return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size())));
  };
  m.lower_position_limit = to_vector(lower);
  m.upper_position_limit = to_vector(upper);
  m.velocity_limit = to_vector(velocity);
  m.effort_limit = to_vector(effort);
  m.damping = to_vector(damping);
  m.friction = to_vector(friction);
  m.armature = Eigen::VectorXd::Zero(m.nv);
  m.actuated.resize(m.nv);
  for (int k = 0; k < m.nv; ++k) m.actuated[k] = actuated[k];
  validate_model(m);  // (the check every model passes; the links were checked as they were added)
  return model;
}

}  // namespace pyoptc
