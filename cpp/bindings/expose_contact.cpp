// Contact: constrained and impulse dynamics of held frames, and the ground contact of the simulator.
#include <pybind11/stl.h>

#include <array>

#include "arrays.hpp"
#include "state_arguments.hpp"
#include "pyoptc/contact.hpp"
#include "pyoptc/contact_derivatives.hpp"
#include "pyoptc/contact_dynamics.hpp"

namespace pyoptc::bind {

static ContactKind parse_kind(const std::string& s) {
  if (s == "point") return ContactKind::point;
  if (s == "surface") return ContactKind::surface;
  throw InvalidArgument("unknown contact kind '" + s + "' (expected 'point' or 'surface')");
}

// Frame names (a list of str, or one str) -> frame indices (an unknown name is refused by name).
static std::vector<std::string> frame_names(const py::handle& frames) {
  if (py::isinstance<py::str>(frames)) return {frames.cast<std::string>()};
  std::vector<std::string> names;
  try {
    for (const py::handle& f : py::iter(frames)) {
      if (!py::isinstance<py::str>(f))
        throw InvalidArgument("frames must be frame names (str), got a " +
                              std::string(py::str(py::type::of(f).attr("__name__"))));
      names.push_back(f.cast<std::string>());
    }
  } catch (const py::error_already_set&) {
    throw InvalidArgument("frames must be a list of frame names");
  }
  return names;
}

static HeldFrames held_frames(const Model& model, const py::handle& frames, const std::string& kind) {
  HeldFrames held;
  held.kind = parse_kind(kind);
  for (const std::string& name : frame_names(frames)) held.frames.push_back(model.frame_id(name));
  check_held_frames(model, held);
  return held;
}

// K derivative matrices per state, result j (rows[j], nv), or (N, rows[j], nv) for a batch evaluated with the GIL
// released: f(i, x) fills the column-major x[j] of state i, copied into the C-ordered arrays.
template <size_t K, class F>
static py::tuple derivative_arrays(long batch, long nv, const std::array<long, K>& rows,
                                   std::initializer_list<const Input*> inputs, F&& f) {
  const long N = batch < 0 ? 1 : batch;
  std::array<py::array_t<double>, K> out;
  std::array<Eigen::MatrixXd, K> x;
  std::array<double*, K> p;
  for (size_t j = 0; j < K; ++j) {
    out[j] = py::array_t<double>(batch_shape(batch, {rows[j], nv}));
    x[j].resize(rows[j], nv);
    p[j] = out[j].mutable_data();
  }
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  {
    py::gil_scoped_release release;
    for (long i = 0; i < N; ++i) {
      f(i, x);
      for (size_t j = 0; j < K; ++j) Eigen::Map<RowMajor>(p[j] + i * x[j].size(), x[j].rows(), nv) = x[j];
    }
  }
  py::tuple result(K);
  for (size_t j = 0; j < K; ++j) {
    check_finite_result(p[j], x[j].size(), N, inputs);
    result[j] = out[j];
  }
  return result;
}

static void expose_ground_contact(py::module_& m) {
  py::class_<ContactGeometry, std::shared_ptr<ContactGeometry>>(
      m, "ContactGeometry", "What the robot can touch in simulate(contacts=...): one contact slot per frame.")
      .def_property_readonly("frames", &ContactGeometry::frames, "The frame of each contact slot (result columns).");
  py::class_<GroundContact, ContactGeometry, std::shared_ptr<GroundContact>>(m, "GroundContact", R"doc(
Unilateral contact with Coulomb friction between spheres at robot frames and a flat ground, for
simulate(..., contacts=GroundContact(...)).

frames: the frame names (links) that may touch; radius [m]: a sphere of that radius centred at each frame's
origin (0: the frame origin itself); the ground is the half-space z >= height [m] (world), normal +z;
friction: Coulomb coefficient mu >= 0 (the true cone |f_t| <= mu f_n); restitution in [0, 1]: Newton's
coefficient of an impact (0: the contact stops; e: it leaves at e times its landing speed).
Immutable; ValueError for no or repeated frames, negative or non-finite radius or friction, a restitution
outside [0, 1]. Unknown frames are refused when a simulation starts (they belong to a model).)doc")
      .def(py::init([](const py::handle& frames, double radius, double friction, double restitution, double height) {
             return std::make_shared<GroundContact>(frame_names(frames), radius, friction, restitution, height);
           }),
           py::arg("frames"), py::arg("radius") = 0.0, py::arg("friction") = 0.8, py::arg("restitution") = 0.0,
           py::arg("height") = 0.0)
      .def_readonly("radius", &GroundContact::radius, "Sphere radius [m].")
      .def_readonly("friction", &GroundContact::friction, "Coulomb friction coefficient.")
      .def_readonly("restitution", &GroundContact::restitution, "Newton's restitution coefficient.")
      .def_readonly("height", &GroundContact::height, "Height of the ground [m] (the half-space z >= height).")
      .def("__repr__", [](const GroundContact& g) {
        return py::str("GroundContact({!r}, radius={!r}, friction={!r}, restitution={!r}, height={!r})")
            .format(g.frame_names, g.radius, g.friction, g.restitution, g.height);
      })
      .def(py::pickle(
          [](const GroundContact& g) { return py::make_tuple(g.frame_names, g.radius, g.friction, g.restitution, g.height); },
          [](const py::tuple& t) {
            if (t.size() != 5) throw InvalidArgument("GroundContact: bad pickled state");
            return std::make_shared<GroundContact>(frame_names(t[0]), t[1].cast<double>(), t[2].cast<double>(),
                                                   t[3].cast<double>(), t[4].cast<double>());
          }));
}

void expose_contact(py::module_& m) {
  m.def(
      "constrained_dynamics",
      [](const Model& model, const py::handle& q, const py::handle& v, const py::handle& tau, const py::handle& frames,
         const std::string& kind) {
        const HeldFrames held = held_frames(model, frames, kind);
        StateArguments in(model, q, v, tau, "tau", py::none());
        Lent<ContactData> cd(model);
        const long r = contact_rows(held.kind), nf = long(held.frames.size());
        py::array_t<double> a(batch_shape(in.batch, {model.nv})), forces(batch_shape(in.batch, {nf, r}));
        double *pa = a.mutable_data(), *pf = forces.mutable_data();
        const long N = in.batch < 0 ? 1 : in.batch;
        {
          py::gil_scoped_release release;
          for (long i = 0; i < N; ++i)
            constrained_dynamics(model, *in.data, *cd, in.q.row(i), in.v.row(i), in.x.row(i), held,
                                 Eigen::Map<Eigen::VectorXd>(pa + i * model.nv, model.nv),
                                 Eigen::Map<Eigen::VectorXd>(pf + i * nf * r, nf * r));
        }
        return py::make_tuple(a, forces);
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("tau"), py::arg("frames"), py::arg("kind") = "point",
      R"doc(Forward dynamics with frames held fixed (rigid bilateral contacts): returns (a, forces).

M a + h = tau + sum_i J_i^T f_i with J a = -Jdot v for every frame in `frames` (names). kind="point":
the frame origin is held, forces (len(frames), 3) [N]; kind="surface": the whole frame is held, forces
(len(frames), 6) wrenches [fx, fy, fz, tx, ty, tz] [N, N m] about the frame origin. Forces are those the
environment exerts on the robot, in world axes. Jdot v is the frames' acceleration at a = 0: the classical
acceleration of the origin (point), the frame's spatial acceleration (surface, Pinocchio's CONTACT_6D; the
same for a frame at rest). Joint friction and armature act as in aba.
q (nq,), v (nv,), tau (nv,), or (N, .) batches: a (N, nv), forces (N, len(frames), 3 | 6).
Redundant or singular sets (several points on one body, more rows than joints) are solved by Pinocchio's
proximal algorithm (the minimum-norm forces); ValueError when the constraints cannot all hold (e.g. such
a set with velocities that do not keep it at rest), for a singular mass matrix, unknown or repeated frames.)doc");

  m.def(
      "constrained_dynamics_derivatives",
      [](const Model& model, const py::handle& q, const py::handle& v, const py::handle& tau, const py::handle& frames,
         const std::string& kind) {
        const HeldFrames held = held_frames(model, frames, kind);
        StateArguments in(model, q, v, tau, "tau", py::none());
        Lent<ContactData> cd(model);
        Eigen::VectorXd a(model.nv), lambda(held.rows());
        return derivative_arrays<6>(in.batch, model.nv, {model.nv, model.nv, model.nv, held.rows(), held.rows(),
                                    held.rows()}, {&in.q, &in.v, &in.x}, [&](long i, auto& x) {
          constrained_dynamics_derivatives(model, *in.data, *cd, in.q.row(i), in.v.row(i), in.x.row(i), held, a,
                                           lambda, x[0], x[1], x[2], x[3], x[4], x[5]);
        });
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("tau"), py::arg("frames"), py::arg("kind") = "point",
      R"doc(Analytical derivatives of constrained_dynamics: (da_dq, da_dv, da_dtau, dlambda_dq, dlambda_dv, dlambda_dtau).

The frames held as in (a, forces) = constrained_dynamics(model, q, v, tau, frames, kind); lambda = forces.ravel(),
m = 3 len(frames) (point) or 6 len(frames) (surface) rows: row r c + i is entry i of frame c's force (r = 3 | 6).
q (nq,), v (nv,), tau (nv,): da_dq, da_dv, da_dtau (nv, nv) and dlambda_dq, dlambda_dv, dlambda_dtau (m, nv);
(N, .) batches give (N, nv, nv) and (N, m, nv). Units for revolute joints: da_dq [1/s^2], da_dv [1/s],
da_dtau [1/(kg m^2)], dlambda_dq [N/rad], dlambda_dv [N s/rad], dlambda_dtau [1/m] (prismatic columns per m,
moment rows in N m). d/dq in the tangent space (q perturbed as integrate(model, q, dq), as rnea_derivatives and
aba_derivatives), of the forces in world axes (they turn with their links).
From the KKT system at the solution (Budhiraja et al., Humanoids 2018): with G = J M^-1 J^T,
G dlambda/dx = J M^-1 dID/dx - dalpha/dx and da/dx = M^-1 (J^T dlambda/dx - dID/dx), ID = rnea - J^T lambda
with lambda fixed in world axes and alpha = J a + Jdot v the frames' constraint acceleration at fixed a;
G dlambda/dtau = -J M^-1, da/dtau = M^-1 (1 + J^T dlambda/dtau). Friction and armature as in
constrained_dynamics. O(nv d) passes (d the tree's depth) and dense products of size nv^2 (nv + m).
Regular contact sets only: ValueError when the frames are redundant at this state (G singular: several points
on one body, more rows than the joints can move; constrained_dynamics' minimum-norm forces are not
differentiated), and as constrained_dynamics for unknown or repeated frames, a model with mimic joints,
non-finite input, a singular mass matrix.)doc");

  m.def(
      "impulse_dynamics",
      [](const Model& model, const py::handle& q, const py::handle& v_minus, const py::handle& frames, double restitution,
         const std::string& kind) {
        const HeldFrames held = held_frames(model, frames, kind);
        const Input Q = to_input(q, "q", model.nq, true), V = to_input(v_minus, "v_minus", model.nv, true);
        check_configuration(model, Q);
        const long batch = batch_size({&Q, &V});
        Workspace data(model);
        Lent<ContactData> cd(model);
        const long r = contact_rows(held.kind), nf = long(held.frames.size());
        py::array_t<double> v_plus(batch_shape(batch, {model.nv})), impulses(batch_shape(batch, {nf, r}));
        double *pv = v_plus.mutable_data(), *pi = impulses.mutable_data();
        const long N = batch < 0 ? 1 : batch;
        {
          py::gil_scoped_release release;
          for (long i = 0; i < N; ++i)
            impulse_dynamics(model, *data, *cd, Q.row(i), V.row(i), held, restitution,
                             Eigen::Map<Eigen::VectorXd>(pv + i * model.nv, model.nv),
                             Eigen::Map<Eigen::VectorXd>(pi + i * nf * r, nf * r));
        }
        return py::make_tuple(v_plus, impulses);
      },
      py::arg("model"), py::arg("q"), py::arg("v_minus"), py::arg("frames"), py::arg("restitution") = 0.0,
      py::arg("kind") = "point",
      R"doc(Impact of frames that become held (impulse dynamics): returns (v_plus, impulses).

v_plus = v_minus + M^-1 sum_i J_i^T p_i with J v_plus = -restitution J v_minus (restitution in [0, 1]; 0: the
frames stop), J as in constrained_dynamics (kind "point": impulses (len(frames), 3) [N s]; "surface": (len(frames), 6)
[N s, N m s] about the frame origin), world axes. q (nq,), v_minus (nv,), or (N, .) batches. Redundant sets as in
constrained_dynamics.)doc");

  m.def(
      "impulse_dynamics_derivatives",
      [](const Model& model, const py::handle& q, const py::handle& v_minus, const py::handle& frames,
         double restitution, const std::string& kind) {
        const HeldFrames held = held_frames(model, frames, kind);
        const Input Q = to_input(q, "q", model.nq, true), V = to_input(v_minus, "v_minus", model.nv, true);
        check_configuration(model, Q);
        Workspace data(model);
        Lent<ContactData> cd(model);
        Eigen::VectorXd v_plus(model.nv), impulses(held.rows());
        return derivative_arrays<4>(batch_size({&Q, &V}), model.nv, {model.nv, model.nv, held.rows(), held.rows()},
                                    {&Q, &V}, [&](long i, auto& x) {
          impulse_dynamics_derivatives(model, *data, *cd, Q.row(i), V.row(i), held, restitution, v_plus, impulses,
                                       x[0], x[1], x[2], x[3]);
        });
      },
      py::arg("model"), py::arg("q"), py::arg("v_minus"), py::arg("frames"), py::arg("restitution") = 0.0,
      py::arg("kind") = "point",
      R"doc(Analytical derivatives of impulse_dynamics: (dvplus_dq, dvplus_dv, dimpulse_dq, dimpulse_dv).

The frames held as in (v_plus, impulses) = impulse_dynamics(model, q, v_minus, frames, restitution, kind); Lambda =
impulses.ravel(), m = 3 len(frames) (point) or 6 len(frames) (surface) rows, frame by frame. q (nq,), v_minus (nv,):
dvplus_dq, dvplus_dv (nv, nv) and dimpulse_dq, dimpulse_dv (m, nv), d/dv meaning d/dv_minus; (N, .) batches give
(N, nv, nv) and (N, m, nv). Units for revolute joints: dvplus_dq [1/(rad s)], dvplus_dv [1], dimpulse_dq
[N s/rad], dimpulse_dv [N s^2/rad] (prismatic columns per m, moment rows in N m s). d/dq in the tangent space
(q perturbed as integrate(model, q, dq)), of the impulses in world axes (they turn with their links).
From the KKT system M (v_plus - v_minus) = J^T Lambda, J v_plus = -restitution J v_minus, with G = J M^-1 J^T:
G dLambda/dq = J M^-1 dID/dq - dc/dq, dvplus_dq = M^-1 (J^T dLambda/dq - dID/dq), ID = M (v_plus - v_minus) -
J^T Lambda and c = J (v_plus + restitution v_minus) at fixed velocities; G dLambda/dv_minus = -(1 + restitution) J,
dvplus_dv = 1 + M^-1 J^T dLambda/dv_minus (Pinocchio's computeImpulseDynamicsDerivatives). Regular contact sets
only: ValueError when the frames are redundant at this state, and as impulse_dynamics for unknown or repeated
frames, a restitution outside [0, 1], a model with mimic joints, non-finite input.)doc");

  expose_ground_contact(m);
}

}  // namespace pyoptc::bind
