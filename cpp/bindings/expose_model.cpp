// Model (read-only view of the immutable C++ model), ModelBuilder, URDF loading.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "pyoptc/aba.hpp"
#include "pyoptc/builder.hpp"
#include "pyoptc/mimic.hpp"
#include "pyoptc/urdf.hpp"

namespace pyoptc::bind {


// A path (str, bytes, os.PathLike) or XML text (str or UTF-8 bytes) as a std::string.
static std::string path_or_text(const py::object& source) {
  if (py::isinstance<py::bytes>(source) || py::isinstance<py::bytearray>(source))
    return std::string(py::bytes(source));  // XML text or a path, as the bytes are
  if (py::isinstance<py::str>(source)) return source.cast<std::string>();
  const py::object fspath = py::module_::import("os").attr("fspath");
  py::object path;
  try {
    path = fspath(source);
  } catch (py::error_already_set&) {
    throw InvalidArgument("path_or_xml must be a file path or the URDF XML text (str or bytes), got " +
                          std::string(py::str(py::type::of(source).attr("__name__"))));
  }
  return py::isinstance<py::bytes>(path) ? std::string(py::bytes(path)) : path.cast<std::string>();
}

// A scalar (any real number type, numpy scalars included) for every joint, or an (nv,) array.
static Eigen::VectorXd to_vector_or_scalar(const py::object& x, const std::string& name, long nv) {
  const py::object array = py::module_::import("numpy").attr("asarray")(x);
  if (array.attr("ndim").cast<int>() == 0) return Eigen::VectorXd::Constant(nv, to_vector(array.attr("reshape")(1), name, 1)[0]);
  return to_vector(x, name, nv);
}

// Limits: a scalar (every coordinate) or (n,) numbers; inf allowed (no limit), NaN left to the library.
static Eigen::VectorXd to_limits(const py::object& x, const std::string& name, long n) {
  const py::object numpy = py::module_::import("numpy");
  py::object array;
  try {
    array = numpy.attr("asarray")(x, "float64");
  } catch (const py::error_already_set&) {
    throw InvalidArgument(name + " must be a number or " + std::to_string(n) + " numbers (inf: no limit)");
  }
  if (array.attr("ndim").cast<int>() == 0) array = numpy.attr("full")(n, array);
  if (array.attr("ndim").cast<int>() != 1 || array.attr("shape").cast<py::tuple>()[0].cast<long>() != n)
    throw InvalidArgument(name + " must be a number or " + std::to_string(n) + " numbers, got shape " +
                          std::string(py::str(array.attr("shape"))));
  return array.cast<Eigen::VectorXd>();
}

// Hands the model to Python, turning its build warnings into Python UserWarnings.
static ModelPtr to_python(std::shared_ptr<const Model> m) {
  for (const std::string& w : m->warnings)
    if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 2) < 0) throw py::error_already_set();
  return std::const_pointer_cast<Model>(m);
}

// The transform parent -> child of a pose given as a (4, 4) matrix `name`, or as xyz (3,) [m] and
// rpy (3,) [rad] (URDF's convention), each defaulting to zero; not both.
static Transform placement_of(const py::object& pose, const py::object& xyz, const py::object& rpy, const char* name) {
  if (!pose.is_none() && (!xyz.is_none() || !rpy.is_none()))
    throw InvalidArgument(std::string("give either ") + name + " (4x4) or xyz/rpy, not both");
  if (!pose.is_none()) {
    const Eigen::Matrix4d T = to_mat4(pose, name);
    if (T.row(3) != Eigen::RowVector4d(0, 0, 0, 1))
      throw InvalidArgument(std::string(name) + " must be a homogeneous pose: its last row [0, 0, 0, 1]");
    return Transform::from_pose(T.topLeftCorner<3, 3>(), T.topRightCorner<3, 1>());
  }
  return Transform::from_pose(rpy.is_none() ? Mat3::Identity() : rotation_from_rpy(to_vec3(rpy, "rpy")),
                              xyz.is_none() ? Vec3::Zero() : to_vec3(xyz, "xyz"));
}

