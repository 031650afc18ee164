// Mimic joints: building a model whose joints copy others (with_mimic), the maps between its
// independent coordinates and its tree's (mimic.hpp), and the dense factor of its mass matrix that
// forward dynamics uses (the articulated-body recursion has no place for a coupled pair).
#include "pyoptc/mimic.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <unordered_map>

#include "pyoptc/aba.hpp"  // (singular_pivot_ratio)
#include "pyoptc/builder.hpp"  // (massless_subtrees)
#include "pyoptc/errors.hpp"

namespace pyoptc {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

int body_of_joint(const Model& tree, const std::string& name) {
  for (int i = 0; i < tree.n_bodies(); ++i)
    if (tree.joint_name[i] == name && tree.joint_type[i] != JointType::free_flyer) return i;
  return -1;
}

// q coordinates of body i (its idx_q up to the next body's)
int joint_nq(const Model& tree, int i) {
  return (i + 1 < tree.n_bodies() ? tree.idx_q[i + 1] : tree.nq) - tree.idx_q[i];
}

// q_m = m q_j + o resolved to an independent joint: (body, multiplier, offset) per mimic body.
struct Follow {
  int body = -1;
  double multiplier = 1.0, offset = 0.0;
};

std::unordered_map<int, Follow> resolve(const Model& tree, const std::vector<MimicJoint>& mimic) {
  std::unordered_map<int, Follow> direct;
  for (const MimicJoint& mj : mimic) {
    const std::string what = "mimic joint '" + mj.joint + "'";
    const int b = body_of_joint(tree, mj.joint);
    if (b < 0) throw ModelError(what + ": not a joint of the model");
    const int r = body_of_joint(tree, mj.mimicked);
    if (r < 0) throw ModelError(what + ": the joint it mimics, '" + mj.mimicked + "', is not a joint of the model");
    for (const int i : {b, r})
      if (tree.joint_type[i] != JointType::revolute && tree.joint_type[i] != JointType::prismatic)
        throw ModelError(what + ": joint '" + tree.joint_name[i] + "' is not revolute or prismatic (a mimic pair "
                         "shares one coordinate)");
    if (!std::isfinite(mj.multiplier) || mj.multiplier == 0.0 || std::abs(mj.multiplier) > max_magnitude)
      throw ModelError(what + ": the multiplier must be finite and non-zero, got " + std::to_string(mj.multiplier));
    if (!std::isfinite(mj.offset) || std::abs(mj.offset) > max_magnitude)
      throw ModelError(what + ": the offset must be finite, got " + std::to_string(mj.offset));
    if (!direct.emplace(b, Follow{r, mj.multiplier, mj.offset}).second)
      throw ModelError(what + ": mimics twice");
  }
  std::unordered_map<int, Follow> resolved;
  for (const auto& [b, f] : direct) {
    Follow g = f;
    std::set<int> seen{b};
    // q_b = m1 q_r + o1 and q_r = m2 q_s + o2: q_b = m1 m2 q_s + m1 o2 + o1
    for (auto it = direct.find(g.body); it != direct.end(); it = direct.find(g.body)) {
      if (!seen.insert(g.body).second)
        throw ModelError("mimic joints form a cycle through joint '" + tree.joint_name[b] +
                         "': some joint of the cycle must be independent");
      g = Follow{it->second.body, g.multiplier * it->second.multiplier, g.multiplier * it->second.offset + g.offset};
    }
    if (g.body == b) throw ModelError("mimic joint '" + tree.joint_name[b] + "' mimics itself");
    resolved[b] = g;
  }
  return resolved;
}

}  // namespace

