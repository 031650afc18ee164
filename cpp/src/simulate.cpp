#include "pyoptc/simulate.hpp"

#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <string>
#include <thread>

#include "pyoptc/aba.hpp"
#include "pyoptc/energy.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/integrate.hpp"

namespace pyoptc {
namespace {

using Vec = Eigen::VectorXd;

void check_finite(const Vec& x, int step, double dt) {
  if (!x.allFinite())
    throw InvalidArgument("simulation diverged at step " + std::to_string(step) + " (t = " +
                          std::to_string(step * dt) + " s): the state is not finite; try a smaller dt");
}

// dx/dt = (qdot(q, v), aba(q, v, tau)) for the stacked state x = [q; v].
struct Dynamics {
  const Model& model;
  Data& data;
  double dt;
  int step = 0;  // for the divergence message
  void operator()(const Vec& x, const Vec& tau, Vec& dx) const {
    check_finite(x, step, dt);  // a stage state may blow up before the step's end
    const auto q = x.head(model.nq), v = x.tail(model.nv);
    configuration_rate(model, q, v, dx.head(model.nq));
    aba(model, data, q, v, tau, dx.tail(model.nv));
  }
};

// The torque over step k at fraction s (feedback sources are held from s = 0).
struct StepTorque {
  const Model& model;
  const TorqueSource& source;
  bool saturate;
  int k = 0;
  Vec held;
  void begin_step(int step, const Vec& x) {
    k = step;
    held.resize(model.nv);
    evaluate(0.0, x, held);
  }
  void evaluate(double s, const Vec& x, Vec& tau) {
    tau.resize(model.nv);
    source.torque(k, s, x.head(model.nq), x.tail(model.nv), tau);
    if (saturate) pyoptc::saturate(model, tau);
  }
  const Vec& at(double s, const Vec& x, Vec& buffer) {
    if (!source.varies_within_step()) return held;
    evaluate(s, x, buffer);
    return buffer;
  }
};

}  // namespace

void check_options(const SimulationOptions& o) {
  if (!(o.dt > 0) || !std::isfinite(o.dt))
    throw InvalidArgument("dt must be a positive number of seconds, got " + std::to_string(o.dt));
  if (o.steps < 1) throw InvalidArgument("steps must be >= 1, got " + std::to_string(o.steps));
  if (!(o.rtol > 0) || !(o.atol > 0)) throw InvalidArgument("rtol and atol must be > 0");
  if (o.max_substeps < 1) throw InvalidArgument("max_substeps must be >= 1");
}

void saturate(const Model& model, OutVec tau) {
  assert(tau.size() == model.nv);
  for (int i = 0; i < model.n_bodies(); ++i)
    if (model.joint_type[i] != JointType::free_flyer) {
      const int k = model.idx_v[i];
      const double limit = !model.actuated[k] ? 0.0 : model.effort_limit[k] > 0 ? model.effort_limit[k]
                                                                                : std::numeric_limits<double>::infinity();
      tau[k] = std::clamp(tau[k], -limit, limit);
    }
}

Trajectory SimulationResult::view() {
  return {{q.data(), q.rows(), q.cols()}, {v.data(), v.rows(), v.cols()}, {a.data(), a.rows(), a.cols()},
          {tau.data(), tau.rows(), tau.cols()}, {energy.data(), energy.size()}};
}

void simulate(const Model& model, const ConstVec& q0, const ConstVec& v0, const TorqueSource& source,
              const SimulationOptions& opt, SimulationResult& out) {
  const long K1 = long(opt.steps) + 1;
  check_options(opt);
  out.t = Vec::LinSpaced(K1, 0.0, opt.steps * opt.dt);
  out.q.resize(K1, model.nq), out.v.resize(K1, model.nv), out.a.resize(K1, model.nv), out.tau.resize(K1, model.nv);
  out.energy.resize(K1);
  out.substeps = simulate(model, q0, v0, source, opt, out.view());
}

long simulate(const Model& model, const ConstVec& q0, const ConstVec& v0, const TorqueSource& source,
              const SimulationOptions& opt, Trajectory out) {
  assert(q0.size() == model.nq && v0.size() == model.nv && out.q.rows() == opt.steps + 1 &&
         out.q.cols() == model.nq && out.v.cols() == model.nv && out.a.cols() == model.nv &&
         out.tau.cols() == model.nv && out.energy.size() == opt.steps + 1);
  check_options(opt);
  source.check(model, opt.steps);
  Workspace workspace(model);  // (calls made by the source, e.g. a Python controller, get their own)
  Data& data = *workspace;
  const int nq = model.nq, nv = model.nv, K = opt.steps;
  const double dt = opt.dt;
  long accepted = 0;  // dopri5 substeps

  Dynamics f{model, data, dt};
  StepTorque torque{model, source, opt.saturate};
  Vec x(nq + nv), dx(nq + nv), tmp(nq + nv), buffer(nv);
  x << q0, v0;
  normalize_configuration(model, x.head(nq));
  Vec k1(nq + nv), k2(nq + nv), k3(nq + nv), k4(nq + nv), k5(nq + nv), k6(nq + nv), k7(nq + nv);
  double h = dt;  // dopri5 substep, carried over between steps

  // Knot k: the state, the torque held over step k and a_k = aba(q_k, v_k, tau_k) (= the
  // first stage of every method, so it costs nothing extra).
  auto record = [&](int k, const Vec& dx_k) {
    const auto q = x.head(nq), v = x.tail(nv);
    out.q.row(k) = q.transpose();
    out.v.row(k) = v.transpose();
    out.tau.row(k) = torque.held.transpose();
    out.a.row(k) = dx_k.tail(nv).transpose();
    out.energy[k] = opt.record_energy ? mechanical_energy(model, data, q, v)
                                      : std::numeric_limits<double>::quiet_NaN();
  };

  for (int k = 0; k < K; ++k) {
    torque.begin_step(k, x);
    f.step = k;
    f(x, torque.held, k1);  // stage 1 of every method: dx/dt at (x_k, tau_k)
    record(k, k1);
    switch (opt.method) {
      case Method::euler:
        x += dt * k1;
        break;
      case Method::semi_implicit_euler:
        dx = k1;
        x.tail(nv) += dt * dx.tail(nv);                                  // v_new = v + dt a(q, v)
        configuration_rate(model, x.head(nq), x.tail(nv), dx.head(nq));  // q_new = q + dt qdot(q, v_new)
        x.head(nq) += dt * dx.head(nq);
        break;
      case Method::rk4:
        tmp = x + 0.5 * dt * k1;
        f(tmp, torque.at(0.5, tmp, buffer), k2);
        tmp = x + 0.5 * dt * k2;
        f(tmp, torque.at(0.5, tmp, buffer), k3);
        tmp = x + dt * k3;
        f(tmp, torque.at(1.0, tmp, buffer), k4);
        x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        break;
      case Method::dopri5: {
        // Dormand-Prince 5(4): advance over [0, dt] with error-controlled substeps h.
        constexpr double c2 = 1. / 5, c3 = 3. / 10, c4 = 4. / 5, c5 = 8. / 9;
        constexpr double a21 = 1. / 5, a31 = 3. / 40, a32 = 9. / 40, a41 = 44. / 45, a42 = -56. / 15,
                         a43 = 32. / 9, a51 = 19372. / 6561, a52 = -25360. / 2187, a53 = 64448. / 6561,
                         a54 = -212. / 729, a61 = 9017. / 3168, a62 = -355. / 33, a63 = 46732. / 5247,
                         a64 = 49. / 176, a65 = -5103. / 18656, a71 = 35. / 384, a73 = 500. / 1113,
                         a74 = 125. / 192, a75 = -2187. / 6784, a76 = 11. / 84;
        // error = 5th- minus 4th-order weights
        constexpr double e1 = 71. / 57600, e3 = -71. / 16695, e4 = 71. / 1920, e5 = -17253. / 339200,
                         e6 = 22. / 525, e7 = -1. / 40;
        double s = 0.0;  // time into the step
        int substeps = 0;
        while (s < dt * (1 - 1e-12)) {
          if (++substeps > opt.max_substeps)
            throw InvalidArgument("dopri5: more than " + std::to_string(opt.max_substeps) +
                                  " substeps in step " + std::to_string(k) + " (stiff or diverging)");
          h = std::min(h, dt - s);
          auto F = [&](double c, const Vec& xs, Vec& kout) { f(xs, torque.at((s + c * h) / dt, xs, buffer), kout); };
          if (s > 0) F(0, x, k1);  // (at s = 0, k1 is the knot's)
          tmp = x + h * a21 * k1;
          F(c2, tmp, k2);
          tmp = x + h * (a31 * k1 + a32 * k2);
          F(c3, tmp, k3);
          tmp = x + h * (a41 * k1 + a42 * k2 + a43 * k3);
          F(c4, tmp, k4);
          tmp = x + h * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4);
          F(c5, tmp, k5);
          tmp = x + h * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5);
          F(1.0, tmp, k6);
          Vec x5 = x + h * (a71 * k1 + a73 * k3 + a74 * k4 + a75 * k5 + a76 * k6);
          F(1.0, x5, k7);
          const Vec err = h * (e1 * k1 + e3 * k3 + e4 * k4 + e5 * k5 + e6 * k6 + e7 * k7);
          const Vec scale = (opt.atol + opt.rtol * x.cwiseAbs().cwiseMax(x5.cwiseAbs()).array()).matrix();
          const double norm = std::sqrt((err.cwiseQuotient(scale)).squaredNorm() / double(err.size()));
          if (!std::isfinite(norm)) {
            h *= 0.1;
            continue;
          }
          if (norm <= 1.0) {  // accept
            s += h;
            x = x5;
            ++accepted;
          }
          h *= std::clamp(0.9 * std::pow(std::max(norm, 1e-10), -0.2), 0.2, 5.0);
        }
        break;
      }
    }
    normalize_configuration(model, x.head(nq));
    check_finite(x, k + 1, dt);
  }
  torque.begin_step(K, x);
  f.step = K;
  f(x, torque.held, k1);
  record(K, k1);
  return opt.method == Method::dopri5 ? accepted : K;
}