static LinkJoint parse_joint(const std::string& s) {
  if (s == "fixed") return LinkJoint::fixed;
  if (s == "revolute") return LinkJoint::revolute;
  if (s == "continuous") return LinkJoint::continuous;
  if (s == "prismatic") return LinkJoint::prismatic;
  if (s == "spherical" || s == "ball") return LinkJoint::spherical;
  throw InvalidArgument("unknown joint type '" + s + "' (expected revolute, continuous, prismatic, spherical or fixed)");
}

static const char* joint_type_name(JointType t) {
  switch (t) {
    case JointType::revolute: return "revolute";
    case JointType::prismatic: return "prismatic";
    case JointType::free_flyer: return "free_flyer";
    case JointType::spherical: return "spherical";
  }
  return "";
}

// The bodies of the model's coordinates: the movable joints (the floating root excluded), and with mimic
// joints only the independent ones.
static std::vector<int> joint_bodies(const Model& s) {
  std::vector<int> out;
  if (s.tree) {
    for (int i : s.independent_body)
      if (s.joint_type[i] != JointType::free_flyer) out.push_back(i);
    return out;
  }
  for (int i = 0; i < s.n_bodies(); ++i)
    if (s.joint_type[i] != JointType::free_flyer) out.push_back(i);
  return out;
}

// A per-body property for those joints.
template <class T>
static std::vector<T> per_joint(const Model& s, const std::vector<T>& per_body) {
  std::vector<T> out;
  for (int i : joint_bodies(s)) out.push_back(per_body[i]);
  return out;
}

// Index in q (or v) of each of those joints (with mimic joints: in the independent coordinates).
static std::vector<int> joint_index(const Model& s, bool q) {
  std::vector<int> out;
  for (int i : joint_bodies(s)) {
    const int k = q ? s.idx_q[i] : s.idx_v[i];
    out.push_back(!s.tree ? k : q ? s.mimic_source_q[k] : s.mimic_source_v[k]);
  }
  return out;
}