std::shared_ptr<const Model> with_mimic(const Model& model, const std::vector<MimicJoint>& given) {
  const Model& tree = model.kinematic_tree();
  std::vector<MimicJoint> mimic = model.mimic;
  mimic.insert(mimic.end(), given.begin(), given.end());
  if (mimic.empty()) return std::make_shared<Model>(model);
  const std::unordered_map<int, Follow> follow = resolve(tree, mimic);

  auto out = std::make_shared<Model>(tree);  // the tree's bodies, frames and parameters
  Model& m = *out;
  m.tree = model.tree ? model.tree : std::make_shared<const Model>(tree);
  m.mimic = mimic;
  // A mimic joint moves with its source: the massless links it moves leave M regular when the source moves mass
  // (M = G^T M_tree G), so the tree's warning about them does not hold here.
  const std::vector<char> massless = massless_subtrees(tree);
  for (const auto& [i, f] : follow) {
    if (massless[f.body]) continue;
    const std::string start = massless_warning_start(tree.joint_name[i]);
    m.warnings.erase(std::remove_if(m.warnings.begin(), m.warnings.end(),
                                    [&](const std::string& w) { return w.rfind(start, 0) == 0; }),
                     m.warnings.end());
  }
  const int nb = tree.n_bodies();
  std::vector<int> first_q(nb, -1), first_v(nb, -1);  // per independent body: its first independent coordinate
  m.independent_q.clear(), m.independent_v.clear(), m.independent_body.clear();
  for (int i = 0; i < nb; ++i) {
    if (follow.count(i)) continue;
    m.independent_body.push_back(i);
    first_q[i] = static_cast<int>(m.independent_q.size()), first_v[i] = static_cast<int>(m.independent_v.size());
    for (int c = 0; c < joint_nq(tree, i); ++c) m.independent_q.push_back(tree.idx_q[i] + c);
    for (int c = 0; c < tree.nv_joint[i]; ++c) m.independent_v.push_back(tree.idx_v[i] + c);
  }
  m.nq = static_cast<int>(m.independent_q.size()), m.nv = static_cast<int>(m.independent_v.size());
  m.mimic_source_q.assign(tree.nq, -1), m.mimic_multiplier_q.assign(tree.nq, 1.0);
  m.mimic_source_v.assign(tree.nv, -1), m.mimic_multiplier_v.assign(tree.nv, 1.0);
  m.mimic_offset = Eigen::VectorXd::Zero(tree.nq);
  for (int i = 0; i < nb; ++i) {
    const auto f = follow.find(i);
    if (f == follow.end()) {
      for (int c = 0; c < joint_nq(tree, i); ++c) m.mimic_source_q[tree.idx_q[i] + c] = first_q[i] + c;
      for (int c = 0; c < tree.nv_joint[i]; ++c) m.mimic_source_v[tree.idx_v[i] + c] = first_v[i] + c;
      continue;
    }
    const int r = f->second.body;  // 1-dof joints both
    m.mimic_source_q[tree.idx_q[i]] = first_q[r], m.mimic_multiplier_q[tree.idx_q[i]] = f->second.multiplier;
    m.mimic_offset[tree.idx_q[i]] = f->second.offset;
    m.mimic_source_v[tree.idx_v[i]] = first_v[r], m.mimic_multiplier_v[tree.idx_v[i]] = f->second.multiplier;
  }
  m.quaternion_q.clear();  // (quaternions are never mimicked)
  for (const int k : tree.quaternion_q) m.quaternion_q.push_back(m.mimic_source_q[k]);
  // Per-coordinate parameters: the independent joint's own; its position and velocity limits narrowed
  // to those its mimic joints' limits imply (q_m = k q + o within [lo, hi], |k v| <= v_max).
  const auto pick = [](const Eigen::VectorXd& x, const std::vector<int>& at) {
    Eigen::VectorXd out(at.size());
    for (size_t r = 0; r < at.size(); ++r) out[r] = x[at[r]];
    return out;
  };
  m.lower_position_limit = pick(tree.lower_position_limit, m.independent_q);
  m.upper_position_limit = pick(tree.upper_position_limit, m.independent_q);
  m.velocity_limit = pick(tree.velocity_limit, m.independent_v);
  m.effort_limit = pick(tree.effort_limit, m.independent_v);
  m.damping = pick(tree.damping, m.independent_v);
  m.friction = pick(tree.friction, m.independent_v);
  m.armature = pick(tree.armature, m.independent_v);
  m.actuated.resize(m.nv);
  for (int r = 0; r < m.nv; ++r) m.actuated[r] = tree.actuated[m.independent_v[r]];
  for (const auto& [i, f] : follow) {
    const int kq = tree.idx_q[i], rq = m.mimic_source_q[kq], rv = m.mimic_source_v[tree.idx_v[i]];
    double lo = (tree.lower_position_limit[kq] - f.offset) / f.multiplier;
    double hi = (tree.upper_position_limit[kq] - f.offset) / f.multiplier;
    if (f.multiplier < 0) std::swap(lo, hi);
    if (std::isnan(lo)) lo = -inf;  // (inf - inf: no limit)
    if (std::isnan(hi)) hi = inf;
    m.lower_position_limit[rq] = std::max(m.lower_position_limit[rq], lo);
    m.upper_position_limit[rq] = std::min(m.upper_position_limit[rq], hi);
    if (m.lower_position_limit[rq] > m.upper_position_limit[rq])
      throw ModelError("mimic joint '" + tree.joint_name[i] + "': its position limits and those of the joint it "
                       "follows leave no position for the pair");
    m.velocity_limit[rv] = std::min(m.velocity_limit[rv], tree.velocity_limit[tree.idx_v[i]] / std::abs(f.multiplier));
  }
  return out;
}

void expand_configuration(const Model& model, const ConstVec& q, OutVec q_tree) {
  assert(model.tree && q.size() == model.nq && q_tree.size() == model.tree->nq);
  for (int k = 0; k < model.tree->nq; ++k)
    q_tree[k] = model.mimic_offset[k] + model.mimic_multiplier_q[k] * q[model.mimic_source_q[k]];
}

