// Contact: constrained and impulse dynamics of held frames, the shooting step with exact contacts, and the ground
// contact of the simulator.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <array>
#include <deque>

#include "arrays.hpp"
#include "state_arguments.hpp"
#include "pyoptc/contact.hpp"
#include "pyoptc/contact_derivatives.hpp"
#include "pyoptc/contact_dynamics.hpp"
#include "pyoptc/data.hpp"
#include "pyoptc/parallel.hpp"
#include "pyoptc/shooting_step.hpp"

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

// The frames as a held set, which may be empty (no constraint: a flight, no impact).
static HeldFrames optional_held_frames(const Model& model, const py::handle& frames, const std::string& kind) {
  HeldFrames held;
  held.kind = parse_kind(kind);
  for (const std::string& name : frame_names(frames)) held.frames.push_back(model.frame_id(name));
  if (!held.frames.empty()) check_held_frames(model, held);
  return held;
}

static HeldFrames held_frames(const Model& model, const py::handle& frames, const std::string& kind) {
  HeldFrames held = optional_held_frames(model, frames, kind);
  if (held.frames.empty()) check_held_frames(model, held);  // (refuses it by name)
  return held;
}

// One workspace per worker of a batch: Data and ContactData lent from this thread's pools (and returned to them)
struct Workspaces {
  std::deque<Lent<Data>> data;
  std::deque<Lent<ContactData>> contact;
  Workspaces(const Model& model, long workers) {
    for (long w = 0; w < workers; ++w) data.emplace_back(model), contact.emplace_back(model);
  }
};

