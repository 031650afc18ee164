// Structure of the equations of motion: Coriolis matrix, configuration-space coefficients,
// operational-space dynamics, joint friction torque. numpy in, numpy out; 2-D inputs are
// evaluated row by row in C++ with the GIL released (as in expose_algorithms.cpp).
#include <numeric>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "pyoptc/coriolis.hpp"
#include "pyoptc/friction.hpp"
#include "pyoptc/operational_space.hpp"

namespace pyoptc::bind {

namespace {

// The buffers of one call, lent by the thread's pools (data.hpp): a nested call gets its own.
struct Buffers {
  Workspace data;
  Lent<CoriolisData> cd;
  explicit Buffers(const Model& model) : data(model), cd(model) {}
};

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMap = Eigen::Map<RowMajor>;

Reference parse_task_reference(const std::string& s) {
  if (s == "world_aligned") return Reference::world_aligned;
  if (s == "local") return Reference::local;
  throw InvalidArgument("unknown reference '" + s + "' (expected world_aligned or local)");
}

// "full" -> all 6 rows, "position" -> the 3 linear rows, or a list of row indices 0..5.
std::vector<int> parse_part(const py::object& part) {
  if (py::isinstance<py::str>(part)) {
    const std::string s = py::str(part);
    if (s == "full") return {0, 1, 2, 3, 4, 5};
    if (s == "position") return {0, 1, 2};
    throw InvalidArgument("unknown part '" + s + "' (expected 'full', 'position' or a list of rows of [vx, vy, vz, wx, wy, wz])");
  }
  std::vector<int> rows;
  try {
    rows = part.cast<std::vector<int>>();
  } catch (const py::cast_error&) {
    throw InvalidArgument("part must be 'full', 'position' or a list of row indices 0..5 of [vx, vy, vz, wx, wy, wz]");
  }
  if (rows.empty()) throw InvalidArgument("part: empty list of task rows");
  std::vector<bool> seen(6, false);
  for (int r : rows) {
    if (r < 0 || r > 5) throw InvalidArgument("part: row " + std::to_string(r) + " is not in 0..5 ([vx, vy, vz, wx, wy, wz])");
    if (seen[r]) throw InvalidArgument("part: row " + std::to_string(r) + " appears twice");
    seen[r] = true;
  }
  return rows;
}

}  // namespace

void expose_analysis(py::module_& m) {
  m.def(
      "coriolis_matrix",
      [](const Model& model, const py::handle& q, const py::handle& v, const py::handle& out) {
        const Input Q = to_input(q, "q", model.nq, true), V = to_input(v, "v", model.nv, true);
        check_configuration(model, Q);
        const long N = batch_size({&Q, &V});
        Buffers w(model);
        const long n = model.nv;
        return evaluate(N, {n, n}, out, {&Q, &V}, [&](long i, double* p) {
          coriolis_matrix(model, *w.data, *w.cd, Q.row(i), V.row(i), w.cd->C);
          RowMap(p, n, n) = w.cd->C;
        });
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::kw_only(), py::arg("out") = py::none(),
      R"doc(Coriolis matrix C(q, v) (nv, nv) from the Christoffel symbols of M:
C_ij = sum_k Gamma_ijk v_k, Gamma_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i).

C v + g = nonlinear_effects and dM/dt - 2C is skew-symmetric. Joint friction (joint_friction=True)
is not part of C (it is its own term: nonlinear_effects = C v + g + friction then); the armature
adds nothing. O(n d) recursion (d: tree depth). q (nq,), v (nv,) [rad/s | m/s], or (N, nq), (N, nv):
returns (nv, nv) or (N, nv, nv) [N m s].
out: optional preallocated float64 C-contiguous writeable array of the result's shape, written in
place and returned.)doc");

  // Both tables come from one pass (coriolis_coefficients); each binding returns one of them.
  const auto coefficients = [](bool centrifugal) {
    return [centrifugal](const Model& model, const py::handle& q, const py::handle& out) {
      const Input Q = to_input(q, "q", model.nq, true);
      check_configuration(model, Q);
      Buffers w(model);
      const long n = model.nv, np = n * (n - 1) / 2;
      Eigen::MatrixXd B(n, np), Cc(n, n);
      return evaluate(Q.batch, {n, centrifugal ? n : np}, out, {&Q}, [&](long i, double* p) {
        coriolis_coefficients(model, *w.data, *w.cd, Q.row(i), B, Cc);
        if (centrifugal) RowMap(p, n, n) = Cc;
        else RowMap(p, n, np) = B;
      });
    };
  };
  m.def("coriolis_coefficients", coefficients(false), py::arg("model"), py::arg("q"), py::kw_only(),
        py::arg("out") = py::none(),
        R"doc(Coriolis coefficients B(q) (nv, nv(nv-1)/2) of the configuration-space equation
M(q) a + B(q)[v v] + Cc(q)[v^2] + g(q) = tau (Craig 3rd ed. sec. 6.8), on the velocity products
[v0 v1, v0 v2, ..., v0 v(n-1), v1 v2, ..., v(n-2) v(n-1)] (row-major upper triangle, j < k).
B[v v] + centrifugal_coefficients(q)[v^2] = coriolis_matrix(q, v) v for every v. (N, nq) -> (N, nv, nv(nv-1)/2).
Units: tau's [N m | N] per velocity product, [kg m^2] between revolute joints.
out: optional preallocated float64 C-contiguous writeable array of the result's shape, written in
place and returned.)doc");
  m.def("centrifugal_coefficients", coefficients(true), py::arg("model"), py::arg("q"), py::kw_only(),
        py::arg("out") = py::none(),
        R"doc(Centrifugal coefficients Cc(q) (nv, nv) of M a + B[v v] + Cc[v^2] + g = tau, on
[v0^2, v1^2, ..., v(n-1)^2]: Cc[:, j] = C(q, e_j) e_j (Christoffel symbols Gamma_ijj).
(N, nq) -> (N, nv, nv). Units: tau's [N m | N] per squared velocity, [kg m^2] between revolute joints.
out: optional preallocated float64 C-contiguous writeable array of the result's shape, written in
place and returned.)doc");

  m.def(
      "joint_friction_torque",
      [](const Model& model, const py::handle& v, const py::handle& out) {
        const Input V = to_input(v, "v", model.nv, true);
        return evaluate(V.batch, {model.nv}, out, {&V}, [&](long i, double* p) {
          joint_friction_torques(model, V.row(i), Eigen::Map<Eigen::VectorXd>(p, model.nv));
        });
      },
      py::arg("model"), py::arg("v"), py::kw_only(), py::arg("out") = py::none(),
      "Joint friction b v + c sign(v) (c tanh(v / eps) when coulomb_smoothing = eps > 0) [N m | N], (nv,) or (N, nv); "
      "zeros unless the model has joint_friction on. out: optional preallocated array of that shape (float64, "
      "C-contiguous, writeable), written in place and returned.");

  py::class_<OperationalSpace>(m, "OperationalSpace", R"doc(
Operational-space dynamics of one frame: F = Mx xdd + Vx + Gx, tau = J^T F (m task rows).

Mx (m, m), Vx (m,), Gx (m,), J (m, nv), Jdot_v (m,) with xdd = J a + Jdot_v the classical
acceleration of the frame ([linear acceleration of the origin; angular acceleration]),
condition: condition number of J M^-1 J^T.)doc")
      .def_readonly("Mx", &OperationalSpace::Mx, "(m, m) task-space inertia Lambda")
      .def_readonly("Vx", &OperationalSpace::Vx, "(m,) velocity-product force")
      .def_readonly("Gx", &OperationalSpace::Gx, "(m,) gravity force")
      .def_readonly("J", &OperationalSpace::J, "(m, nv) task Jacobian")
      .def_readonly("Jdot_v", &OperationalSpace::Jdot_v, "(m,) task acceleration at a = 0")
      .def_readonly("condition", &OperationalSpace::condition, "condition number of J M^-1 J^T")
      .def("__repr__", [](const OperationalSpace& o) {
        return "<OperationalSpace m=" + std::to_string(o.Mx.rows()) + " condition=" + std::to_string(o.condition) + ">";
      });

  m.def(
      "operational_space",
      [](const Model& model, const py::handle& q, const py::handle& v, const std::string& frame,
         const std::string& reference, const py::object& part, double damping) {
        const int f = model.frame_id(frame);
        const Reference ref = parse_task_reference(reference);
        const std::vector<int> rows = parse_part(part);
        const Input Q = to_input(q, "q", model.nq, false), V = to_input(v, "v", model.nv, false);
        check_configuration(model, Q);
        Buffers w(model);
        OperationalSpace out;
        operational_space(model, *w.data, *w.cd, Q.row(0), V.row(0), f, ref, rows, damping, out);
        for (const Eigen::MatrixXd* x : {&out.Mx, &out.J})
          check_finite_result(x->data(), x->size(), 1, {&Q, &V});
        for (const Eigen::VectorXd* x : {&out.Vx, &out.Gx, &out.Jdot_v})
          check_finite_result(x->data(), x->size(), 1, {&Q, &V});
        return out;
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("frame"), py::arg("reference") = "world_aligned",
      py::arg("part") = py::str("full"), py::arg("damping") = 0.0,
      R"doc(Operational-space (Cartesian) dynamics of `frame`: F = Mx xdd + Vx + Gx with tau = J^T F.

xdd = J a + Jdot_v is the frame's classical acceleration: [acceleration of the frame origin; angular
acceleration], in world axes (reference="world_aligned") or the frame's axes ("local").
q (nq,), v (nv,); returns an OperationalSpace of Mx (m, m) [kg | kg m^2] (linear | angular rows),
Vx, Gx (m,) [N | N m] and J (m, nv), m the rows of `part`.
part: "full" (m = 6), "position" (m = 3) or a list of rows of [vx, vy, vz, wx, wy, wz] (e.g. [0, 1]).
Mx = Lambda = (J M^-1 J^T)^-1 (Khatib; = J^-T M J^-1 for a square J, Craig), Vx = Jbar^T C v -
Lambda Jdot_v, Gx = Jbar^T g, Jbar^T = Lambda J M^-1; M^-1 through a Cholesky factorization.
Friction is not included. At a singular configuration (condition number of J M^-1 J^T > 1e12)
raises ValueError naming the frame, unless damping = lambda > 0: Lambda = (J M^-1 J^T + lambda^2 I)^-1.)doc");
}

}  // namespace pyoptc::bind
