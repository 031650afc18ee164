#include "pyoptc/validate.hpp"

#include <cmath>
#include <sstream>
#include <unordered_set>

#include <Eigen/Eigenvalues>

#include "pyoptc/errors.hpp"

namespace pyoptc {

std::string str(const Vec3& x) {
  std::ostringstream s;
  s << "[" << x.x() << ", " << x.y() << ", " << x.z() << "]";
  return s.str();
}

std::string num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

void require(bool ok, const std::string& message) {
  if (!ok) throw ModelError(message);
}

namespace {

bool tiny(double x) { return x != 0.0 && std::abs(x) < min_magnitude; }

std::string cap(double x) { return x == max_magnitude ? "1e50" : num(x); }

}  // namespace

PrincipalMoments principal_moments(const Mat3& Ic, double tol) {
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(0.5 * (Ic + Ic.transpose()), Eigen::EigenvaluesOnly);
  PrincipalMoments out;
  out.l = eig.eigenvalues();
  out.psd = out.l[0] >= -tol;
  out.triangle = out.l[0] + out.l[1] >= out.l[2] - tol;
  return out;
}

void check_mass_properties(const std::string& what, double mass, const Vec3& com, const Mat3& Ic, double tol,
                           const Caps& caps) {
  require(std::isfinite(mass), what + ": mass is not finite (" + num(mass) + ")");
  require(mass >= 0.0, what + ": negative mass " + num(mass));
  require(com.allFinite(), what + ": center of mass is not finite " + str(com));
  require(Ic.allFinite(), what + ": inertia has non-finite entries");
  require(mass <= caps.mass, what + ": mass " + num(mass) + " kg is beyond " + cap(caps.mass) + " (no physical robot)");
  require(!tiny(mass), what + ": mass " + num(mass) + " kg is below 1e-50 (no physical part): give 0 for a massless link");
  require(com.cwiseAbs().maxCoeff() <= caps.length,
          what + ": center of mass " + str(com) + " is beyond " + cap(caps.length) + " m");
  require(Ic.cwiseAbs().maxCoeff() <= caps.inertia, what + ": inertia entries beyond " + cap(caps.inertia) + " kg m^2");
  require((Ic - Ic.transpose()).cwiseAbs().maxCoeff() <= tol, what + ": inertia matrix is not symmetric");
}

void check_moments(const std::string& what, const Mat3& I) {
  for (int k = 0; k < 3; ++k)
    require(!tiny(I(k, k)), what + ": moment of inertia " + num(I(k, k)) +
                                " kg m^2 is below 1e-50 (no physical part): give 0 or a physical value");
}

void check_placement(const std::string& what, const Transform& X, double max_length) {
  require(X.E.allFinite() && X.r.allFinite(), what + " is not finite");
  require(X.r.cwiseAbs().maxCoeff() <= max_length, what + " " + str(X.r) + " is beyond " + cap(max_length) + " m");
  require((X.E * X.E.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-9,
          what + " rotation is not orthonormal");
}

namespace {

// A body's spatial inertia (m, h = m c, Io about its origin), checked in the centre-of-mass form
// with the tolerance of Io's entries (Ic = Io + m [c]x [c]x cancels them for a far centre of mass).
void check_body_inertia(const std::string& what, const Inertia& I, const Caps& caps, std::vector<std::string>* notes) {
  require(std::isfinite(I.m) && I.h.allFinite() && I.Io.allFinite(), what + ": not finite");
  require(I.m >= 0.0, what + ": negative mass " + num(I.m));
  require(I.m > 0.0 || I.h.isZero(0.0), what + ": a first moment h = m c " + str(I.h) + " without mass");
  check_moments(what, I.Io);
  const Vec3 c = I.m > 0.0 ? Vec3(I.h / I.m) : Vec3::Zero();
  const Mat3 cx = skew(c);
  const Mat3 Ic = I.Io + I.m * cx * cx;
  const double tol = 1e-9 * I.Io.cwiseAbs().maxCoeff() + 1e-12;
  check_mass_properties(what, I.m, c, Ic, tol, caps);
  const PrincipalMoments p = principal_moments(Ic, tol);
  require(p.psd, what + ": inertia is not positive semi-definite (principal moments " + str(p.l) +
                     " about the centre of mass); no rigid body has it");
  if (!p.triangle && notes)
    notes->push_back(what + ": inertia violates the triangle inequality I1 + I2 >= I3 (principal moments " +
                     str(p.l) + "): no physical rigid body has it");
}

bool in_range(double x, double lo, double hi) { return x >= lo && x <= hi; }  // (false for NaN)

void check_sizes(const Model& m) {
  const size_t n = m.parent.size();
  require(m.nq >= 0 && m.nv >= 0, "nq / nv must be >= 0");
  const auto sized = [&](size_t size, size_t expected, const char* field) {
    require(size == expected, std::string(field) + " has " + std::to_string(size) + " entries, expected " +
                                  std::to_string(expected));
  };
  sized(m.joint_type.size(), n, "joint_type"), sized(m.joint_name.size(), n, "joint_name");
  sized(m.body_name.size(), n, "body_name"), sized(m.axis.size(), n, "axis");
  sized(m.axis_index.size(), n, "axis_index"), sized(m.Xtree.size(), n, "Xtree"), sized(m.I.size(), n, "I");
  sized(m.idx_q.size(), n, "idx_q"), sized(m.idx_v.size(), n, "idx_v"), sized(m.nv_joint.size(), n, "nv_joint");
  sized(m.subtree_nv.size(), n, "subtree_nv"), sized(m.S.size(), m.nv, "S");
  sized(m.lower_position_limit.size(), m.nq, "lower_position_limit");
  sized(m.upper_position_limit.size(), m.nq, "upper_position_limit");
  sized(m.velocity_limit.size(), m.nv, "velocity_limit"), sized(m.effort_limit.size(), m.nv, "effort_limit");
  sized(m.actuated.size(), m.nv, "actuated"), sized(m.damping.size(), m.nv, "damping");
  sized(m.friction.size(), m.nv, "friction"), sized(m.armature.size(), m.nv, "armature");
}

// Bodies in depth-first order (every subtree a contiguous range, which the recursions and
// subtree_nv rely on), joints whose indices, axes and subspaces follow their types.
void check_tree(const Model& m) {
  const int n = m.n_bodies();
  std::vector<int> path;  // the bodies from the root to the previous one
  int nq = 0, nv = 0;
  std::vector<int> subtree(n);
  std::unordered_set<std::string> joints, bodies;
  for (int i = 0; i < n; ++i) {
    const std::string at = " of body " + std::to_string(i);
    const int p = m.parent[i];
    require(p >= -1 && p < i, "parent" + at + " is not an earlier body (depth-first order)");
    while (!path.empty() && path.back() != p) path.pop_back();
    require(p == -1 || !path.empty(), "parent" + at + " is not on the path to body " + std::to_string(i - 1) +
                                          " (bodies are numbered depth-first)");
    path.push_back(i);
    require(!m.joint_name[i].empty() && joints.insert(m.joint_name[i]).second,
            "joint_name" + at + " is empty or repeated ('" + m.joint_name[i] + "')");
    require(!m.body_name[i].empty() && bodies.insert(m.body_name[i]).second,
            "body_name" + at + " is empty or repeated ('" + m.body_name[i] + "')");
    const JointType type = m.joint_type[i];
    const bool free = type == JointType::free_flyer;
    require(!free || (i == 0 && p == -1 && m.floating_base), "free_flyer joint" + at + " is not the floating root");
    const int nqj = joint_nq(type), nvj = joint_nv(type);
    require(m.idx_q[i] == nq && m.idx_v[i] == nv && m.nv_joint[i] == nvj,
            "idx_q / idx_v / nv_joint" + at + " do not follow the joint types");
    require(nv + nvj <= m.nv && nq + nqj <= m.nq, "nq / nv do not match the joints");
    if (free) {
      for (int k = 0; k < 6; ++k) {
        const Vec3 unit = Vec3::Unit(k % 3);
        require(k < 3 ? (m.S[k].w.isZero(0.0) && m.S[k].v == unit) : (m.S[k].w == unit && m.S[k].v.isZero(0.0)),
                "S" + at + " is not the free flyer's [linear; angular] unit columns");
      }
    } else if (type == JointType::spherical) {  // S = (e_k, 0): the angular velocity in the body frame
      for (int k = 0; k < 3; ++k)
        require(m.S[nv + k].w == Vec3::Unit(k) && m.S[nv + k].v.isZero(0.0) && m.axis_index[i] == -1,
                "S / axis_index" + at + " is not a spherical joint's (e_k, 0) columns");
    } else {
      const Vec3& a = m.axis[i];
      const bool revolute = type == JointType::revolute;
      const Motion& s = m.S[nv];
      require(std::abs(a.norm() - 1.0) < 1e-9 && (revolute ? (s.w == a && s.v.isZero(0.0)) : (s.v == a && s.w.isZero(0.0))),
              "axis / S" + at + " is not a unit axis matching the joint type");
      require(m.axis_index[i] == coordinate_axis(a), "axis_index" + at + " does not match its axis");
    }
    nq += nqj, nv += nvj;
    subtree[i] = nvj;
  }
  require(!m.floating_base || (n > 0 && m.joint_type[0] == JointType::free_flyer), "floating_base without a free_flyer root");
  for (int i = n - 1; i > 0; --i)
    if (m.parent[i] >= 0) subtree[m.parent[i]] += subtree[i];
  require(subtree == m.subtree_nv, "subtree_nv does not match the tree");
  require(nq == m.nq && nv == m.nv, "nq / nv do not match the joints");
}

void check_frames(const Model& m) {
  require(!m.frames.empty(), "no frames (the root link is frame 0)");
  require(m.frame_index.size() == m.frames.size(), "frame_index and frames differ in size");
  for (size_t k = 0; k < m.frames.size(); ++k) {
    const Frame& f = m.frames[k];
    const std::string what = "frame '" + f.name + "'";
    require(!f.name.empty(), "frames[" + std::to_string(k) + "] has no name");
    require(f.body >= -1 && f.body < m.n_bodies(), what + " is attached to a body that does not exist");
    const auto it = m.frame_index.find(f.name);
    require(it != m.frame_index.end() && it->second == static_cast<int>(k), "frame_index does not match frames");
    check_placement(what + " X", f.X, Caps::merged(static_cast<double>(m.frames.size())).length);
    require(in_range(f.link_mass, 0.0, max_magnitude) && !tiny(f.link_mass),
            what + " link_mass " + num(f.link_mass) + " kg is not 0 nor in [1e-50, 1e50]");
  }
}

void check_joint_parameters(const Model& m) {
  require(m.gravity.allFinite() && m.gravity.cwiseAbs().maxCoeff() <= max_magnitude,
          "gravity " + str(m.gravity) + " is not finite or beyond 1e50 m/s^2");
  require(in_range(m.coulomb_smoothing, 0.0, max_magnitude), "coulomb_smoothing must be finite and >= 0");
  const int base_v = m.floating_base ? 6 : 0;
  for (int k = 0; k < m.nv; ++k) {
    const std::string at = "[" + std::to_string(k) + "]";
    require(!std::isnan(m.velocity_limit[k]) && m.velocity_limit[k] >= 0, "velocity_limit" + at + " must be >= 0");
    require(!std::isnan(m.effort_limit[k]) && m.effort_limit[k] >= 0, "effort_limit" + at + " must be >= 0");
    for (const auto& [x, name] : {std::pair{m.damping[k], "damping"}, {m.friction[k], "friction"}, {m.armature[k], "armature"}}) {
      require(in_range(x, 0.0, max_magnitude), std::string(name) + at + " must be finite and in [0, 1e50], got " + num(x));
      require(k >= base_v || x == 0.0, std::string(name) + at + " of the floating base must be 0 (no motor)");
    }
    require(k >= base_v || !m.actuated[k], "actuated" + at + ": the floating base has no motor");
  }
  for (int k = 0; k < m.nq; ++k)
    require(!std::isnan(m.lower_position_limit[k]) && !std::isnan(m.upper_position_limit[k]) &&
                m.lower_position_limit[k] <= m.upper_position_limit[k],
            "position limits [" + std::to_string(k) + "]: lower " + num(m.lower_position_limit[k]) +
                " is NaN or above upper " + num(m.upper_position_limit[k]));
}

}  // namespace

void validate_model(const Model& m, std::vector<std::string>* notes) {
  check_sizes(m);
  check_tree(m);
  check_frames(m);
  check_joint_parameters(m);
  const Caps merged = Caps::merged(static_cast<double>(m.frames.size()));  // (a frame per URDF link)
  for (int i = 0; i < m.n_bodies(); ++i) {
    const std::string at = " of body " + std::to_string(i) + " ('" + m.body_name[i] + "')";
    check_placement("Xtree" + at, m.Xtree[i], merged.length);
    check_body_inertia("I" + at, m.I[i], merged, notes);
  }
  check_body_inertia("root_inertia", m.root_inertia, merged, notes);
  require(!m.floating_base || m.root_inertia.m == 0.0, "root_inertia of a floating base must be 0 (its links are body 0)");
}

}  // namespace pyoptc
