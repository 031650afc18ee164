// Model pickling: every field of the C++ Model as plain Python data (ints, floats, strings, lists, dicts),
// so any model pickles (URDF-loaded, ModelBuilder, DH, reduced, copy_with) without its URDF text, and
// the same state is what pyoptc.ocp writes into a problem's JSON/YAML description.
//
// The state is validated on the way back in: sizes must agree, the tree must be depth-first
// (parent[i] < i), and the fields derived from the tree (dof indices, subtree sizes, motion subspace,
// axis indices, frame index) must equal what they are for that tree -- a hand-edited or corrupt state
// gives a ValueError naming the field, never an out-of-range access.
#include <algorithm>
#include <cmath>
#include <set>

#include <pybind11/stl.h>

#include "arrays.hpp"
#include "pyoptc/mimic.hpp"

namespace pyoptc::bind {

namespace {

// Version 2: axis_index is k for -e_k axes too (version 1 had -1 there; version 1 states are read and
// their axis_index completed). Optional in version 2: a "mimic" list (a model with mimic joints is the
// state of its tree and that list; mimic.hpp), which an earlier reader refuses as an unknown field.
constexpr int kStateVersion = 2;

// Every key of the state, in the order of the fields of struct Model (model.hpp).
const char* const kKeys[] = {
    "version", "nq", "nv", "floating_base", "gravity", "parent", "joint_type", "joint_name", "body_name",
    "axis", "axis_index", "Xtree", "I", "idx_q", "idx_v", "nv_joint", "subtree_nv", "S",
    "root_inertia", "frames", "frame_index", "lower_position_limit", "upper_position_limit", "velocity_limit",
    "effort_limit", "actuated", "limits_source", "damping", "friction", "armature", "joint_friction", "coulomb_smoothing", "warnings"};

const char* joint_type_name(JointType t) {
  switch (t) {
    case JointType::revolute: return "revolute";
    case JointType::prismatic: return "prismatic";
    case JointType::free_flyer: return "free_flyer";
    case JointType::spherical: return "spherical";
  }
  return "";
}

// ------------------------------------------------------------------ C++ -> Python

py::list list3(const Vec3& x) { return py::cast(std::vector<double>{x[0], x[1], x[2]}); }

py::list rows3(const Mat3& E) {
  py::list out;
  for (int r = 0; r < 3; ++r) out.append(list3(E.row(r).transpose()));
  return out;
}

py::list vector_list(const Eigen::VectorXd& x) { return py::cast(std::vector<double>(x.data(), x.data() + x.size())); }

template <class... T>
py::list list_of(const T&... items) {
  py::list out;
  (out.append(items), ...);
  return out;
}

py::list transform_list(const Transform& X) { return list_of(rows3(X.E), list3(X.r)); }

py::list inertia_list(const Inertia& I) { return list_of(I.m, list3(I.h), rows3(I.Io)); }

py::dict model_state(const Model& s) {
  if (s.tree) {  // the tree, and which joints follow which
    py::dict d = model_state(*s.tree);
    py::list mimic;
    for (const MimicJoint& mj : s.mimic) {
      py::dict entry;
      entry["joint"] = mj.joint, entry["mimicked"] = mj.mimicked;
      entry["multiplier"] = mj.multiplier, entry["offset"] = mj.offset;
      mimic.append(entry);
    }
    d["mimic"] = mimic;
    return d;
  }
  py::dict d;
  d["version"] = kStateVersion;
  d["nq"] = s.nq;
  d["nv"] = s.nv;
  d["floating_base"] = s.floating_base;
  d["gravity"] = list3(s.gravity);
  d["parent"] = py::cast(s.parent);
  py::list types, axes, Xtree, I, S, frames;
  for (JointType t : s.joint_type) types.append(joint_type_name(t));
  for (const Vec3& a : s.axis) axes.append(list3(a));
  for (const Transform& X : s.Xtree) Xtree.append(transform_list(X));
  for (const Inertia& Ii : s.I) I.append(inertia_list(Ii));
  for (const Motion& m : s.S) S.append(list_of(list3(m.w), list3(m.v)));
  for (const Frame& f : s.frames) {
    py::dict frame;
    frame["name"] = f.name;
    frame["body"] = f.body;
    frame["X"] = transform_list(f.X);
    frame["link_mass"] = f.link_mass;
    frames.append(frame);
  }
  d["joint_type"] = types;
  d["joint_name"] = py::cast(s.joint_name);
  d["body_name"] = py::cast(s.body_name);
  d["axis"] = axes;
  d["axis_index"] = py::cast(s.axis_index);
  d["Xtree"] = Xtree;
  d["I"] = I;
  d["idx_q"] = py::cast(s.idx_q);
  d["idx_v"] = py::cast(s.idx_v);
  d["nv_joint"] = py::cast(s.nv_joint);
  d["subtree_nv"] = py::cast(s.subtree_nv);
  d["S"] = S;
  d["root_inertia"] = inertia_list(s.root_inertia);
  d["frames"] = frames;
  std::vector<std::pair<int, std::string>> entries;  // (in frame order: the text of a state is reproducible)
  for (const auto& [name, k] : s.frame_index) entries.emplace_back(k, name);
  std::sort(entries.begin(), entries.end());
  py::dict index;
  for (const auto& [k, name] : entries) index[py::str(name)] = k;
  d["frame_index"] = index;
  d["lower_position_limit"] = vector_list(s.lower_position_limit);
  d["upper_position_limit"] = vector_list(s.upper_position_limit);
  d["velocity_limit"] = vector_list(s.velocity_limit);
  d["effort_limit"] = vector_list(s.effort_limit);
  d["limits_source"] = s.limits_source;
  d["actuated"] = py::cast(std::vector<bool>(s.actuated.data(), s.actuated.data() + s.actuated.size()));
  d["damping"] = vector_list(s.damping);
  d["friction"] = vector_list(s.friction);
  d["armature"] = vector_list(s.armature);
  d["joint_friction"] = s.joint_friction;
  d["coulomb_smoothing"] = s.coulomb_smoothing;
  d["warnings"] = py::cast(s.warnings);
  return d;
}

// ------------------------------------------------------------------ Python -> C++ (checked)

[[noreturn]] void bad(const std::string& what) {
  throw InvalidArgument("invalid Model state: " + what + " (not a state written by this version of pyoptc?)");
}

// Entries may be strings "inf", "-inf" (how JSON files spell them): float() reads both.
double number(const py::handle& x, const std::string& what) {
  try {
    return py::float_(py::reinterpret_borrow<py::object>(x)).cast<double>();
  } catch (const py::error_already_set&) {
    bad(what + " is not a number");
  }
}

bool boolean(const py::handle& x, const std::string& what) {
  if (!py::isinstance<py::bool_>(x)) bad(what + " is not true/false");
  return x.cast<bool>();
}

int integer(const py::handle& x, const std::string& what) {
  if (!py::isinstance<py::int_>(x) || py::isinstance<py::bool_>(x)) bad(what + " is not an integer");
  return x.cast<int>();
}

py::list sequence(const py::handle& x, const std::string& what, long size = -1) {
  if (!py::isinstance<py::sequence>(x) || py::isinstance<py::str>(x)) bad(what + " is not a list");
  py::list out(py::reinterpret_borrow<py::sequence>(x));
  if (size >= 0 && static_cast<long>(out.size()) != size)
    bad(what + " has " + std::to_string(out.size()) + " entries, expected " + std::to_string(size));
  return out;
}

Vec3 vec3(const py::handle& x, const std::string& what) {
  const py::list l = sequence(x, what, 3);
  return Vec3(number(l[0], what), number(l[1], what), number(l[2], what));
}

Mat3 mat3(const py::handle& x, const std::string& what) {
  const py::list l = sequence(x, what, 3);
  Mat3 E;
  for (int r = 0; r < 3; ++r) E.row(r) = vec3(l[r], what).transpose();
  return E;
}

Transform transform(const py::handle& x, const std::string& what) {
  const py::list l = sequence(x, what, 2);
  Transform X;
  X.E = mat3(l[0], what + " E");
  X.r = vec3(l[1], what + " r");
  return X;
}

Inertia inertia(const py::handle& x, const std::string& what) {
  const py::list l = sequence(x, what, 3);
  return Inertia(number(l[0], what + " m"), vec3(l[1], what + " h"), mat3(l[2], what + " Io"));
}

template <class T, class F>
std::vector<T> each(const py::handle& x, const std::string& what, long size, F convert) {
  std::vector<T> out;
  int k = 0;
  for (const py::handle& e : sequence(x, what, size)) out.push_back(convert(e, what + "[" + std::to_string(k++) + "]"));
  return out;
}

Eigen::VectorXd vector(const py::handle& x, const std::string& what, long size, bool finite) {
  const py::list l = sequence(x, what, size);
  Eigen::VectorXd out(size);
  for (long k = 0; k < size; ++k) {
    out[k] = number(l[k], what);
    if (std::isnan(out[k]) || (finite && !std::isfinite(out[k]))) bad(what + " has a non-finite entry");
  }
  return out;
}

std::shared_ptr<Model> model_from_state(const py::dict& d) {
  std::set<std::string> known(std::begin(kKeys), std::end(kKeys));
  for (const char* key : kKeys)
    if (!d.contains(key)) bad(std::string("missing field '") + key + "'");
  known.insert("mimic");  // (optional)
  for (const auto& item : d)
    if (!known.count(py::str(item.first).cast<std::string>()))
      bad("unknown field '" + py::str(item.first).cast<std::string>() + "'");
  const int version = integer(d["version"], "version");
  if (version < 1 || version > kStateVersion)
    bad("version " + py::str(d["version"]).cast<std::string>() + ", this pyoptc reads versions 1 to " +
        std::to_string(kStateVersion));

  auto m = std::make_shared<Model>();
  const auto as_int = [](const py::handle& e, const std::string& w) { return integer(e, w); };
  const auto as_str = [](const py::handle& e, const std::string& w) {
    if (!py::isinstance<py::str>(e)) bad(w + " is not a string");
    return e.cast<std::string>();
  };
  m->nq = integer(d["nq"], "nq");
  m->nv = integer(d["nv"], "nv");
  m->floating_base = boolean(d["floating_base"], "floating_base");
  m->gravity = vec3(d["gravity"], "gravity");
  m->parent = each<int>(d["parent"], "parent", -1, as_int);
  const long n = static_cast<long>(m->parent.size());
  for (const std::string& t : each<std::string>(d["joint_type"], "joint_type", n, as_str)) {
    if (t == "revolute") m->joint_type.push_back(JointType::revolute);
    else if (t == "prismatic") m->joint_type.push_back(JointType::prismatic);
    else if (t == "free_flyer") m->joint_type.push_back(JointType::free_flyer);
    else if (t == "spherical") m->joint_type.push_back(JointType::spherical);
    else bad("unknown joint type '" + t + "'");
  }
  m->joint_name = each<std::string>(d["joint_name"], "joint_name", n, as_str);
  m->body_name = each<std::string>(d["body_name"], "body_name", n, as_str);
  m->axis = each<Vec3>(d["axis"], "axis", n, vec3);
  m->axis_index = each<int>(d["axis_index"], "axis_index", n, as_int);
  if (version == 1)
    for (long i = 0; i < n; ++i)
      if (m->axis_index[i] == -1 && joint_nq(m->joint_type[i]) == 1) m->axis_index[i] = coordinate_axis(m->axis[i]);
  m->Xtree = each<Transform>(d["Xtree"], "Xtree", n, transform);
  m->I = each<Inertia>(d["I"], "I", n, inertia);
  m->idx_q = each<int>(d["idx_q"], "idx_q", n, as_int);
  m->idx_v = each<int>(d["idx_v"], "idx_v", n, as_int);
  m->nv_joint = each<int>(d["nv_joint"], "nv_joint", n, as_int);
  m->subtree_nv = each<int>(d["subtree_nv"], "subtree_nv", n, as_int);
  m->S = each<Motion>(d["S"], "S", m->nv, [](const py::handle& e, const std::string& w) {
    const py::list l = sequence(e, w, 2);
    return Motion(vec3(l[0], w + " angular"), vec3(l[1], w + " linear"));
  });
  m->root_inertia = inertia(d["root_inertia"], "root_inertia");
  m->frames = each<Frame>(d["frames"], "frames", -1, [](const py::handle& e, const std::string& w) {
    if (!py::isinstance<py::dict>(e)) bad(w + " is not a dict");
    const py::dict f = py::reinterpret_borrow<py::dict>(e);
    for (const char* key : {"name", "body", "X", "link_mass"})
      if (!f.contains(key)) bad(w + " has no '" + key + "'");
    if (!py::isinstance<py::str>(f["name"])) bad(w + " name is not a string");
    return Frame{f["name"].cast<std::string>(), integer(f["body"], w + " body"), transform(f["X"], w + " X"),
                 number(f["link_mass"], w + " link_mass")};
  });
  if (!py::isinstance<py::dict>(d["frame_index"])) bad("frame_index is not a dict");
  for (const auto& item : py::reinterpret_borrow<py::dict>(d["frame_index"]))
    m->frame_index[py::str(item.first).cast<std::string>()] = integer(item.second, "frame_index entry");
  m->lower_position_limit = vector(d["lower_position_limit"], "lower_position_limit", m->nq, false);
  m->upper_position_limit = vector(d["upper_position_limit"], "upper_position_limit", m->nq, false);
  m->velocity_limit = vector(d["velocity_limit"], "velocity_limit", m->nv, false);
  m->effort_limit = vector(d["effort_limit"], "effort_limit", m->nv, false);
  const std::vector<bool> actuated =
      each<bool>(d["actuated"], "actuated", m->nv, [](const py::handle& x, const std::string& w) { return boolean(x, w); });
  m->limits_source = py::str(d["limits_source"]).cast<std::string>();
  m->actuated.resize(m->nv);
  for (int k = 0; k < m->nv; ++k) m->actuated[k] = actuated[k];
  m->damping = vector(d["damping"], "damping", m->nv, true);
  m->friction = vector(d["friction"], "friction", m->nv, true);
  m->armature = vector(d["armature"], "armature", m->nv, true);
  m->joint_friction = boolean(d["joint_friction"], "joint_friction");
  m->coulomb_smoothing = number(d["coulomb_smoothing"], "coulomb_smoothing");
  m->warnings = each<std::string>(d["warnings"], "warnings", -1, as_str);

  // The tree and what is derived from it must be consistent (the algorithms index with these).
  if (m->frames.empty()) bad("no frames (the root link is frame 0)");
  int nq = 0, nv = 0;
  std::vector<int> subtree(n);
  for (long i = 0; i < n; ++i) {
    const std::string at = " of body " + std::to_string(i);
    if (m->parent[i] < -1 || m->parent[i] >= i) bad("parent" + at + " is not an earlier body (depth-first order)");
    const bool free = m->joint_type[i] == JointType::free_flyer;
    if (free && (i != 0 || m->parent[i] != -1 || !m->floating_base)) bad("free_flyer joint" + at + " is not the floating root");
    const int nqj = joint_nq(m->joint_type[i]), nvj = joint_nv(m->joint_type[i]);
    if (m->idx_q[i] != nq || m->idx_v[i] != nv || m->nv_joint[i] != nvj)
      bad("idx_q / idx_v / nv_joint" + at + " do not follow the joint types");
    if (m->joint_type[i] == JointType::spherical)
      for (int k = 0; k < 3; ++k)
        if (m->S[nv + k].w != Vec3::Unit(k) || !m->S[nv + k].v.isZero() || m->axis_index[i] != -1)
          bad("S / axis_index" + at + " is not a spherical joint's (e_k, 0) columns");
    for (int k = 0; k < nvj && nqj == 1; ++k) {
      const Vec3& a = m->axis[i];
      const bool revolute = m->joint_type[i] == JointType::revolute;
      const Motion& s = m->S[nv];
      if (!(std::abs(a.norm() - 1.0) < 1e-9) || (revolute ? (s.w != a || !s.v.isZero()) : (s.v != a || !s.w.isZero())))
        bad("axis / S" + at + " is not a unit axis matching the joint type");
      if (m->axis_index[i] != coordinate_axis(a)) bad("axis_index" + at + " does not match its axis");
    }
    nq += nqj, nv += nvj;
    subtree[i] = nvj;
  }
  if (m->floating_base && (n == 0 || m->joint_type[0] != JointType::free_flyer)) bad("floating_base without a free_flyer root");
  for (long i = n - 1; i > 0; --i)
    if (m->parent[i] >= 0) subtree[m->parent[i]] += subtree[i];
  if (subtree != m->subtree_nv) bad("subtree_nv does not match the tree");
  if (nq != m->nq || nv != m->nv) bad("nq / nv do not match the joints");
  if (m->frame_index.size() != m->frames.size()) bad("frame_index and frames differ in size");
  for (size_t k = 0; k < m->frames.size(); ++k) {
    const Frame& f = m->frames[k];
    if (f.body < -1 || f.body >= n) bad("frame '" + f.name + "' is attached to a body that does not exist");
    const auto it = m->frame_index.find(f.name);
    if (it == m->frame_index.end() || it->second != static_cast<int>(k)) bad("frame_index does not match frames");
  }
  if (!(m->coulomb_smoothing >= 0 && std::isfinite(m->coulomb_smoothing))) bad("coulomb_smoothing must be finite and >= 0");
  set_derived_fields(*m);  // (derived from checked fields, so not in the state)
  if (!d.contains("mimic")) return m;
  const std::vector<MimicJoint> mimic =
      each<MimicJoint>(d["mimic"], "mimic", -1, [&](const py::handle& e, const std::string& w) {
        if (!py::isinstance<py::dict>(e)) bad(w + " is not a dict");
        const py::dict f = py::reinterpret_borrow<py::dict>(e);
        for (const char* key : {"joint", "mimicked", "multiplier", "offset"})
          if (!f.contains(key)) bad(w + " has no '" + key + "'");
        return MimicJoint{as_str(f["joint"], w + " joint"), as_str(f["mimicked"], w + " mimicked"),
                          number(f["multiplier"], w + " multiplier"), number(f["offset"], w + " offset")};
      });
  if (mimic.empty()) return m;
  try {
    return std::const_pointer_cast<Model>(with_mimic(*m, mimic));
  } catch (const std::exception& e) {
    bad(std::string("mimic: ") + e.what());
  }
}

}  // namespace

void expose_pickle(py::module_& m) {
  auto model = py::reinterpret_borrow<py::class_<Model, ModelPtr>>(m.attr("Model"));
  model.def(py::pickle([](const Model& s) { return model_state(s); },
                       [](const py::dict& d) { return model_from_state(d); }));
  model.def("to_state", &model_state, R"doc(Every parameter of the model as plain data (a dict of numbers,
strings and lists; what pickle stores). Model.from_state(d) rebuilds an identical model.)doc");
  model.def_static("from_state", &model_from_state, py::arg("state"), R"doc(The model described by
Model.to_state(); ValueError naming the field when the state is inconsistent or from another version.)doc");
}

}  // namespace pyoptc::bind