void expose_model(py::module_& m) {
  // aba's singularity threshold, also read by the CasADi twin (pyoptc/symbolic/aba.py).
  m.attr("SINGULAR_PIVOT_RATIO") = singular_pivot_ratio;

  py::class_<Model, ModelPtr> model(m, "Model", R"doc(
Kinematic-tree robot model, immutable once built (safe to share between threads).

Make one with Model.from_urdf, Model.from_dh or ModelBuilder. Fixed joints are merged into
the parent body; every URDF link remains a frame (frame_names).)doc");
  model
      .def_static(
          "from_urdf",
          [](const py::object& source, bool floating_base, const py::object& gravity, bool joint_friction,
             bool repair_inertia, const std::vector<std::string>& passive_joints, bool mimic, long long max_bytes) {
            UrdfOptions options;
            options.mimic = mimic;
            if (max_bytes <= 0) throw InvalidArgument("max_bytes must be > 0, got " + std::to_string(max_bytes));
            options.max_bytes = static_cast<std::size_t>(max_bytes);
            options.passive_joints = passive_joints;
            options.floating_base = floating_base;
            if (!gravity.is_none()) options.gravity = to_vec3(gravity, "gravity");
            options.joint_friction = joint_friction;
            options.repair_inertia = repair_inertia;
            const std::string text = path_or_text(source);
            std::shared_ptr<const Model> model;
            {
              py::gil_scoped_release release;
              model = model_from_urdf(text, options);
            }
            return to_python(model);
          },
          py::arg("path_or_xml"), py::arg("floating_base") = false, py::arg("gravity") = py::none(),
          py::arg("joint_friction") = false, py::arg("repair_inertia") = false,
          py::arg("passive_joints") = std::vector<std::string>{}, py::arg("mimic") = false, py::kw_only(),
          py::arg("max_bytes") = static_cast<long long>(UrdfOptions().max_bytes),
          R"doc(Load a URDF file (path, str or bytes) or URDF XML text (str or bytes, UTF-8).

floating_base: add a free-flyer root joint (q += 7 [x y z qx qy qz qw], v += 6 [linear, angular] in the base frame).
gravity: (3,) [m/s^2] in the world frame, default [0, 0, -9.81].
joint_friction: apply the URDF <dynamics damping= friction=> (viscous, Coulomb) in rnea/aba.
repair_inertia: a link inertia that no rigid body can have (a negative principal moment, or
  principal moments I1 + I2 < I3) is replaced by the nearest physical one: same principal axes,
  principal moments projected (Euclidean) onto the physical cone {I_i + I_j >= I_k} (so >= 0),
  the nearest valid inertia in the Frobenius norm; one warning per repaired link in
  model.warnings. Without it a negative principal moment is an error, a triangle violation a
  warning. Round-off (|negative moment| <= 1e-9 max|I| + 1e-12 kg m^2) is accepted as is.
passive_joints: names of joints without a motor (model.actuated False; URDF has no such notion).
mimic: honour <mimic joint= multiplier= offset=>: the pair has one coordinate (see Model.with_mimic);
  False (default, as Pinocchio's): a mimic joint is an independent joint, with a warning naming it.
max_bytes: the largest file read (default 64 MiB); a path must name a regular file (devices, FIFOs
and folders are refused: a file may come from someone else).
Geometry is not read: a file whose only defects are in <visual>, <collision> or <material>
(e.g. an unknown geometry type) loads, with one warning per refused element naming its link.
Raises URDFError (a ValueError) naming the problem for malformed or non-physical files.)doc")
      .def(
          "copy_with",
          [](const Model& self, const py::object& gravity, const py::object& damping, const py::object& friction,
             const py::object& armature, const py::object& joint_friction, const py::object& coulomb_smoothing,
             const py::object& passive_joints, const py::object& effort_limit, const py::object& velocity_limit,
             const py::object& lower_position_limit, const py::object& upper_position_limit) {
            ModelChanges changes;
            if (!passive_joints.is_none()) {
              if (py::isinstance<py::str>(passive_joints))
                throw InvalidArgument("passive_joints must be a list of joint names, got a string");
              changes.passive_joints = passive_joints.cast<std::vector<std::string>>();
            }
            if (!effort_limit.is_none()) changes.effort_limit = to_limits(effort_limit, "effort_limit", self.nv);
            if (!velocity_limit.is_none()) changes.velocity_limit = to_limits(velocity_limit, "velocity_limit", self.nv);
            if (!lower_position_limit.is_none())
              changes.lower_position_limit = to_limits(lower_position_limit, "lower_position_limit", self.nq);
            if (!upper_position_limit.is_none())
              changes.upper_position_limit = to_limits(upper_position_limit, "upper_position_limit", self.nq);
            if (!gravity.is_none()) changes.gravity = to_vec3(gravity, "gravity");
            if (!damping.is_none()) changes.damping = to_vector_or_scalar(damping, "damping", self.nv);
            if (!friction.is_none()) changes.friction = to_vector_or_scalar(friction, "friction", self.nv);
            if (!armature.is_none()) changes.armature = to_vector_or_scalar(armature, "armature", self.nv);
            if (!joint_friction.is_none()) changes.joint_friction = joint_friction.cast<bool>();
            if (!coulomb_smoothing.is_none())
              changes.coulomb_smoothing = to_vector(py::make_tuple(coulomb_smoothing), "coulomb_smoothing", 1)[0];
            return std::const_pointer_cast<Model>(with_parameters(self, changes));
          },
          py::arg("gravity") = py::none(), py::arg("damping") = py::none(), py::arg("friction") = py::none(),
          py::arg("armature") = py::none(), py::arg("joint_friction") = py::none(),
          py::arg("coulomb_smoothing") = py::none(), py::arg("passive_joints") = py::none(),
          py::arg("effort_limit") = py::none(), py::arg("velocity_limit") = py::none(),
          py::arg("lower_position_limit") = py::none(), py::arg("upper_position_limit") = py::none(),
          R"doc(A copy of this model with some parameters changed (the model itself is immutable).

gravity (3,) [m/s^2]; damping (nv,) viscous b [N m s/rad]; friction (nv,) Coulomb c [N m];
armature (nv,) rotor inertia [kg m^2] added to M's diagonal (a scalar sets every joint);
joint_friction: apply b v + c sign(v) in rnea/aba (off by default);
coulomb_smoothing eps [rad/s]: use c tanh(v / eps) instead of c sign(v) (0: exact sign);
passive_joints: the joints without a motor (a list of names; every other joint is actuated);
effort_limit, velocity_limit (nv,) [N m | N, rad/s | m/s] >= 0 and lower_position_limit,
upper_position_limit (nq,) [rad | m]: limits, inf for none (a scalar sets every joint; a
floating base keeps its own). Values must be finite and >= 0 except limits (inf allowed, NaN
not) — ValueError naming the argument.)doc")
      .def_property_readonly("nq", [](const Model& s) { return s.nq; }, "Number of position coordinates.")
      .def_property_readonly("nv", [](const Model& s) { return s.nv; }, "Number of velocity coordinates.")
      .def_property_readonly("floating_base", [](const Model& s) { return s.floating_base; },
                             "True when the root moves freely (q starts with [x, y, z, qx, qy, qz, qw]).")
      .def_property_readonly("gravity", [](const Model& s) { return Eigen::Vector3d(s.gravity); }, "(3,) [m/s^2]")
      .def_property_readonly("n_bodies", &Model::n_bodies, "Moving bodies (one per movable joint, plus a floating base).")
      .def_property_readonly("root_link", [](const Model& s) { return s.frames[0].name; }, "Name of the root link.")
      .def_property_readonly("joint_names", [](const Model& s) { return per_joint(s, s.joint_name); },
                             "Movable joints in q order (the floating root excluded).")
      .def_property_readonly("idx_q", [](const Model& s) { return joint_index(s, true); },
                             "Index in q of each joint of joint_names.")
      .def_property_readonly("idx_v", [](const Model& s) { return joint_index(s, false); },
                             "Index in v (and tau) of each joint of joint_names.")
      .def_property_readonly("quaternion_indices", [](const Model& s) { return s.quaternion_q; },
                             "Where each unit quaternion [qx, qy, qz, qw] starts in q: the floating base's (3) and each "
                             "spherical joint's.")
      .def_property_readonly(
          "mimic_joints",
          [](const Model& s) {
            std::vector<std::tuple<std::string, std::string, double, double>> out;
            for (const MimicJoint& mj : s.mimic) out.emplace_back(mj.joint, mj.mimicked, mj.multiplier, mj.offset);
            return out;
          },
          "(joint, mimicked, multiplier, offset) of each mimic joint, q_joint = multiplier q_mimicked + offset "
          "(empty without).")
      .def_property_readonly(
          "tree", [](const Model& s) -> py::object { return s.tree ? py::cast(std::const_pointer_cast<Model>(s.tree)) : py::none(); },
          "With mimic joints: the same tree with every joint its own coordinate (whose dynamics this model's are,\n"
          "mapped: tau = G^T tau_tree, M = G^T M_tree G); None without. The body_* properties are its.")
      .def_property_readonly(
          "coordinate_map",
          [](const Model& s) -> py::object {
            if (!s.tree) return py::none();
            py::dict d;
            d["source_q"] = s.mimic_source_q, d["multiplier_q"] = s.mimic_multiplier_q;
            d["offset_q"] = Eigen::VectorXd(s.mimic_offset);
            d["source_v"] = s.mimic_source_v, d["multiplier_v"] = s.mimic_multiplier_v;
            d["independent_q"] = s.independent_q, d["independent_v"] = s.independent_v;
            return std::move(d);
          },
          "With mimic joints, the map to the tree's coordinates: q_tree[k] = offset_q[k] + multiplier_q[k] *\n"
          "q[source_q[k]], v_tree[k] = multiplier_v[k] * v[source_v[k]]; q = q_tree[independent_q]. None without.")
      .def(
          "with_mimic",
          [](const Model& self, const py::dict& joints) {
            std::vector<MimicJoint> mimic;
            for (const auto& item : joints) {
              MimicJoint mj;
              mj.joint = py::str(item.first).cast<std::string>();
              if (py::isinstance<py::str>(item.second)) {
                mj.mimicked = item.second.cast<std::string>();
              } else {
                const auto t = item.second.cast<py::tuple>();
                if (t.size() < 1 || t.size() > 3)
                  throw InvalidArgument("with_mimic: give {joint: mimicked} or {joint: (mimicked, multiplier, offset)}");
                mj.mimicked = t[0].cast<std::string>();
                if (t.size() > 1) mj.multiplier = t[1].cast<double>();
                if (t.size() > 2) mj.offset = t[2].cast<double>();
              }
              mimic.push_back(mj);
            }
            return std::const_pointer_cast<Model>(with_mimic(self, mimic));
          },
          py::arg("joints"),
          R"doc(A NEW model in which joints follow others: {joint: mimicked} or {joint: (mimicked, multiplier,
offset)}, q_joint = multiplier q_mimicked + offset (URDF <mimic>; Model.from_urdf(..., mimic=True) reads
them). The pair has one coordinate (the mimicked joint's) in every algorithm: q, v, tau, M and the
Jacobians are of the independent joints (tau = G^T tau_tree, M = G^T M_tree G, J = J_tree G with
v_tree = G v); forward dynamics solves with M. The independent joint's position and velocity limits
are narrowed to what its mimic joints' limits allow. ValueError for an unknown joint, a cycle, or a
joint that is not revolute or prismatic.)doc")
      .def_property_readonly(
          "frame_names",
          [](const Model& s) {
            std::vector<std::string> names;
            for (const Frame& f : s.frames) names.push_back(f.name);
            return names;
          },
          "Every URDF link, depth-first, then the frames added by add_frame.")
      .def_property_readonly("lower_position_limit", [](const Model& s) { return Eigen::VectorXd(s.lower_position_limit); }, "(nq,)")
      .def_property_readonly("upper_position_limit", [](const Model& s) { return Eigen::VectorXd(s.upper_position_limit); }, "(nq,)")
      .def_property_readonly("velocity_limit", [](const Model& s) { return Eigen::VectorXd(s.velocity_limit); }, "(nv,)")
      .def_property_readonly("effort_limit", [](const Model& s) { return Eigen::VectorXd(s.effort_limit); }, "(nv,)")
      .def_property_readonly("limits_source", [](const Model& s) { return s.limits_source; },
                             "Where the limits were given: \"URDF\", \"ModelBuilder\" or \"copy_with\" (for messages).")
      .def_property_readonly("actuated", [](const Model& s) { return Eigen::Matrix<bool, Eigen::Dynamic, 1>(s.actuated); },
                             "(nv,) bool: False for a passive joint (no motor, its force is always 0) and for a "
                             "floating base's 6 coordinates.")
      .def_property_readonly("damping", [](const Model& s) { return Eigen::VectorXd(s.damping); }, "(nv,) viscous [N m s/rad]")
      .def_property_readonly("friction", [](const Model& s) { return Eigen::VectorXd(s.friction); }, "(nv,) Coulomb [N m]")
      .def_property_readonly("armature", [](const Model& s) { return Eigen::VectorXd(s.armature); }, "(nv,) rotor inertia [kg m^2]")
      .def_property_readonly("joint_friction", [](const Model& s) { return s.joint_friction; },
                             "Whether damping and friction act in rnea/aba (see copy_with).")
      .def_property_readonly("coulomb_smoothing", [](const Model& s) { return s.coulomb_smoothing; },
                             "eps [rad/s] of c tanh(v / eps); 0: exact c sign(v).")
      .def_property_readonly("total_mass", &Model::total_mass, "[kg], all links")
      .def_property_readonly("warnings", [](const Model& s) { return s.warnings; },
                             "Doubtful input found while building (also issued as UserWarning).")
      .def("frame_mass", [](const Model& s, const std::string& name) { return s.frames[s.frame_id(name)].link_mass; },
           py::arg("frame"), "Mass [kg] of one URDF link.")
      .def(
          "add_frame",
          [](const Model& self, const std::string& name, const std::string& parent_frame, const py::object& placement,
             const py::object& xyz, const py::object& rpy) {
            return std::const_pointer_cast<Model>(with_frame(self, name, parent_frame, placement_of(placement, xyz, rpy, "placement")));
          },
          py::arg("name"), py::arg("parent_frame"), py::arg("placement") = py::none(), py::kw_only(),
          py::arg("xyz") = py::none(), py::arg("rpy") = py::none(),
          R"doc(A NEW model with one more frame (this model is immutable): `name`, rigidly attached to the frame
`parent_frame` (a link, or a frame added before) at `placement`, the (4, 4) pose of the new frame in the
parent frame (or xyz (3,) [m] and rpy (3,) [rad], URDF's convention; default: the parent frame itself).

The frame is massless (frame_mass 0) and usable wherever a frame name is: frame_pose, frame_jacobian,
frame_velocity, frame_acceleration, fext, operational_space, pyoptc.symbolic, the OCP's goals,
waypoints and contacts; it is part of the model's state (pickling, to_state) and survives lock_joints.
Example, a sole 2 cm under the ankle: ``model.add_frame("sole", "l_ankle", xyz=[0, 0, -0.02])``.
ValueError for a taken name, an unknown parent, or a placement that is not a finite rigid motion.)doc")
      .def("has_frame", [](const Model& s, const std::string& name) { return s.frame_index.count(name) > 0; })
      // Parameters of the tree, for the CasADi mirror (pyoptc.symbolic) and for users.
      .def_property_readonly("body_parents", [](const Model& s) { return s.parent; }, "Parent body of each body (-1: world).")
      .def_property_readonly(
          "body_joint_types",
          [](const Model& s) {
            std::vector<std::string> t;
            for (JointType j : s.joint_type) t.push_back(joint_type_name(j));
            return t;
          },
          "Joint type of each body: \"revolute\", \"prismatic\", \"spherical\" or \"free_flyer\" (the floating root).")
      .def_property_readonly("body_joint_names", [](const Model& s) { return s.joint_name; }, "Joint of each body.")
      .def_property_readonly("body_names", [](const Model& s) { return s.body_name; }, "Link name of each body.")
      .def_property_readonly("body_axes", [](const Model& s) { return s.axis; }, "Unit joint axis of each body, body frame.")
      .def_property_readonly("body_idx_q", [](const Model& s) { return s.idx_q; }, "First index in q of each body's joint.")
      .def_property_readonly("body_idx_v", [](const Model& s) { return s.idx_v; }, "First index in v of each body's joint.")
      .def_property_readonly("body_nv", [](const Model& s) { return s.nv_joint; }, "Velocity coordinates of each body's joint.")
      .def_property_readonly("body_subtree_nv", [](const Model& s) { return s.subtree_nv; },
                             "Dofs of each body's subtree: v[idx_v[i] : idx_v[i] + subtree_nv[i]] (depth-first order).")
      .def_property_readonly(
          "body_tree_transforms",
          [](const Model& s) {
            std::vector<std::pair<Mat3, Vec3>> X;
            for (const Transform& x : s.Xtree) X.emplace_back(x.E, x.r);
            return X;
          },
          "Xtree of each body as (E, r): parent body frame -> joint frame (Featherstone).")
      .def_property_readonly(
          "body_inertias",
          [](const Model& s) {
            std::vector<std::tuple<double, Vec3, Mat3>> out;
            for (const Inertia& I : s.I) out.emplace_back(I.m, I.h, I.Io);
            return out;
          },
          "Each body's spatial inertia as (m, h = m c, Io about the body origin), body frame.")
      .def_property_readonly(
          "root_inertia",
          [](const Model& s) { return std::make_tuple(s.root_inertia.m, s.root_inertia.h, s.root_inertia.Io); },
          "(m, h, Io) of the links fixed to the world (fixed base).")
      .def_property_readonly(
          "motion_subspace",
          [](const Model& s) {
            Eigen::Matrix<double, Eigen::Dynamic, 6> S(s.nv, 6);
            for (int k = 0; k < s.nv; ++k) S.row(k) = s.S[k].to_vector().transpose();
            return S;
          },
          "(nv, 6): row k is column k of S in its body frame, [linear; angular].")
      .def("frame_body", [](const Model& s, const std::string& name) { return s.frames[s.frame_id(name)].body; },
           py::arg("frame"), "Body a frame is attached to (-1: the world).")
      .def(
          "frame_transform",
          [](const Model& s, const std::string& name) {
            const Transform& X = s.frames[s.frame_id(name)].X;
            return std::make_pair(Mat3(X.E), Vec3(X.r));
          },
          py::arg("frame"), "(E, r): body frame -> this frame (Featherstone).")
      .def("__repr__", [](const Model& s) {
        return "Model(nq=" + std::to_string(s.nq) + ", nv=" + std::to_string(s.nv) + ", bodies=" +
               std::to_string(s.n_bodies()) + ", frames=" + std::to_string(s.frames.size()) +
               ", floating_base=" + (s.floating_base ? "True" : "False") +
               (s.mimic.empty() ? "" : ", mimic_joints=" + std::to_string(s.mimic.size())) + ")";
      });

  py::class_<ModelBuilder>(m, "ModelBuilder", R"doc(
Builds a Model link by link, without a URDF file.

ModelBuilder(root="base", mass=0, com=[0, 0, 0], inertia=zeros(3, 3), repair_inertia=False) starts
with the root link; repair_inertia as in Model.from_urdf (for every link added).)doc")
      .def(py::init([](const std::string& root, double mass, const py::object& com, const py::object& inertia,
                       bool repair_inertia) {
             return ModelBuilder(root, mass, com.is_none() ? Vec3::Zero() : to_vec3(com, "com"),
                                 inertia.is_none() ? Mat3::Zero() : to_mat3(inertia, "inertia"), repair_inertia);
           }),
           py::arg("root") = "base", py::arg("mass") = 0.0, py::arg("com") = py::none(),
           py::arg("inertia") = py::none(), py::arg("repair_inertia") = false)
      .def(
          "add_link",
          [](ModelBuilder& b, const std::string& name, const std::string& parent, const std::string& joint,
             const py::object& axis, const py::object& origin, const py::object& xyz, const py::object& rpy,
             double mass, const py::object& com, const py::object& inertia, const std::string& joint_name,
             double lower, double upper, double velocity, double effort, double damping, double friction,
             bool actuated) {
            LinkSpec spec;
            spec.name = name;
            spec.parent = parent;
            spec.joint = parse_joint(joint);
            spec.joint_name = joint_name;
            spec.axis = to_vec3(axis, "axis");
            spec.origin = placement_of(origin, xyz, rpy, "origin");
            spec.mass = mass;
            spec.com = com.is_none() ? Vec3::Zero() : to_vec3(com, "com");
            spec.inertia = inertia.is_none() ? Mat3::Zero() : to_mat3(inertia, "inertia");
            spec.lower = lower, spec.upper = upper, spec.velocity = velocity, spec.effort = effort;
            spec.damping = damping, spec.friction = friction;
            spec.actuated = actuated;
            b.add_link(std::move(spec));
          },
          py::arg("name"), py::arg("parent"), py::arg("joint") = "fixed",
          py::arg("axis") = std::vector<double>{0, 0, 1}, py::arg("origin") = py::none(), py::arg("xyz") = py::none(),
          py::arg("rpy") = py::none(), py::arg("mass") = 0.0, py::arg("com") = py::none(),
          py::arg("inertia") = py::none(), py::arg("joint_name") = "",
          py::arg("lower") = -std::numeric_limits<double>::infinity(),
          py::arg("upper") = std::numeric_limits<double>::infinity(),
          py::arg("velocity") = std::numeric_limits<double>::infinity(),
          py::arg("effort") = std::numeric_limits<double>::infinity(), py::arg("damping") = 0.0,
          py::arg("friction") = 0.0, py::arg("actuated") = true,
          R"doc(Add link `name` attached to `parent` by a joint.

joint: "revolute", "continuous", "prismatic", "spherical" (or "ball": 3 rotations, q the unit quaternion
[qx, qy, qz, qw] of the link in its joint frame, v its angular velocity in the link frame; no axis, no
position limits; velocity, effort, damping, friction apply to each of its 3 coordinates) or "fixed";
axis (3,) in the link frame (normalized).
origin: (4, 4) pose of the link frame in the parent link frame at q = 0 — or xyz (3,) [m] and rpy (3,) [rad].
mass [kg], com (3,) [m] in the link frame, inertia (3, 3) [kg m^2] about the com in link axes.
joint_name defaults to "<parent>_to_<name>"; limits: lower/upper [rad or m], velocity, effort (inf: no limit);
damping (viscous) and friction (Coulomb); actuated=False: a passive joint (no motor, e.g. an acrobot's
shoulder or a cart-pole's pole: its generalized force is always 0).)doc")
      .def("warn", &ModelBuilder::warn, py::arg("message"),
           "A note for the built model's warnings (issued as a UserWarning by build), e.g. an input element left out.")
      .def("set_limits_source", &ModelBuilder::set_limits_source, py::arg("source"),
           "Where the limits come from, for messages (the model's limits_source, e.g. \"MJCF\").")
      .def(
          "build",
          [](const ModelBuilder& b, bool floating_base, const py::object& gravity) {
            return to_python(b.build(floating_base, gravity.is_none() ? Vec3(0, 0, -9.81) : to_vec3(gravity, "gravity")));
          },
          py::arg("floating_base") = false, py::arg("gravity") = py::none(), "Make the immutable Model.");
}

}  // namespace pyoptc::bind