void expand_velocity(const Model& model, const ConstVec& v, OutVec v_tree) {
  assert(model.tree && v.size() == model.nv && v_tree.size() == model.tree->nv);
  for (int k = 0; k < model.tree->nv; ++k) v_tree[k] = model.mimic_multiplier_v[k] * v[model.mimic_source_v[k]];
}

void reduce_force(const Model& model, const ConstVec& tau_tree, OutVec tau) {
  assert(model.tree && tau.size() == model.nv && tau_tree.size() == model.tree->nv);
  for (int r = 0; r < model.nv; ++r) tau[r] = 0.0;
  for (int k = 0; k < model.tree->nv; ++k) tau[model.mimic_source_v[k]] += model.mimic_multiplier_v[k] * tau_tree[k];
}

void reduce_columns(const Model& model, const Eigen::Ref<const Eigen::MatrixXd>& A, OutMat out) {
  assert(model.tree && A.cols() == model.tree->nv && out.cols() == model.nv && out.rows() == A.rows());
  set_zero(out);
  for (int k = 0; k < model.tree->nv; ++k)
    for (Eigen::Index row = 0; row < A.rows(); ++row)
      out(row, model.mimic_source_v[k]) += model.mimic_multiplier_v[k] * A(row, k);
}

void reduce_matrix(const Model& model, const Eigen::Ref<const Eigen::MatrixXd>& A, OutMat out) {
  assert(model.tree && A.rows() == model.tree->nv && A.cols() == model.tree->nv && out.rows() == model.nv &&
         out.cols() == model.nv);
  set_zero(out);
  for (int l = 0; l < model.tree->nv; ++l)
    for (int k = 0; k < model.tree->nv; ++k)
      out(model.mimic_source_v[k], model.mimic_source_v[l]) +=
          model.mimic_multiplier_v[k] * model.mimic_multiplier_v[l] * A(k, l);
}

void restrict_configuration(const Model& model, const ConstVec& q_tree, OutVec q) {
  assert(model.tree && q.size() == model.nq);
  for (int r = 0; r < model.nq; ++r) q[r] = q_tree[model.independent_q[r]];
}

void restrict_velocity(const Model& model, const ConstVec& v_tree, OutVec v) {
  assert(model.tree && v.size() == model.nv);
  for (int r = 0; r < model.nv; ++r) v[r] = v_tree[model.independent_v[r]];
}

void reduce_configuration_map(const Model& model, const Eigen::Ref<const Eigen::MatrixXd>& A, bool rows_are_q,
                              bool columns_are_q, OutMat out) {
  assert(model.tree);
  const std::vector<int>& rows = rows_are_q ? model.independent_q : model.independent_v;
  const std::vector<int>& source = columns_are_q ? model.mimic_source_q : model.mimic_source_v;
  const std::vector<double>& multiplier = columns_are_q ? model.mimic_multiplier_q : model.mimic_multiplier_v;
  set_zero(out);
  for (Eigen::Index k = 0; k < A.cols(); ++k)
    for (size_t r = 0; r < rows.size(); ++r) out(r, source[k]) += multiplier[k] * A(rows[r], k);
}

void factor_mass_matrix(const Model& model, Eigen::MatrixXd& M) {
  const int n = model.nv;
  for (int j = 0; j < n; ++j) {
    const double rigid = M(j, j);
    double d = rigid;
    for (int k = 0; k < j; ++k) d -= M(j, k) * M(j, k) * M(k, k);
    if (!(d > singular_pivot_ratio * rigid)) {
      throw InvalidArgument("singular mass matrix at joint '" + model.dof_joint_name(j) +
                            "': the inertia it moves vanishes in some direction (a massless subtree, or a "
                            "massless body whose child joint spins about the same axis)");
    }
    M(j, j) = d;
    for (int r = j + 1; r < n; ++r) {
      double x = M(r, j);
      for (int k = 0; k < j; ++k) x -= M(r, k) * M(j, k) * M(k, k);
      M(r, j) = x / d;
    }
  }
}

void solve_mass_matrix(const Eigen::MatrixXd& LD, Eigen::Ref<Eigen::MatrixXd> x) {
  const Eigen::Index n = LD.rows();
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    for (Eigen::Index j = 0; j < n; ++j)  // L y = x
      for (Eigen::Index k = 0; k < j; ++k) x(j, c) -= LD(j, k) * x(k, c);
    for (Eigen::Index j = 0; j < n; ++j) x(j, c) /= LD(j, j);  // D z = y
    for (Eigen::Index j = n - 1; j >= 0; --j)  // L^T x = z
      for (Eigen::Index k = j + 1; k < n; ++k) x(j, c) -= LD(k, j) * x(k, c);
  }
}

}  // namespace pyoptc
