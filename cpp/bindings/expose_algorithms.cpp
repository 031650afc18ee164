// Module-level dynamics functions: numpy in, numpy out; 2-D inputs are evaluated row by
// row in C++ with the GIL released.
#include <numeric>

#include <pybind11/stl.h>

#include "arrays.hpp"
#include "state_arguments.hpp"
#include "pyoptc/aba.hpp"
#include "pyoptc/crba.hpp"
#include "pyoptc/energy.hpp"
#include "pyoptc/kinematics.hpp"
#include "pyoptc/rnea.hpp"

namespace pyoptc::bind {

// Every function converts all of its arguments first, then takes a Workspace (data.hpp) for the
// computation: a nested call (an argument whose conversion calls back in) gets its own.

using VecMap = Eigen::Map<Eigen::VectorXd>;

ExternalForces::ExternalForces(const Model& model, const py::object& fext) {
  if (fext.is_none()) return;
  if (!py::isinstance<py::dict>(fext))
    throw InvalidArgument("fext must be a dict {link name: wrench (6,) or (N, 6) [fx, fy, fz, tx, ty, tz] in that "
                          "link's frame}");
  given = true;
  // (a list of owned (key, value) pairs: a value's conversion may call back in and change the dict)
  for (const py::handle& pair : py::list(fext.attr("items")())) {
    const py::tuple item = py::reinterpret_borrow<py::tuple>(pair);
    const std::string name = py::str(item[0]);
    const int frame = model.frame_id(name);
    wrenches.emplace_back(frame, to_input(item[1], "fext['" + name + "']", 6, true));
  }
}

const Force* ExternalForces::at(const Model& model, Data& data, long i) const {
  if (!given) return nullptr;
  for (Force& f : data.fext) f = Force::Zero();
  for (const auto& [frame, wrench] : wrenches) add_frame_force(model, frame, Force::from_vector(wrench.row(i)), data.fext.data());
  return data.fext.data();
}

Reference parse_reference(const std::string& s) {
  if (s == "world_aligned" || s == "local_world_aligned") return Reference::world_aligned;
  if (s == "local") return Reference::local;
  if (s == "world") return Reference::world;
  throw InvalidArgument("unknown reference '" + s + "' (expected local, world_aligned (= local_world_aligned) or world)");
}

void expose_algorithms(py::module_& m) {
  m.def(
      "rnea",
      [](const Model& model, const py::handle& q, const py::handle& v, const py::handle& a, const py::object& fext,
         const py::handle& out) {
        StateArguments in(model, q, v, a, "a", fext);
        return evaluate(in.batch, {model.nv}, out, in.inputs(), [&](long i, double* p) {
          rnea(model, *in.data, in.q.row(i), in.v.row(i), in.x.row(i), VecMap(p, model.nv), in.fext(i));
        });
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("a"), py::arg("fext") = py::none(), py::kw_only(),
      py::arg("out") = py::none(),
      R"doc(Inverse dynamics (recursive Newton-Euler): tau = M(q) a + C(q, v) v + g(q) - sum J^T fext.

q (nq,), v (nv,), a (nv,) — or (N, nq), (N, nv), (N, nv) for N states. Returns tau (nv,) or (N, nv) [N m | N].
fext: optional {link name: wrench (6,) [fx, fy, fz, tx, ty, tz] acting on that link at its origin, in its frame},
or (N, 6) for one wrench per state of a batch (the contact forces along a trajectory).
out: optional preallocated float64 C-contiguous writeable array of the result's shape, (nv,) or
(N, nv), written in place and returned (reuse one across calls to skip the allocation).)doc");

  m.def(
      "aba",
      [](const Model& model, const py::handle& q, const py::handle& v, const py::handle& tau, const py::object& fext,
         const py::handle& out) {
        StateArguments in(model, q, v, tau, "tau", fext);
        return evaluate(in.batch, {model.nv}, out, in.inputs(), [&](long i, double* p) {
          aba(model, *in.data, in.q.row(i), in.v.row(i), in.x.row(i), VecMap(p, model.nv), in.fext(i));
        });
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("tau"), py::arg("fext") = py::none(), py::kw_only(),
      py::arg("out") = py::none(),
      R"doc(Forward dynamics (articulated-body algorithm, O(n)): a = M(q)^-1 (tau - C(q, v) v - g(q) + sum J^T fext).

q (nq,), v (nv,), tau (nv,) — or (N, .) batches. Returns a (nv,) or (N, nv) [rad/s^2 | m/s^2].
fext as for rnea. out: optional preallocated float64 C-contiguous writeable array of the result's
shape, (nv,) or (N, nv), written in place and returned (reuse one across calls to skip the allocation).)doc");

  m.def(
      "crba",
      [](const Model& model, const py::handle& q, const py::handle& out) {
        const Input Q = to_input(q, "q", model.nq, true);
        check_configuration(model, Q);
        Workspace data(model);
        // A C-ordered buffer read column-major is M^T = M.
        return evaluate(Q.batch, {model.nv, model.nv}, out, {&Q}, [&](long i, double* p) {
          crba(model, *data, Q.row(i), Eigen::Map<Eigen::MatrixXd>(p, model.nv, model.nv));
        });
      },
      py::arg("model"), py::arg("q"), py::kw_only(), py::arg("out") = py::none(),
      R"doc(Joint-space mass matrix M(q) (composite-rigid-body algorithm), full and symmetric: (nv, nv) or (N, nv, nv)
[kg m^2 | kg m | kg], armature included.

out: optional preallocated float64 C-contiguous writeable array of the result's shape, written in
place and returned (reuse one across calls to skip the allocation).)doc");

  m.def(
      "gravity",
      [](const Model& model, const py::handle& q, const py::handle& out) {
        const Input Q = to_input(q, "q", model.nq, true);
        check_configuration(model, Q);
        Workspace data(model);
        return evaluate(Q.batch, {model.nv}, out, {&Q}, [&](long i, double* p) {
          gravity(model, *data, Q.row(i), VecMap(p, model.nv));
        });
      },
      py::arg("model"), py::arg("q"), py::kw_only(), py::arg("out") = py::none(),
      "Generalized gravity g(q) = rnea(q, 0, 0): (nv,) or (N, nv) [N m | N]; out: optional preallocated array of that\n"
      "shape (float64, C-contiguous, writeable), written in place and returned.");

  m.def(
      "nonlinear_effects",
      [](const Model& model, const py::handle& q, const py::handle& v, const py::handle& out) {
        const Input Q = to_input(q, "q", model.nq, true), V = to_input(v, "v", model.nv, true);
        check_configuration(model, Q);
        const long N = batch_size({&Q, &V});
        Workspace data(model);
        return evaluate(N, {model.nv}, out, {&Q, &V}, [&](long i, double* p) {
          nonlinear_effects(model, *data, Q.row(i), V.row(i), VecMap(p, model.nv));
        });
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::kw_only(), py::arg("out") = py::none(),
      "Nonlinear effects h(q, v) = C(q, v) v + g(q) = rnea(q, v, 0): (nv,) or (N, nv) [N m | N]; out: optional\n"
      "preallocated array of that shape (float64, C-contiguous, writeable), written in place and returned.");

  m.def(
      "frame_pose",
      [](const Model& model, const py::handle& q, const std::string& frame, const py::handle& out) {
        const int f = model.frame_id(frame);
        const Input Q = to_input(q, "q", model.nq, true);
        check_configuration(model, Q);
        Workspace data(model);
        return evaluate(Q.batch, {4, 4}, out, {&Q}, [&](long i, double* p) {
          forward_kinematics(model, *data, Q.row(i));
          Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> T(p);
          T = frame_pose(model, *data, f);
        });
      },
      py::arg("model"), py::arg("q"), py::arg("frame"), py::kw_only(), py::arg("out") = py::none(),
      "Pose (4, 4) of a link frame in the world (or (N, 4, 4) for q of shape (N, nq)); translation [m]. out: optional\n"
      "preallocated array of that shape (float64, C-contiguous, writeable), written in place and returned.");

  m.def(
      "frame_jacobian",
      [](const Model& model, const py::handle& q, const std::string& frame, const std::string& reference,
         const py::handle& out) {
        const int f = model.frame_id(frame);
        const Reference ref = parse_reference(reference);
        const Input Q = to_input(q, "q", model.nq, true);
        check_configuration(model, Q);
        Workspace data(model);
        Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, model.nv);
        return evaluate(Q.batch, {6, model.nv}, out, {&Q}, [&](long i, double* p) {
          forward_kinematics(model, *data, Q.row(i));
          frame_jacobian(model, *data, f, ref, J);
          Eigen::Map<Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>>(p, 6, model.nv) = J;
        });
      },
      py::arg("model"), py::arg("q"), py::arg("frame"), py::arg("reference") = "world_aligned", py::kw_only(),
      py::arg("out") = py::none(),
      R"doc(Frame Jacobian (6, nv), rows [linear; angular]: [v_frame; w] = J v.

reference: "world_aligned" (= "local_world_aligned", Pinocchio's name: velocity of the frame origin, world
axes; default), "local" (frame axes), "world" (spatial velocity at the world origin). (N, 6, nv) for q of shape (N, nq).
Units: the linear rows [m/rad] for a revolute joint's column ([1] for a prismatic one), the angular rows [1]
(revolute) or 0 (prismatic).
out: optional preallocated float64 C-contiguous writeable array of the result's shape, written in
place and returned.)doc");

  m.def(
      "kinetic_energy",
      [](const Model& model, const py::handle& q, const py::handle& v) {
        const Input Q = to_input(q, "q", model.nq, false), V = to_input(v, "v", model.nv, false);
        check_configuration(model, Q);
        const double T = kinetic_energy(model, *Workspace(model), Q.row(0), V.row(0));
        check_finite_result(&T, 1, 1, {&Q, &V});
        return T;
      },
      py::arg("model"), py::arg("q"), py::arg("v"), "Kinetic energy 1/2 v^T M(q) v [J].");

  m.def(
      "potential_energy",
      [](const Model& model, const py::handle& q) {
        const Input Q = to_input(q, "q", model.nq, false);
        check_configuration(model, Q);
        const double U = potential_energy(model, *Workspace(model), Q.row(0));
        check_finite_result(&U, 1, 1, {&Q});
        return U;
      },
      py::arg("model"), py::arg("q"), R"doc(Gravitational potential energy U = -sum m g . c [J] of all links.

All links count, the fixed root link and the links fixed to it included (as in center_of_mass and
total_mass): with a fixed base they add the constant -m_root g . c_root, the difference from
Pinocchio's computePotentialEnergy, which leaves out the links fixed to the world.)doc");

  m.def(
      "center_of_mass",
      [](const Model& model, const py::handle& q) {
        const Input Q = to_input(q, "q", model.nq, false);
        check_configuration(model, Q);
        Workspace data(model);
        forward_kinematics(model, *data, Q.row(0));
        const Vec3 c = center_of_mass(model, *data);
        check_finite_result(c.data(), 3, 1, {&Q});
        py::array_t<double> out(3);
        std::copy(c.data(), c.data() + 3, out.mutable_data());
        return out;
      },
      py::arg("model"), py::arg("q"), "Center of mass (3,) [m] of all links, world frame.");
}

}  // namespace pyoptc::bind