// K derivative matrices per state, result j of shape[j] = (rows, cols), or (N, rows, cols) for a batch evaluated with
// the GIL released on up to `threads` threads (0: all cores; parallel.hpp: the same bits whatever the threads):
// f(i, x, data, cd) fills the column-major x[j] of state i with its worker's workspaces, copied into the C-ordered
// arrays. The first failing state's error is raised, as a serial loop would.
template <size_t K, class F>
static py::tuple derivative_arrays(const Model& model, long batch, const std::array<std::array<long, 2>, K>& shape,
                                   const std::vector<const Input*>& inputs, int threads, F&& f) {
  const long N = batch < 0 ? 1 : batch, workers = worker_count(N, threads);
  std::array<py::array_t<double>, K> out;
  std::vector<std::array<Eigen::MatrixXd, K>> x(static_cast<size_t>(workers));
  std::array<double*, K> p;
  for (size_t j = 0; j < K; ++j) {
    out[j] = py::array_t<double>(batch_shape(batch, {shape[j][0], shape[j][1]}));
    for (auto& own : x) own[j].resize(shape[j][0], shape[j][1]);
    p[j] = out[j].mutable_data();
  }
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Workspaces spaces(model, workers);
  ParallelFailure failure;
  {
    py::gil_scoped_release release;
    failure = parallel_for(N, workers, [&](long i, long w) {
      auto& own = x[size_t(w)];
      f(i, own, *spaces.data[size_t(w)], *spaces.contact[size_t(w)]);
      for (size_t j = 0; j < K; ++j)
        Eigen::Map<RowMajor>(p[j] + i * own[j].size(), own[j].rows(), own[j].cols()) = own[j];
    });
  }
  if (failure.index >= 0) std::rethrow_exception(failure.error);
  py::tuple result(K);
  for (size_t j = 0; j < K; ++j) {
    check_finite_result(p[j], shape[j][0] * shape[j][1], N, inputs);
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

// The arguments of shooting_step(_derivatives), converted and checked once: the two frame sets (either may be
// empty), the state and the contact workspace.
struct StepArguments {
  HeldFrames held, touching;
  StateArguments in;
  Lent<ContactData> cd;
  StepArguments(const Model& model, const py::handle& q, const py::handle& v, const py::handle& tau,
                const py::handle& held_names, const py::handle& touching_names, const std::string& kind)
      : held(optional_held_frames(model, held_names, kind)),
        touching(optional_held_frames(model, touching_names, kind)),
        in(model, q, v, tau, "tau", py::none()),
        cd(model) {}
};

static void expose_shooting_step(py::module_& m) {
  m.def(
      "shooting_step",
      [](const Model& model, const py::handle& q, const py::handle& v, const py::handle& tau, double h,
         const py::handle& held_names, const py::handle& touching_names, const std::string& kind) {
        StepArguments x(model, q, v, tau, held_names, touching_names, kind);
        const long nq = model.nq, nv = model.nv, r = contact_rows(x.held.kind), nf = long(x.held.frames.size());
        py::array_t<double> q1(batch_shape(x.in.batch, {nq})), v1(batch_shape(x.in.batch, {nv})),
            a(batch_shape(x.in.batch, {nv})), forces(batch_shape(x.in.batch, {nf, r}));
        double *pq = q1.mutable_data(), *pv = v1.mutable_data(), *pa = a.mutable_data(), *pf = forces.mutable_data();
        const long N = x.in.batch < 0 ? 1 : x.in.batch;
        {
          py::gil_scoped_release release;
          for (long i = 0; i < N; ++i)
            shooting_step(model, *x.in.data, *x.cd, x.in.q.row(i), x.in.v.row(i), x.in.x.row(i), h, x.held,
                          x.touching,
                          Eigen::Map<Eigen::VectorXd>(pq + i * nq, nq), Eigen::Map<Eigen::VectorXd>(pv + i * nv, nv),
                          Eigen::Map<Eigen::VectorXd>(pa + i * nv, nv),
                          Eigen::Map<Eigen::VectorXd>(pf + i * nf * r, nf * r));
        }
        check_finite_result(pq, nq, N, {&x.in.q, &x.in.v, &x.in.x});
        check_finite_result(pv, nv, N, {&x.in.q, &x.in.v, &x.in.x});
        return py::make_tuple(q1, v1, a, forces);
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("tau"), py::arg("h"), py::arg("held"),
      py::arg("touching") = py::tuple(), py::arg("kind") = "point",
      R"doc(One interval of a multiple-shooting transcription with exact rigid contacts: returns (q1, v1, a, forces).

From (q, v, tau) over a step h [s], with the frames `held` over the interval and those `touching` at its end
(names; either list may be empty: no constraint), all of one contact kind ("point" | "surface", as in
constrained_dynamics):
  a, forces = constrained_dynamics(q, v, tau, held)     (aba when held is empty)
  v~ = v + h a,  q~ = integrate(q, h v~)                 (semi-implicit Euler)
  q1 = integrate(q~, B mu), B = M(q~)^-1 G(q~)^T, mu by Newton so that the held frames are where they were at q
  v1 = impulse_dynamics(q1, v~, touching, restitution 0)
G the held frames' contact Jacobian (world-aligned). The position correction is post-stabilization in the mass
metric (Ascher, Chin & Reich 1994; Cline & Pai 2003): the held frames end the step exactly (to 1e-13 m, rad
for surfaces) at their pose at the interval's start, without drift, and the step stays a function of (q, v, tau).
q (nq,), v (nv,), tau (nv,) [N m | N], or (N, .) batches with one set of frames: q1 (N, nq), v1 (N, nv) [rad/s |
m/s], a (N, nv) [rad/s^2 | m/s^2], forces (N, len(held), 3 | 6) [N | N m] (world axes; (N, 0, 3) when nothing is
held). ValueError for h not positive and finite, unknown or repeated frames, non-finite input, a held set that
is redundant after the Euler step (G M^-1 G^T singular), a projection whose Newton iteration does not converge
(the step moves the held frames too far), and as constrained_dynamics.)doc");

  m.def(
      "shooting_step_derivatives",
      [](const Model& model, const py::handle& q, const py::handle& v, const py::handle& tau, double h,
         const py::handle& held_names, const py::handle& touching_names, const std::string& kind, int threads) {
        StepArguments x(model, q, v, tau, held_names, touching_names, kind);
        const long nv = model.nv, m = x.held.rows();
        if (threads < 0) throw InvalidArgument("shooting_step_derivatives: threads must be >= 0 (0: all cores)");
        return derivative_arrays<6>(model, x.in.batch, {{{2 * nv, 2 * nv}, {2 * nv, nv}, {nv, 2 * nv}, {nv, nv},
                                    {m, 2 * nv}, {m, nv}}}, {&x.in.q, &x.in.v, &x.in.x}, threads,
                                    [&](long i, auto& d, Data& data, ContactData& cd) {
          Eigen::VectorXd q1(model.nq), v1(nv), a(nv), lambda(m);  // (the step's values: not returned)
          shooting_step_derivatives(model, data, cd, x.in.q.row(i), x.in.v.row(i), x.in.x.row(i), h, x.held,
                                    x.touching, q1, v1, a, lambda, d[0], d[1], d[2], d[3], d[4], d[5]);
        });
      },
      py::arg("model"), py::arg("q"), py::arg("v"), py::arg("tau"), py::arg("h"), py::arg("held"),
      py::arg("touching") = py::tuple(), py::arg("kind") = "point", py::arg("threads") = 1,
      R"doc(Analytical Jacobians of shooting_step: (dx1_dx, dx1_dtau, da_dx, da_dtau, dlambda_dx, dlambda_dtau).

The arguments of shooting_step; x = (q, v) and x1 = (q1, v1) in the tangent space (q perturbed as
integrate(model, q, dq), as rnea_derivatives), lambda = forces.ravel() (m = 3 | 6 len(held) rows, world axes).
q (nq,), v (nv,), tau (nv,): dx1_dx (2 nv, 2 nv), dx1_dtau (2 nv, nv), da_dx (nv, 2 nv), da_dtau (nv, nv),
dlambda_dx (m, 2 nv), dlambda_dtau (m, nv); (N, .) batches add a leading N. Units for revolute joints: dx1_dx
blocks dq1/dq [1], dq1/dv [s], dv1/dq [1/s], dv1/dv [1]; dx1_dtau [s^2/(kg m^2)] and [s/(kg m^2)]; da_dx
[1/s^2 | 1/s], da_dtau [1/(kg m^2)]; dlambda_dx [N/rad | N s/rad], dlambda_dtau [1/m].
By the chain rule over the step: constrained_dynamics_derivatives (aba_derivatives in flight),
integrate_derivatives, the implicit function theorem on the projection c(integrate(q~, B(q~) mu)) = c(q) with
K = D1 B, S = (G1 K)^-1, G1 = G(q1), G0 = G(q), D0, D1 = integrate_derivatives(q~, B mu):
dq1 = (1 - K S G1) (D0 + D1 d(B mu)/dq~) dq~ + K S G0 dq, the curvature d(M^-1 G^T mu)/dq analytical
(M^-1 (d(G^T mu)/dq - d(M w)/dq), w = B mu: one rnea_derivatives pass), and impulse_dynamics_derivatives at
(q1, v~). threads: a batch's states on up to that many threads (0: all cores; 1: this one), each with its own
workspace, the same bits whatever the threads (tests/dynamics/test_shooting_step.py). ValueError as shooting_step,
for threads < 0, and for a held set redundant at q (its forces' derivatives are not computed, as
constrained_dynamics_derivatives); in a batch, the first failing state's.)doc");
}

// A list of K frame sets (lists of names) of one kind, each possibly empty.
static std::vector<HeldFrames> frame_sets(const Model& model, const py::handle& sets, size_t K, const char* name,
                                          const std::string& kind) {
  std::vector<HeldFrames> out;
  try {
    for (const py::handle& frames : py::iter(sets)) out.push_back(optional_held_frames(model, frames, kind));
  } catch (const py::error_already_set&) {
    throw InvalidArgument(std::string("shooting_rollout: ") + name + " must be a list of lists of frame names");
  }
  if (out.size() != K)
    throw InvalidArgument(std::string("shooting_rollout: ") + name + " has " + std::to_string(out.size()) +
                          " frame sets, expected " + std::to_string(K));
  return out;
}

static void expose_shooting_rollout(py::module_& m) {
  m.def(
      "shooting_rollout",
      [](const Model& model, const py::handle& x_start, const py::handle& x, const py::handle& u,
         const py::handle& dx, const py::handle& du, double alpha, const py::handle& gains, const py::handle& gaps,
         double h, const py::handle& held_names, const py::handle& touching_names, const std::vector<int>& actuated,
         const Eigen::VectorXd& tau_max, const std::string& kind) {
        const long nq = model.nq, nv = model.nv, nu = long(actuated.size());
        const Input X = to_input(x, "x", nq + nv, true), X0 = to_input(x_start, "x_start", nq + nv, false);
        check_configuration(model, X), check_configuration(model, X0);
        const long K = X.batch;
        if (K < 1) throw InvalidArgument("shooting_rollout: x must be a (K, nq + nv) array of K >= 1 knots");
        const Input U = to_input(u, "u", nu, true), dX = to_input(dx, "dx", 2 * nv, true),
                    dU = to_input(du, "du", nu, true), gap = to_input(gaps, "gaps", 2 * nv, true),
                    gain = to_input(gains, "gains", nu * 2 * nv, true);
        for (const Input* in : {&U, &dX, &dU, &gap, &gain})
          if (in->batch != K)
            throw InvalidArgument("shooting_rollout: " + in->name + " must have K = " + std::to_string(K) +
                                  " rows (one per knot of x)" + (in == &gain ? ", each a (nu, 2 nv) gain in row order"
                                                                               : ""));
        std::vector<bool> seen(size_t(nv), false);
        for (const int i : actuated) {
          if (i < 0 || i >= nv || seen[size_t(i)])
            throw InvalidArgument("shooting_rollout: actuated must be distinct velocity indices in [0, nv = " +
                                  std::to_string(nv) + "), got " + std::to_string(i));
          seen[size_t(i)] = true;
        }
        if (tau_max.size() != nu || !(tau_max.array() >= 0.0).all())  // (inf: no limit)
          throw InvalidArgument("shooting_rollout: tau_max must be nu = " + std::to_string(nu) +
                                " limits >= 0 [N m | N] (inf: none)");
        if (!(alpha > 0.0 && alpha <= 1.0))
          throw InvalidArgument("shooting_rollout: alpha must be in (0, 1], got " + std::to_string(alpha));
        ShootingSchedule schedule{frame_sets(model, held_names, size_t(K), "held", kind),
                                  frame_sets(model, touching_names, size_t(K - 1), "touching", kind), h};
        const auto rows = [K](const Input& in) { return Eigen::Map<const RowMatrix>(in.array.data(), K, in.n); };
        ShootingRollout out;
        Workspace data(model);
        Lent<ContactData> cd(model);
        {
          py::gil_scoped_release release;
          shooting_rollout(model, *data, *cd, schedule, actuated, tau_max, X0.row(0), rows(X), rows(U), rows(dX),
                           rows(dU), rows(gain), rows(gap), alpha, out);
        }
        return py::make_tuple(out.x, out.u, out.a, out.forces, out.gaps);
      },
      py::arg("model"), py::arg("x_start"), py::arg("x"), py::arg("u"), py::arg("dx"), py::arg("du"), py::arg("alpha"),
      py::arg("gains"), py::arg("gaps"), py::arg("h"), py::arg("held"), py::arg("touching"), py::arg("actuated"),
      py::arg("tau_max"), py::arg("kind") = "point",
      R"doc(FDDP's closed-loop rollout of an SQP step over a shooting trajectory: returns (x, u, a, forces, gaps).

With the K = N + 1 knots x (K, nq + nv) = (q_k, v_k), their actuated torques u (K, nu) (tau = S u: tau[actuated[i]]
= u[i]), the step dx (K, 2 nv) (tangent space), du (K, nu), the feedback gains (K, nu * 2 nv) (row k the (nu, 2 nv)
gain K_k in row order), the current gaps (K, 2 nv) and x- = x (+) alpha dx:
  x^_0 = x-_0,   u^_k = clip(u_k + alpha du_k + K_k (x^_k (-) x-_k), -tau_max, tau_max),
  x^_{k+1} = shooting_step(x^_k, S u^_k, h, held[k], touching[k]) (+) (1 - alpha) gaps_{k+1}
(Mastalli et al., "Crocoddyl", ICRA 2020), the last knot's acceleration and forces by constrained_dynamics with
held[N] (aba when empty). held: K frame sets (names), touching: K - 1, one contact kind. Returns x^ (K, nq + nv),
u^ (K, nu), a (K, nv), forces (K, m) (lambda_k, world axes, in the first 3 | 6 len(held[k]) entries, zeros after;
m the largest of those) and the new gaps (K, 2 nv): gaps_0 = x_start (-) x^_0, gaps_{k+1} = the step (-) x^_{k+1}
((-): difference on q, v_b - v_a). ValueError for inputs of the wrong shape or not finite, alpha outside (0, 1],
tau_max < 0 or NaN, actuated indices out of range or repeated, and as shooting_step at the first interval that refuses
its state.)doc");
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
        Eigen::VectorXd a(model.nv), lambda(held.rows());
        const long nv = model.nv, m = held.rows();
        return derivative_arrays<6>(model, in.batch, {{{nv, nv}, {nv, nv}, {nv, nv}, {m, nv}, {m, nv}, {m, nv}}},
                                    in.inputs(), 1, [&](long i, auto& x, Data& data, ContactData& cd) {
          constrained_dynamics_derivatives(model, data, cd, in.q.row(i), in.v.row(i), in.x.row(i), held, a, lambda,
                                           x[0], x[1], x[2], x[3], x[4], x[5]);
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
        Eigen::VectorXd v_plus(model.nv), impulses(held.rows());
        const long nv = model.nv, m = held.rows();
        return derivative_arrays<4>(model, batch_size({&Q, &V}), {{{nv, nv}, {nv, nv}, {m, nv}, {m, nv}}}, {&Q, &V},
                                    1, [&](long i, auto& x, Data& data, ContactData& cd) {
          impulse_dynamics_derivatives(model, data, cd, Q.row(i), V.row(i), held, restitution, v_plus, impulses, x[0],
                                       x[1], x[2], x[3]);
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

  expose_shooting_step(m);
  expose_shooting_rollout(m);
  expose_ground_contact(m);
}

}  // namespace pyoptc::bind
