// simulate / simulate_batch and the C++ controllers.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "arrays.hpp"
#include "pyoptc/simulate.hpp"

namespace pyoptc::bind {

// A Python callable tau = f(t, q, v), called once per step with the GIL held (slow path).
struct PythonController : TorqueSource {
  py::function f;
  double dt = 0;
  long nv = 0;
  bool thread_safe() const override { return false; }  // (one GIL: nothing to gain)
  void check(const Model& model, int) const override {
    if (model.nv != nv) throw InvalidArgument("the controller was set up for nv = " + std::to_string(nv));
  }
  void torque(int k, double s, const ConstVec& q, const ConstVec& v, OutVec tau) const override {
    py::gil_scoped_acquire gil;
    const py::object out = f((k + s) * dt, Eigen::VectorXd(q), Eigen::VectorXd(v));
    tau = to_vector(out, "controller(t, q, v) result", nv);
  }
};

static Method parse_method(const std::string& s) {
  if (s == "euler") return Method::euler;
  if (s == "semi_implicit_euler") return Method::semi_implicit_euler;
  if (s == "rk4") return Method::rk4;
  if (s == "dopri5") return Method::dopri5;
  throw InvalidArgument("unknown method '" + s + "' (expected euler, semi_implicit_euler, rk4 or dopri5)");
}

static FeedbackLaw parse_law(const std::string& s) {
  if (s == "pd") return FeedbackLaw::pd;
  if (s == "pd_gravity") return FeedbackLaw::pd_gravity;
  if (s == "computed_torque") return FeedbackLaw::computed_torque;
  if (s == "pd_feedforward") return FeedbackLaw::pd_feedforward;
  throw InvalidArgument("unknown law '" + s + "' (expected pd, pd_gravity, computed_torque or pd_feedforward)");
}

// (rows, n) from a vector (one row) or a table (checked by the library).
static Samples to_samples(const py::handle& x, const std::string& name, long n) {
  const Input in = to_input(x, name, n, true);
  Samples out;
  out.rows = Eigen::Map<const RowMatrix>(in.array.data(), in.batch < 0 ? 1 : in.batch, n);
  return out;
}

static SimulationOptions options(double dt, long steps, const std::string& method, bool saturate, double rtol,
                                 double atol, bool record_energy, long record_every) {
  if (steps >= std::numeric_limits<int>::max())
    throw InvalidArgument("steps = " + std::to_string(steps) + " is too many for one call (at most 2^31 - 2)");
  if (record_every < 1)
    throw InvalidArgument("record_every must be a whole number of steps >= 1, got " + std::to_string(record_every));
  SimulationOptions o;
  o.record_energy = record_energy;
  o.record_every = int(std::min<long>(record_every, std::numeric_limits<int>::max()));  // (>= steps: first and last)
  o.dt = dt, o.steps = int(std::max<long>(steps, std::numeric_limits<int>::min())), o.method = parse_method(method);
  o.saturate = saturate, o.rtol = rtol, o.atol = atol;
  return o;
}

static std::shared_ptr<const TorqueSource> open_loop(Samples tau, const std::string& interpolation) {
  if (interpolation != "zoh" && interpolation != "linear")
    throw InvalidArgument("interpolation must be 'zoh' or 'linear', got '" + interpolation + "'");
  auto open = std::make_shared<OpenLoop>();
  open->tau = std::move(tau);
  open->linear = interpolation == "linear";
  return open;
}

// The torque source of one rollout: a controller, a Python callable, or an open-loop table.
static std::shared_ptr<const TorqueSource> make_source(const Model& model, const py::object& torque,
                                                       const py::object& controller, const std::string& interpolation,
                                                       double dt) {
  if (!controller.is_none() && !torque.is_none()) throw InvalidArgument("give torque or controller, not both");
  if (!controller.is_none()) {
    if (py::isinstance<JointController>(controller)) return controller.cast<std::shared_ptr<JointController>>();
    if (!PyCallable_Check(controller.ptr()))
      throw InvalidArgument("controller must be a pyoptc.control controller or a callable tau = f(t, q, v)");
    auto c = std::make_shared<PythonController>();
    c->f = controller.cast<py::function>(), c->dt = dt, c->nv = model.nv;
    return c;
  }
  return open_loop(torque.is_none() ? Samples{RowMatrix::Zero(1, model.nv)} : to_samples(torque, "torque", model.nv),
                   interpolation);
}

// A (B, rows, nv) torque table, one open-loop source per rollout.
static std::vector<std::shared_ptr<const TorqueSource>> per_rollout(const py::handle& torque, long nv,
                                                                   const std::string& interpolation) {
  const auto table = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(torque);
  if (!table) {
    PyErr_Clear();
    throw InvalidArgument("torque must be an array of numbers");
  }
  const long B = table.shape(0), rows = table.shape(1);
  if (table.shape(2) != nv)
    throw InvalidArgument("torque has shape (" + std::to_string(B) + ", " + std::to_string(rows) + ", " +
                          std::to_string(table.shape(2)) + "), expected (B, steps, nv = " + std::to_string(nv) + ")");
  const double* p = table.data();
  if (!all_finite(p, table.size()))
    for (py::ssize_t k = 0;; ++k)
      if (!std::isfinite(p[k])) throw InvalidArgument("torque contains a non-finite value (at rollout " + std::to_string(k / (rows * nv)) + ")");
  std::vector<std::shared_ptr<const TorqueSource>> sources;
  sources.reserve(size_t(B));
  for (long b = 0; b < B; ++b)
    sources.push_back(open_loop(Samples{Eigen::Map<const RowMatrix>(p + b * rows * nv, rows, nv)}, interpolation));
  return sources;
}

static py::dict to_dict(py::array_t<double> t, py::array q, py::array v, py::array a, py::array tau, py::array energy) {
  py::dict d;
  d["t"] = t, d["q"] = q, d["v"] = v, d["a"] = a, d["tau"] = tau, d["energy"] = energy;
  return d;
}

// contacts: None or a ContactGeometry (GroundContact), into the options.
static void set_contacts(SimulationOptions& opt, const py::object& contacts) {
  if (contacts.is_none()) return;
  if (!py::isinstance<ContactGeometry>(contacts))
    throw InvalidArgument("contacts must be a pyoptc.GroundContact (or None), got " +
                          std::string(py::str(py::type::of(contacts).attr("__name__"))));
  opt.contacts = contacts.cast<std::shared_ptr<ContactGeometry>>();
}

// The contact results (B, rows, slots, 3) and (B, rows, slots) (no B axis for B < 0), sized for opt.
struct ContactArrays {
  py::array_t<double> forces;
  py::array_t<bool> active;
  long slots = 0;
  ContactArrays(const SimulationOptions& opt, long B) {
    if (!opt.contacts) return;
    slots = long(opt.contacts->frames().size());
    const long rows = recorded_knots(opt);
    forces = py::array_t<double>(batch_shape(B, {rows, slots, 3}));
    active = py::array_t<bool>(batch_shape(B, {rows, slots}));
  }
  double* forces_data() { return slots ? forces.mutable_data() : nullptr; }
  bool* active_data() { return slots ? active.mutable_data() : nullptr; }
  void add_to(py::dict& d) const {
    if (slots) d["contact_forces"] = forces, d["contact_active"] = active;
  }
};

// Adds dxN_dx0 (B, 2 nv, 2 nv) and dxN_dtau (B, 2 nv, R, nv) to d, without the leading B axis for
// one rollout (B < 0); each dx_dtau (2 nv, R nv) is read as (2 nv, R, nv).
static void add_sensitivities(const Model& model, const std::vector<Sensitivities>& sens, long B, py::dict& d) {
  const long n2 = 2 * long(model.nv), R = model.nv && !sens.empty() ? long(sens[0].dx_dtau.cols()) / model.nv : 0;
  std::vector<py::ssize_t> dx0_shape{n2, n2}, dtau_shape{n2, R, long(model.nv)};
  if (B >= 0) dx0_shape.insert(dx0_shape.begin(), B), dtau_shape.insert(dtau_shape.begin(), B);
  py::array_t<double> dx0(dx0_shape), dtau(dtau_shape);
  for (size_t b = 0; b < sens.size(); ++b) {
    Eigen::Map<RowMatrix>(dx0.mutable_data() + b * n2 * n2, n2, n2) = sens[b].dx_dx0;
    Eigen::Map<RowMatrix>(dtau.mutable_data() + b * n2 * R * model.nv, n2, R * model.nv) = sens[b].dx_dtau;
  }
  d["dxN_dx0"] = dx0, d["dxN_dtau"] = dtau;
}

// The recorded knots' times [s].
static py::array_t<double> knot_times(const SimulationOptions& opt) {
  const long rows = recorded_knots(opt);
  py::array_t<double> t(rows);
  for (long j = 0; j < rows; ++j) t.mutable_data()[j] = double(recorded_step(opt, j)) * opt.dt;
  return t;
}

void expose_simulation(py::module_& m) {
  // (the module's docstrings live in pyoptc/simulation.py, the public wrapper)
  py::class_<TorqueSource, std::shared_ptr<TorqueSource>>(m, "TorqueSource", "What drives the joints in simulate().");
  py::class_<JointController, TorqueSource, std::shared_ptr<JointController>>(m, "JointController", R"doc(
Joint-space feedback in C++ around a reference sampled on the simulation's knots.

law: "pd" (tau = Kp e + Kd de), "pd_gravity" (+ g(q)), "computed_torque" (tau = M(q)(a_ref + Kp e + Kd de) + h(q, v)),
"pd_feedforward" (tau = tau_ref + Kp e + Kd de); passive joints (model.actuated False) get no torque;
model: the controller's own model (a different one = model mismatch); q_ref (nq,) or (steps + 1, nq),
v_ref / a_ref / tau_ref (nv,) or (steps + 1, nv); kp, kd (nv,) or scalars [1/s^2, 1/s] (computed torque) or [N m/rad, N m s/rad].)doc")
      .def(py::init([](const std::string& law, const ModelPtr& model, const py::handle& q_ref, const py::handle& v_ref,
                       const py::handle& a_ref, const py::handle& tau_ref, const py::handle& kp,
                       const py::handle& kd) {
             const auto samples = [&](const py::handle& x, const char* name, long n) {
               return x.is_none() ? Samples{RowMatrix::Zero(1, n)} : to_samples(x, name, n);
             };
             const auto gains = [&](const py::handle& g, const char* name) {  // a scalar: the same gain on every joint
               const bool scalar = py::array(py::module_::import("numpy").attr("asarray")(g)).ndim() == 0;
               return scalar ? Eigen::VectorXd::Constant(model->nv, to_vector(py::make_tuple(g), name, 1)[0])
                             : to_vector(g, name, model->nv);
             };
             return std::make_shared<JointController>(parse_law(law), model, samples(q_ref, "q_ref", model->nq),
                                                      samples(v_ref, "v_ref", model->nv),
                                                      samples(a_ref, "a_ref", model->nv), gains(kp, "kp"), gains(kd, "kd"),
                                                      samples(tau_ref, "tau_ref", model->nv));
           }),
           py::arg("law"), py::arg("model"), py::arg("q_ref"), py::kw_only(), py::arg("v_ref") = py::none(),
           py::arg("a_ref") = py::none(), py::arg("tau_ref") = py::none(), py::arg("kp"), py::arg("kd"));

  m.def(
      "_simulate",
      [](const Model& model, const py::handle& q0, const py::handle& v0, double dt, long steps, const py::object& torque,
         const py::object& controller, const std::string& method, const std::string& interpolation, bool saturate,
         double rtol, double atol, bool energy, long record_every, bool sensitivities, const py::object& contacts) {
        const Input Q = to_input(q0, "q0", model.nq, false), V = to_input(v0, "v0", model.nv, false);
        check_configuration(model, Q);
        SimulationOptions opt = options(dt, steps, method, saturate, rtol, atol, energy, record_every);
        set_contacts(opt, contacts);
        check_options(opt);
        const auto source = make_source(model, torque, controller, interpolation, dt);
        const long K1 = recorded_knots(opt);
        py::array_t<double> q({K1, long(model.nq)}), v({K1, long(model.nv)}), a({K1, long(model.nv)}),
            tau({K1, long(model.nv)}), e(K1);
        ContactArrays contact(opt, -1);
        const Trajectory out{{q.mutable_data(), K1, model.nq}, {v.mutable_data(), K1, model.nv},
                             {a.mutable_data(), K1, model.nv}, {tau.mutable_data(), K1, model.nv},
                             {e.mutable_data(), K1}, contact.forces_data(), contact.active_data()};
        long substeps = 0;
        std::vector<Sensitivities> sens(sensitivities ? 1 : 0);
        {
          py::gil_scoped_release release;
          substeps = simulate(model, Q.row(0), V.row(0), *source, opt, out, sensitivities ? sens.data() : nullptr);
        }
        py::dict d = to_dict(knot_times(opt), q, v, a, tau, e);
        d["substeps"] = substeps;
        if (sensitivities) add_sensitivities(model, sens, -1, d);
        contact.add_to(d);
        return d;
      },
      py::arg("model"), py::arg("q0"), py::arg("v0"), py::arg("dt"), py::arg("steps"), py::arg("torque"),
      py::arg("controller"), py::arg("method"), py::arg("interpolation"), py::arg("saturate"), py::arg("rtol"),
      py::arg("atol"), py::arg("energy"), py::arg("record_every"), py::arg("sensitivities"),
      py::arg("contacts") = py::none());

  m.def(
      "_simulate_batch",
      [](const Model& model, const py::handle& q0, const py::handle& v0, double dt, long steps, const py::object& torque,
         const py::object& controller, const std::string& method, const std::string& interpolation, bool saturate,
         double rtol, double atol, bool energy, long record_every, int threads, bool sensitivities,
         const py::object& contacts) {
        const Input Q = to_input(q0, "q0", model.nq, true), V = to_input(v0, "v0", model.nv, true);
        check_configuration(model, Q);
        long B = batch_size({&Q, &V});
        SimulationOptions opt = options(dt, steps, method, saturate, rtol, atol, energy, record_every);
        set_contacts(opt, contacts);
        check_options(opt);
        // torque: None, (nv,), (steps, nv) shared by all rollouts, or (B, steps, nv) one per rollout.
        std::vector<std::shared_ptr<const TorqueSource>> sources;
        if (!torque.is_none() && py::array(torque).ndim() == 3) {
          if (!controller.is_none()) throw InvalidArgument("give torque or controller, not both");
          sources = per_rollout(torque, model.nv, interpolation);
          if (B >= 0 && long(sources.size()) != B)
            throw InvalidArgument("torque has " + std::to_string(sources.size()) + " rollouts, q0/v0 have " + std::to_string(B));
          B = long(sources.size());
        } else {
          sources.push_back(make_source(model, torque, controller, interpolation, dt));
        }
        if (B < 0) throw InvalidArgument("simulate_batch needs q0 or v0 of shape (B, n) (or torque of shape (B, steps, nv))");
        // Rollouts are written straight into the returned arrays (B, rows, n); B = 0 gives empty ones.
        const long K1 = recorded_knots(opt);
        py::array_t<double> q({B, K1, long(model.nq)}), v({B, K1, long(model.nv)}), a({B, K1, long(model.nv)}),
            tau({B, K1, long(model.nv)}), e({B, K1});
        ContactArrays contact(opt, B);
        const Trajectories out{q.mutable_data(), v.mutable_data(), a.mutable_data(), tau.mutable_data(), e.mutable_data(),
                               contact.forces_data(), contact.active_data(), contact.slots};
        const Eigen::Map<const RowMatrix> q_rows(Q.array.data(), Q.batch < 0 ? 1 : Q.batch, model.nq),
            v_rows(V.array.data(), V.batch < 0 ? 1 : V.batch, model.nv);
        std::vector<Sensitivities> sens(sensitivities ? size_t(B) : 0);
        {
          py::gil_scoped_release release;
          simulate_batch(model, B, q_rows, v_rows, sources, opt, out, threads, sensitivities ? sens.data() : nullptr);
        }
        py::dict d = to_dict(knot_times(opt), q, v, a, tau, e);
        if (sensitivities) add_sensitivities(model, sens, B, d);
        contact.add_to(d);
        return d;
      },
      py::arg("model"), py::arg("q0"), py::arg("v0"), py::arg("dt"), py::arg("steps"), py::arg("torque"),
      py::arg("controller"), py::arg("method"), py::arg("interpolation"), py::arg("saturate"), py::arg("rtol"),
      py::arg("atol"), py::arg("energy"), py::arg("record_every"), py::arg("threads"), py::arg("sensitivities"),
      py::arg("contacts") = py::none());
}

}  // namespace pyoptc::bind
