// Model pickling: every field of the C++ Model as plain Python data (ints, floats, strings, lists, dicts),
// so any model pickles (URDF-loaded, ModelBuilder, DH, reduced, copy_with) without its URDF text, and
// the same state is what pyoptc.ocp writes into a problem's JSON/YAML description.
//
// A state may come from someone else's file (a problem or study description holds one), so it is data
// to check, never trusted: each entry must have its type (numbers are int or float, not bool; the
// strings "inf", "-inf", "nan" are how JSON files spell those; integers fit an int), the sizes must
// agree, and the model it describes goes through validate_model (validate.hpp), the check every
// model built by ModelBuilder passes too: a depth-first tree whose derived fields (dof indices,
// subtree sizes, motion subspace, axis indices, frame index) follow from it, and physical numbers.
// A hand-edited or corrupt state gives a ValueError naming the field, never an out-of-range access
// nor a model that from_urdf would refuse.
#include <algorithm>
#include <climits>
#include <cmath>
#include <set>

#include <pybind11/stl.h>

#include "arrays.hpp"
#include "pyoptc/mimic.hpp"
#include "pyoptc/validate.hpp"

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

// Entries are numbers (int or float, not bool), or the strings "inf", "-inf", "nan" (how JSON files
// spell them).
double number(const py::handle& x, const std::string& what) {
  if (py::isinstance<py::bool_>(x)) bad(what + " is not a number (got true/false)");
  if (py::isinstance<py::str>(x)) {
    std::string text = x.cast<std::string>();
    std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
    if (text == "inf" || text == "+inf" || text == "infinity") return std::numeric_limits<double>::infinity();
    if (text == "-inf" || text == "-infinity") return -std::numeric_limits<double>::infinity();
    if (text == "nan") return std::numeric_limits<double>::quiet_NaN();
    bad(what + " is not a number (the string '" + x.cast<std::string>().substr(0, 40) + "')");
  }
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

// An int of C++'s range (an index, a size); a Python int beyond it is an error naming the field.
int integer(const py::handle& x, const std::string& what) {
  if (!py::isinstance<py::int_>(x) || py::isinstance<py::bool_>(x)) bad(what + " is not an integer");
  int overflow = 0;
  const long long value = PyLong_AsLongLongAndOverflow(x.ptr(), &overflow);
  if (overflow || value < INT_MIN || value > INT_MAX)
    bad(what + " = " + py::str(x).cast<std::string>().substr(0, 40) + " is out of range (an index or a size)");
  return static_cast<int>(value);
}

std::string text(const py::handle& x, const std::string& what) {
  if (!py::isinstance<py::str>(x)) bad(what + " is not a string");
  return x.cast<std::string>();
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
  const auto as_str = [](const py::handle& e, const std::string& w) { return text(e, w); };
  m->nq = integer(d["nq"], "nq");
  m->nv = integer(d["nv"], "nv");
  if (m->nq < 0 || m->nv < 0) bad("nq / nv must be >= 0");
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
    return Frame{text(f["name"], w + " name"), integer(f["body"], w + " body"), transform(f["X"], w + " X"),
                 number(f["link_mass"], w + " link_mass")};
  });
  if (!py::isinstance<py::dict>(d["frame_index"])) bad("frame_index is not a dict");
  for (const auto& item : py::reinterpret_borrow<py::dict>(d["frame_index"]))
    m->frame_index[text(item.first, "frame_index key")] = integer(item.second, "frame_index entry");
  m->lower_position_limit = vector(d["lower_position_limit"], "lower_position_limit", m->nq, false);
  m->upper_position_limit = vector(d["upper_position_limit"], "upper_position_limit", m->nq, false);
  m->velocity_limit = vector(d["velocity_limit"], "velocity_limit", m->nv, false);
  m->effort_limit = vector(d["effort_limit"], "effort_limit", m->nv, false);
  const std::vector<bool> actuated =
      each<bool>(d["actuated"], "actuated", m->nv, [](const py::handle& x, const std::string& w) { return boolean(x, w); });
  m->limits_source = text(d["limits_source"], "limits_source");
  m->actuated.resize(m->nv);
  for (int k = 0; k < m->nv; ++k) m->actuated[k] = actuated[k];
  m->damping = vector(d["damping"], "damping", m->nv, true);
  m->friction = vector(d["friction"], "friction", m->nv, true);
  m->armature = vector(d["armature"], "armature", m->nv, true);
  m->joint_friction = boolean(d["joint_friction"], "joint_friction");
  m->coulomb_smoothing = number(d["coulomb_smoothing"], "coulomb_smoothing");
  m->warnings = each<std::string>(d["warnings"], "warnings", -1, as_str);

  // The check every model passes (the builder's too); triangle-inequality notes become warnings unless
  // the state carries the builder's own.
  std::vector<std::string> notes;
  try {
    validate_model(*m, &notes);
  } catch (const ModelError& e) {
    bad(e.what());
  }
  const bool noted = std::any_of(m->warnings.begin(), m->warnings.end(),
                                 [](const std::string& w) { return w.find("triangle inequality") != std::string::npos; });
  if (!noted) m->warnings.insert(m->warnings.end(), notes.begin(), notes.end());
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
