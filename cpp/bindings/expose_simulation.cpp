// simulate / simulate_batch and the C++ controllers.
#include <thread>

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
  void torque(int k, double s, const ConstVec& q, const ConstVec& v, Data&, OutVec tau) const override {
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

// (1 or steps(+1), n) rows from a vector (constant) or a table; steps < 0: any number of rows
// (checked against the simulation later).
static Samples to_samples(const py::handle& x, const std::string& name, long n, long steps) {
  const Input in = to_input(x, name, n, true);
  const long rows = in.batch < 0 ? 1 : in.batch;
  if (steps >= 0 && in.batch >= 0 && rows != steps && rows != steps + 1)
    throw InvalidArgument(name + " has " + std::to_string(rows) + " rows; expected " + std::to_string(steps) +
                          " (one per step) or " + std::to_string(steps + 1) + " (one per knot)");
  Samples out;
  out.rows.resize(rows, n);
  for (long r = 0; r < rows; ++r) out.rows.row(r) = in.row(r).transpose();
  return out;
}

static SimulationOptions options(const Model& model, double dt, long steps, const std::string& method, bool saturate,
                                 double rtol, double atol, bool record_energy) {
  if (!(dt > 0) || !std::isfinite(dt)) throw InvalidArgument("dt must be a positive number of seconds, got " + std::to_string(dt));
  if (steps < 1) throw InvalidArgument("steps must be >= 1, got " + std::to_string(steps));
  if (steps >= std::numeric_limits<int>::max())
    throw InvalidArgument("steps = " + std::to_string(steps) + " is too many for one call (at most 2^31 - 2)");
  if (!(rtol > 0) || !(atol > 0)) throw InvalidArgument("rtol and atol must be > 0");
  SimulationOptions o;
  o.record_energy = record_energy;
  o.dt = dt, o.steps = int(steps), o.method = parse_method(method), o.saturate = saturate, o.rtol = rtol, o.atol = atol;
  return o;
}

// The torque source of one rollout: a controller, a Python callable, or an open-loop table.
static std::shared_ptr<const TorqueSource> make_source(const Model& model, const py::object& torque,
                                                       const py::object& controller, const std::string& interpolation,
                                                       double dt, long steps) {
  if (!controller.is_none() && !torque.is_none()) throw InvalidArgument("give torque or controller, not both");
  if (!controller.is_none()) {
    if (py::isinstance<JointController>(controller)) {
      auto c = controller.cast<std::shared_ptr<JointController>>();
      if (c->model->nq != model.nq || c->model->nv != model.nv)
        throw InvalidArgument("the controller's model has nq=" + std::to_string(c->model->nq) + ", nv=" +
                              std::to_string(c->model->nv) + "; the simulated model has nq=" + std::to_string(model.nq) +
                              ", nv=" + std::to_string(model.nv));
      for (const Samples* s : {&c->q_ref, &c->v_ref, &c->a_ref, &c->tau_ref})
        if (s->rows.rows() != 1 && s->rows.rows() != steps + 1 && s->rows.rows() != steps)
          throw InvalidArgument("the controller's reference has " + std::to_string(s->rows.rows()) +
                                " rows; this simulation has " + std::to_string(steps + 1) + " knots");
      return c;
    }
    if (!PyCallable_Check(controller.ptr()))
      throw InvalidArgument("controller must be a pyoptc.control controller or a callable tau = f(t, q, v)");
    auto c = std::make_shared<PythonController>();
    c->f = controller.cast<py::function>(), c->dt = dt, c->nv = model.nv;
    return c;
  }
  if (interpolation != "zoh" && interpolation != "linear")
    throw InvalidArgument("interpolation must be 'zoh' or 'linear', got '" + interpolation + "'");
  auto open = std::make_shared<OpenLoop>();
  open->tau = torque.is_none() ? Samples{Eigen::MatrixXd::Zero(1, model.nv)} : to_samples(torque, "torque", model.nv, steps);
  open->linear = interpolation == "linear";
  return open;
}

static py::dict to_dict(const SimulationResult& r) {
  py::dict d;
  d["t"] = r.t, d["q"] = r.q, d["v"] = r.v, d["a"] = r.a, d["tau"] = r.tau, d["energy"] = r.energy;
  d["substeps"] = r.substeps;
  return d;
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
                       const py::handle& a_ref, const py::handle& tau_ref, const py::handle& kp, const py::handle& kd) {
             auto c = std::make_shared<JointController>();
             if (law == "pd") c->law = FeedbackLaw::pd;
             else if (law == "pd_gravity") c->law = FeedbackLaw::pd_gravity;
             else if (law == "computed_torque") c->law = FeedbackLaw::computed_torque;
             else if (law == "pd_feedforward") c->law = FeedbackLaw::pd_feedforward;
             else throw InvalidArgument("unknown law '" + law + "' (expected pd, pd_gravity, computed_torque or pd_feedforward)");
             if (model->floating_base) throw InvalidArgument("joint controllers need a fixed-base model");
             c->model = model;
             c->q_ref = to_samples(q_ref, "q_ref", model->nq, -1);
             c->v_ref = v_ref.is_none() ? Samples{Eigen::MatrixXd::Zero(1, model->nv)} : to_samples(v_ref, "v_ref", model->nv, -1);
             c->a_ref = a_ref.is_none() ? Samples{Eigen::MatrixXd::Zero(1, model->nv)} : to_samples(a_ref, "a_ref", model->nv, -1);
             c->tau_ref = tau_ref.is_none() ? Samples{Eigen::MatrixXd::Zero(1, model->nv)} : to_samples(tau_ref, "tau_ref", model->nv, -1);
             const auto gains = [&](const py::handle& g, const char* name) {
               const bool scalar = py::array(py::module_::import("numpy").attr("asarray")(g)).ndim() == 0;
               Eigen::VectorXd out = scalar ? Eigen::VectorXd::Constant(model->nv, to_vector(py::make_tuple(g), name, 1)[0])
                                            : to_vector(g, name, model->nv);
               if (out.minCoeff() < 0) throw InvalidArgument(std::string(name) + " must be >= 0");
               return out;
             };
             c->kp = gains(kp, "kp"), c->kd = gains(kd, "kd");
             c->check();
             return c;
           }),
           py::arg("law"), py::arg("model"), py::arg("q_ref"), py::kw_only(), py::arg("v_ref") = py::none(),
           py::arg("a_ref") = py::none(), py::arg("tau_ref") = py::none(), py::arg("kp"), py::arg("kd"));

  m.def(
      "_simulate",
      [](const Model& model, const py::handle& q0, const py::handle& v0, double dt, long steps, const py::object& torque,
         const py::object& controller, const std::string& method, const std::string& interpolation, bool saturate,
         double rtol, double atol, bool energy) {
        const Input Q = to_input(q0, "q0", model.nq, false), V = to_input(v0, "v0", model.nv, false);
        check_configuration(model, Q);
        const SimulationOptions opt = options(model, dt, steps, method, saturate, rtol, atol, energy);
        const auto source = make_source(model, torque, controller, interpolation, dt, steps);
        SimulationResult result;
        {
          py::gil_scoped_release release;
          simulate(model, Q.row(0), V.row(0), *source, opt, result);
        }
        return to_dict(result);
      },
      py::arg("model"), py::arg("q0"), py::arg("v0"), py::arg("dt"), py::arg("steps"), py::arg("torque"),
      py::arg("controller"), py::arg("method"), py::arg("interpolation"), py::arg("saturate"), py::arg("rtol"),
      py::arg("atol"), py::arg("energy"));

  m.def(
      "_simulate_batch",
      [](const Model& model, const py::handle& q0, const py::handle& v0, double dt, long steps, const py::object& torque,
         const py::object& controller, const std::string& method, const std::string& interpolation, bool saturate,
         double rtol, double atol, bool energy, int threads) {
        const Input Q = to_input(q0, "q0", model.nq, true), V = to_input(v0, "v0", model.nv, true);
        check_configuration(model, Q);
        long B = batch_size({&Q, &V});
        // torque: None, (nv,), (steps, nv) shared by all rollouts, or (B, steps, nv) one per rollout.
        std::vector<std::shared_ptr<const TorqueSource>> sources;
        const py::array tau_array = torque.is_none() ? py::array() : py::array(torque);
        if (!torque.is_none() && tau_array.ndim() == 3) {
          if (B >= 0 && tau_array.shape(0) != B)
            throw InvalidArgument("torque has " + std::to_string(tau_array.shape(0)) + " rollouts, q0/v0 have " + std::to_string(B));
          B = tau_array.shape(0);
          for (long b = 0; b < B; ++b)
            sources.push_back(make_source(model, tau_array[py::int_(b)], controller, interpolation, dt, steps));
        } else {
          sources.push_back(make_source(model, torque, controller, interpolation, dt, steps));
        }
        if (B < 0) throw InvalidArgument("simulate_batch needs q0 or v0 of shape (B, n) (or torque of shape (B, steps, nv))");
        const SimulationOptions opt = options(model, dt, steps, method, saturate, rtol, atol, energy);
        std::vector<SimulationResult> results(B);
        std::vector<std::string> errors(B);
        {
          py::gil_scoped_release release;
          const bool python_source = dynamic_cast<const PythonController*>(sources[0].get()) != nullptr;
          const int n_threads = python_source ? 1 : std::max(1, std::min<int>(threads > 0 ? threads : int(std::thread::hardware_concurrency()), int(B)));
          auto work = [&](int w) {
            for (long b = w; b < B; b += n_threads) try {
                simulate(model, Q.row(b), V.row(b), *sources[sources.size() == 1 ? 0 : b], opt, results[b]);
              } catch (const std::exception& e) {
                errors[b] = e.what();
              }
          };
          std::vector<std::thread> pool;
          for (int w = 1; w < n_threads; ++w) pool.emplace_back(work, w);
          work(0);
          for (auto& t : pool) t.join();
        }
        for (long b = 0; b < B; ++b)
          if (!errors[b].empty()) throw InvalidArgument("rollout " + std::to_string(b) + ": " + errors[b]);
        // Stack (B, steps + 1, n).
        const long K1 = steps + 1;
        auto stack = [&](auto member, long n) {
          py::array_t<double> out({B, K1, n});
          double* p = out.mutable_data();
          for (long b = 0; b < B; ++b) {
            const Eigen::MatrixXd& X = results[b].*member;
            Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(p + b * K1 * n, K1, n) = X;
          }
          return out;
        };
        py::dict d;
        d["t"] = results[0].t;
        d["q"] = stack(&SimulationResult::q, model.nq), d["v"] = stack(&SimulationResult::v, model.nv);
        d["a"] = stack(&SimulationResult::a, model.nv), d["tau"] = stack(&SimulationResult::tau, model.nv);
        Eigen::MatrixXd energies(B, K1);
        for (long b = 0; b < B; ++b) energies.row(b) = results[b].energy.transpose();
        d["energy"] = energies;
        return d;
      },
      py::arg("model"), py::arg("q0"), py::arg("v0"), py::arg("dt"), py::arg("steps"), py::arg("torque"),
      py::arg("controller"), py::arg("method"), py::arg("interpolation"), py::arg("saturate"), py::arg("rtol"),
      py::arg("atol"), py::arg("energy"), py::arg("threads"));
}

}  // namespace pyoptc::bind
