#include "pyoptc/simulate.hpp"

#include <cmath>
#include <string>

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
  Data& control_data;
  bool saturate;
  Vec limit;  // saturation_limits(model) when saturating
  int k = 0;
  Vec held;
  void begin_step(int step, const Vec& x) {
    k = step;
    held.resize(model.nv);
    evaluate(0.0, x, held);
  }
  void evaluate(double s, const Vec& x, Vec& tau) {
    tau.resize(model.nv);
    source.torque(k, s, x.head(model.nq), x.tail(model.nv), control_data, tau);
    if (saturate) tau = tau.cwiseMax(-limit).cwiseMin(limit);
  }
  const Vec& at(double s, const Vec& x, Vec& buffer) {
    if (!source.varies_within_step()) return held;
    evaluate(s, x, buffer);
    return buffer;
  }
};

}  // namespace

Eigen::VectorXd saturation_limits(const Model& model) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  Eigen::VectorXd limit(model.nv);
  for (int i = 0; i < model.n_bodies(); ++i)
    for (int k = model.idx_v[i]; k < model.idx_v[i] + model.nv_joint[i]; ++k) {
      const double effort = model.effort_limit[k];
      limit[k] = model.joint_type[i] == JointType::free_flyer ? inf
                 : !model.actuated[k]                         ? 0.0
                 : effort > 0                                 ? effort
                                                              : inf;
    }
  return limit;
}

void simulate(const Model& model, const ConstVec& q0, const ConstVec& v0, const TorqueSource& source,
              const SimulationOptions& opt, SimulationResult& out) {
  thread_local Data data, control_data;
  data.resize(model);
  control_data.resize(model);
  const int nq = model.nq, nv = model.nv, K = opt.steps;
  const double dt = opt.dt;
  out.t = Vec::LinSpaced(K + 1, 0.0, K * dt);
  out.q.resize(K + 1, nq), out.v.resize(K + 1, nv), out.a.resize(K + 1, nv), out.tau.resize(K + 1, nv);
  out.energy.resize(K + 1);
  out.substeps = 0;

  Dynamics f{model, data, dt};
  StepTorque torque{model, source, control_data, opt.saturate, opt.saturate ? saturation_limits(model) : Vec()};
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
            ++out.substeps;
          }
          h *= std::clamp(0.9 * std::pow(std::max(norm, 1e-10), -0.2), 0.2, 5.0);
        }
        break;
      }
    }
    normalize_configuration(model, x.head(nq));
    check_finite(x, k + 1, dt);
  }
  if (opt.method != Method::dopri5) out.substeps = K;
  torque.begin_step(K, x);
  f.step = K;
  f(x, torque.held, k1);
  record(K, k1);
}

}  // namespace pyoptc
