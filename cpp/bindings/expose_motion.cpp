// Frame velocities and accelerations, the center-of-mass Jacobian and the centroidal momentum: numpy
// in, numpy out, 2-D inputs evaluated row by row with the GIL released (as expose_algorithms.cpp).
#include "arrays.hpp"
#include "state_arguments.hpp"
#include "pyoptc/centroidal.hpp"

namespace pyoptc::bind {

namespace {

using Mat6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Mat3X = Eigen::Matrix<double, 3, Eigen::Dynamic>;

// (rows, nv) result written into the caller's C-ordered memory entry by entry (data.hpp: the entries
// written into the caller's arrays are copies)
template <class M>
void copy_rows(const M& X, double* p) {
  for (Eigen::Index r = 0; r < X.rows(); ++r)
    for (Eigen::Index c = 0; c < X.cols(); ++c) p[r * X.cols() + c] = X(r, c);
}

void copy6(const Vec6& x, double* p) {
  for (int r = 0; r < 6; ++r) p[r] = x[r];
}

const char* kReferences = R"doc(reference: "local" (the frame's axes, at its origin; default), "world_aligned" or
"local_world_aligned" (the same in world axes), "world" (the spatial quantity at the world origin, world
axes), as Pinocchio's LOCAL, LOCAL_WORLD_ALIGNED, WORLD.)doc";

}  // namespace

void expose_motion(py::module_& m) {
  m.def(
      "frame_velocity",
      [](const Model& model, const py::handle& q, const py::handle& v, const std::string& frame,
         const std::string& reference, const py::handle& out) {
        const int f = model.frame_id(frame);
        const Reference ref = parse_reference(reference);
        StateArguments in(model, q, v, v, "v", py::none());
        return evaluate(in.batch, {6}, out, {&in.q, &in.v}, [&](long i, double* p) {
          forward_kinematics(model, *in.data, in.q.row(i), in.v.row(i), in.data->zero);
          copy6(frame_velocity(model, *in.data, f, ref), p);
        });
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("frame"), py::arg("reference") = "local", py::kw_only(),
      py::arg("out") = py::none(),
      (std::string(R"doc(Spatial velocity (6,) [linear; angular] of a frame [m/s, rad/s]: J v with J = frame_jacobian
in the same reference. q (nq,), v (nv,), or (N, nq), (N, nv) -> (N, 6).
)doc") + kReferences + "\nout: optional preallocated float64 C-contiguous writeable array of the result's shape.").c_str());

  m.def(
      "frame_acceleration",
      [](const Model& model, const py::handle& q, const py::handle& v, const py::handle& a, const std::string& frame,
         const std::string& reference, bool classical, const py::handle& out) {
        const int f = model.frame_id(frame);
        const Reference ref = parse_reference(reference);
        StateArguments in(model, q, v, a, "a", py::none());
        return evaluate(in.batch, {6}, out, in.inputs(), [&](long i, double* p) {
          forward_kinematics(model, *in.data, in.q.row(i), in.v.row(i), in.x.row(i));
          copy6(frame_acceleration(model, *in.data, f, ref, classical), p);
        });
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("a"), py::arg("frame"), py::arg("reference") = "local",
      py::arg("classical") = false, py::kw_only(), py::arg("out") = py::none(),
      (std::string(R"doc(Spatial acceleration (6,) [linear; angular] of a frame [m/s^2, rad/s^2], gravity not included:
d/dt (J v) = J a + dJ/dt v in the same reference. q (nq,), v (nv,), a (nv,), or (N, .) batches -> (N, 6).
classical=True: the linear part plus w x v in that reference, i.e. for "local" and "world_aligned" the
acceleration of the frame origin (Pinocchio's getFrameClassicalAcceleration).
)doc") + kReferences + "\nout: optional preallocated float64 C-contiguous writeable array of the result's shape.").c_str());

  m.def(
      "com_jacobian",
      [](const Model& model, const py::handle& q, const py::handle& out) {
        const Input Q = to_input(q, "q", model.nq, true);
        check_configuration(model, Q);
        Workspace data(model);
        Mat3X J(3, model.nv);
        return evaluate(Q.batch, {3, model.nv}, out, {&Q}, [&](long i, double* p) {
          forward_kinematics(model, *data, Q.row(i));
          com_jacobian(model, *data, J);
          copy_rows(J, p);
        });
      },
      py::arg("model"), py::arg("q"), py::kw_only(), py::arg("out") = py::none(),
      R"doc(Center-of-mass Jacobian (3, nv): d center_of_mass / dt = J v [m/s], world axes; (N, 3, nv) for q (N, nq).

The center of mass is center_of_mass's (every link, those fixed to the world included; zero J for a
massless model). out: optional preallocated float64 C-contiguous writeable array of the result's shape.)doc");

  m.def(
      "centroidal_momentum_matrix",
      [](const Model& model, const py::handle& q, const py::handle& out) {
        const Input Q = to_input(q, "q", model.nq, true);
        check_configuration(model, Q);
        Workspace data(model);
        Mat6X A(6, model.nv);
        return evaluate(Q.batch, {6, model.nv}, out, {&Q}, [&](long i, double* p) {
          forward_kinematics(model, *data, Q.row(i));
          centroidal_momentum_matrix(model, *data, A);
          copy_rows(A, p);
        });
      },
      py::arg("model"), py::arg("q"), py::kw_only(), py::arg("out") = py::none(),
      R"doc(Centroidal momentum matrix A_G (6, nv) (Orin, Goswami and Lee 2013; Pinocchio's ccrba): h_G = A_G v,
h_G = [linear momentum [kg m/s]; angular momentum about the center of mass [kg m^2/s]], world axes.
(N, 6, nv) for q (N, nq). The center of mass is center_of_mass's (links fixed to the world included).
out: optional preallocated float64 C-contiguous writeable array of the result's shape.)doc");

  m.def(
      "centroidal_momentum",
      [](const Model& model, const py::handle& q, const py::handle& v, const py::handle& out) {
        StateArguments in(model, q, v, v, "v", py::none());
        return evaluate(in.batch, {6}, out, {&in.q, &in.v}, [&](long i, double* p) {
          forward_kinematics(model, *in.data, in.q.row(i), in.v.row(i), in.data->zero);
          copy6(centroidal_momentum(model, *in.data), p);
        });
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::kw_only(), py::arg("out") = py::none(),
      R"doc(Centroidal momentum h_G = A_G v (6,) [linear; angular about the center of mass], world axes; (N, 6) for
(N, .) batches; [kg m/s] (linear) and [kg m^2/s] (angular). out: optional preallocated float64 C-contiguous writeable array of the result's shape.)doc");

  m.def(
      "centroidal_momentum_rate",
      [](const Model& model, const py::handle& q, const py::handle& v, const py::handle& a, const py::handle& out) {
        StateArguments in(model, q, v, a.is_none() ? v : a, "a", py::none());
        const bool zero_a = a.is_none();
        return evaluate(in.batch, {6}, out, in.inputs(), [&](long i, double* p) {
          forward_kinematics(model, *in.data, in.q.row(i), in.v.row(i), zero_a ? ConstVec(in.data->zero) : in.x.row(i));
          copy6(centroidal_momentum_rate(model, *in.data), p);
        });
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("a") = py::none(), py::kw_only(), py::arg("out") = py::none(),
      R"doc(Rate of the centroidal momentum dh_G/dt = A_G a + dA_G/dt v (6,) [N; N m], world axes (Pinocchio's
computeCentroidalMomentumTimeVariation): the net force on the robot without gravity, and its moment
about the moving center of mass. a=None (a = 0) gives the bias dA_G/dt v. (N, 6) for (N, .) batches.
out: optional preallocated float64 C-contiguous writeable array of the result's shape.)doc");
}

}  // namespace pyoptc::bind