Trajectory Trajectories::rollout(const Model& model, int steps, long b) const {
  const long K1 = long(steps) + 1, nq = model.nq, nv = model.nv;
  return {{q + b * K1 * nq, K1, nq}, {v + b * K1 * nv, K1, nv}, {a + b * K1 * nv, K1, nv},
          {tau + b * K1 * nv, K1, nv}, {energy + b * K1, K1}};
}

void simulate_batch(const Model& model, long B, const Eigen::Ref<const RowMatrix>& q0,
                    const Eigen::Ref<const RowMatrix>& v0,
                    const std::vector<std::shared_ptr<const TorqueSource>>& sources,
                    const SimulationOptions& opt, const Trajectories& out, int threads) {
  const auto rows_ok = [B](const Eigen::Ref<const RowMatrix>& x) { return x.rows() == 1 || x.rows() == B; };
  if (B < 0 || !rows_ok(q0) || !rows_ok(v0) || q0.cols() != model.nq || v0.cols() != model.nv)
    throw InvalidArgument("simulate_batch: q0 must be (1 or B, nq) and v0 (1 or B, nv)");
  if (B == 0) return;
  if (sources.size() != 1 && long(sources.size()) != B)
    throw InvalidArgument("simulate_batch: one torque source, or one per rollout (" + std::to_string(B) + ")");
  check_options(opt);
  bool thread_safe = true;
  for (const auto& s : sources) {
    if (!s) throw InvalidArgument("simulate_batch: a torque source is missing");
    s->check(model, opt.steps);
    thread_safe = thread_safe && s->thread_safe();
  }
  // Rollouts are handed out in order, so the first failure by index is the first reported.
  std::atomic<long> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;
  long first_failure = B;
  std::exception_ptr error;
  auto work = [&] {
    for (long b; !failed.load(std::memory_order_relaxed) && (b = next.fetch_add(1)) < B;) try {
        const auto& source = *sources[sources.size() == 1 ? 0 : b];
        simulate(model, q0.row(q0.rows() == 1 ? 0 : b).transpose(), v0.row(v0.rows() == 1 ? 0 : b).transpose(),
                 source, opt, out.rollout(model, opt.steps, b));
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (b < first_failure) first_failure = b, error = std::current_exception();
        failed = true;
      }
  };
  const long wanted = thread_safe ? std::min<long>(B, threads > 0 ? threads : std::max(1u, std::thread::hardware_concurrency())) : 1;
  {
    std::vector<std::thread> pool;
    struct JoinAll {  // no thread is left joinable, whatever happens below
      std::vector<std::thread>& pool;
      ~JoinAll() {
        for (auto& t : pool)
          if (t.joinable()) t.join();
      }
    } join_all{pool};
    try {
      pool.reserve(size_t(wanted - 1));
      for (long w = 1; w < wanted; ++w) pool.emplace_back(work);
    } catch (const std::exception&) {  // (out of threads or memory: the ones running share the work)
    }
    work();
  }
  if (!error) return;
  try {
    std::rethrow_exception(error);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument("rollout " + std::to_string(first_failure) + ": " + e.what());
  }
}

}  // namespace pyoptc
