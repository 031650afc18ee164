#include "pyoptc/simulate.hpp"

#include <cmath>
#include <exception>
#include <memory>
#include <string>

#include "pyoptc/aba.hpp"
#include "pyoptc/derivatives.hpp"
#include "pyoptc/energy.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/integrate.hpp"
#include "pyoptc/parallel.hpp"
#include "pyoptc/time_stepping.hpp"

namespace pyoptc {
namespace {

using Vec = Eigen::VectorXd;

void check_finite(const Vec& x, int step, double dt) {
  if (!x.allFinite())
    throw InvalidArgument("simulation diverged at step " + std::to_string(step) + " (t = " +
                          std::to_string(step * dt) + " s): the state is not finite; try a smaller dt");
}

// dx/dt = (qdot(q, v), aba(q, v, tau)) for the stacked state x = [q; v]. With contacts, a step's first
// stage is the contact stepper's (ContactStepper::step: a_free, plus the contact impulses / dt when a contact
// can touch within the step, which makes the step semi-implicit Euler).
struct Dynamics {
  const Model& model;
  Data& data;
  double dt;
  int step = 0;  // for the divergence message
  ContactStepper* contact = nullptr;
  void operator()(const Vec& x, const Vec& tau, Vec& dx, bool first_stage = false) const {
    check_finite(x, step, dt);  // a stage state may blow up before the step's end
    const auto q = x.head(model.nq), v = x.tail(model.nv);
    configuration_rate(model, q, v, dx.head(model.nq));
    if (first_stage && contact)
      contact->step(data, q, v, tau, dt, dx.tail(model.nv));
    else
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

// The tangent-linear model of the integrator (for Sensitivities), in plain coordinates
// y = (q, v) (ny = nq + nv): each stage value of a step gets its Jacobian with respect to
// z = (y_k, tau_a, tau_b), tau_a / tau_b the torque-table rows the step reads (nz = ny + 2 nv).
// The line computing a stage's Jacobian mirrors the line computing its value.
struct Linearization {
  const Model& model;
  Data& data;
  const OpenLoop& table;
  bool saturate;
  int nq, nv, ny, nz;
  Eigen::MatrixXd dy0, dk1, dk2, dk3, dk4, dtmp, dy;  // (ny, nz); dy0 = [I 0 0]
  Eigen::MatrixXd da_dq, da_dv, da_dtau, T, dqdot_dq, dqdot_dv, N;
  Vec qs;
  std::vector<Eigen::MatrixXd> steps;  // d y_{k+1} / d z_k

  Linearization(const Model& m, Data& d, const OpenLoop& source, bool sat, int K)
      : model(m), data(d), table(source), saturate(sat), nq(m.nq), nv(m.nv), ny(m.nq + m.nv), nz(ny + 2 * nv),
        dy0(Eigen::MatrixXd::Identity(ny, nz)), dk1(ny, nz), dk2(ny, nz), dk3(ny, nz), dk4(ny, nz), dtmp(ny, nz),
        dy(ny, nz), da_dq(nv, nv), da_dv(nv, nv), da_dtau(nv, nv), T(nv, nq), dqdot_dq(nq, nq), dqdot_dv(nq, nv),
        N(nq, nq), qs(nq), steps(size_t(K)) {}

  // Which table row a knot reads (as Samples::row).
  long row(long k) const { return table.tau.rows.rows() == 1 ? 0 : std::min<long>(k, table.tau.rows.rows() - 1); }

  // dk = d f(y, tau) / dz for a stage y with Jacobian dy, tau read at fraction s of the step:
  //   dqdot = Qq dq + Qv dv,  da = A_q T dq + A_v dv + M^-1 dtau,
  //   tau = sat((1 - s) tau_a + s tau_b) (linear interpolation) or sat(tau_a) (held).
  void stage(const Vec& y, const Vec& tau, double s, const Eigen::MatrixXd& dy_s, Eigen::MatrixXd& dk) {
    qs = y.head(nq);
    normalize_configuration(model, qs);
    const auto v = y.tail(nv);
    configuration_rate_derivatives(model, qs, v, dqdot_dq, dqdot_dv);
    configuration_to_tangent(model, y.head(nq), T);
    aba_derivatives(model, data, qs, v, tau, da_dq, da_dv, da_dtau);
    dk.topRows(nq).noalias() = dqdot_dq * dy_s.topRows(nq) + dqdot_dv * dy_s.bottomRows(nv);
    dk.bottomRows(nv).noalias() = da_dq * (T * dy_s.topRows(nq)) + da_dv * dy_s.bottomRows(nv);
    const double wb = table.varies_within_step() ? s : 0.0, wa = 1.0 - wb;
    if (saturate) da_dtau = da_dtau * saturation_slope(model, tau).asDiagonal();
    dk.bottomRows(nv).middleCols(ny, nv) += wa * da_dtau;
    if (wb != 0.0) dk.bottomRows(nv).rightCols(nv) += wb * da_dtau;
  }

  // An RK stage y = y_k + c K_prev: dk = d f(y, tau) / dz with dy = dy0 + c dk_prev.
  void stage_after(double c, const Eigen::MatrixXd& dk_prev, const Vec& y, const Vec& tau, double s,
                   Eigen::MatrixXd& dk) {
    dtmp = dy0 + c * dk_prev;
    stage(y, tau, s, dtmp, dk);
  }

  // Semi-implicit Euler's q update q' = q + dt qdot(q, v') at (q, v'), with dy's v rows = dv'.
  void position_update(const Vec& y_mid, double dt) {
    configuration_rate_derivatives(model, y_mid.head(nq), y_mid.tail(nv), dqdot_dq, dqdot_dv);
    dy.topRows(nq) = dy0.topRows(nq) + dt * (dqdot_dq * dy0.topRows(nq) + dqdot_dv * dy.bottomRows(nv));
  }

  // The step ends with normalize_configuration: dy_{k+1} = N(y_raw) dy.
  void end_step(int k, const Vec& y_raw) {
    normalize_configuration_jacobian(model, y_raw.head(nq), N);
    steps[size_t(k)] = dy;
    steps[size_t(k)].topRows(nq) = N * dy.topRows(nq);
  }

  // Backward pass: lambda = d x_N / d y_k, from lambda_N = diag(T(q_N), I).
  void finish(const Vec& y0, const Vec& yN, Sensitivities& out) {
    const long R = table.tau.rows.rows(), K = long(steps.size());
    Eigen::MatrixXd lambda = Eigen::MatrixXd::Zero(2 * nv, ny), E = Eigen::MatrixXd::Zero(ny, 2 * nv);
    configuration_to_tangent(model, yN.head(nq), lambda.topLeftCorner(nv, nq));
    lambda.bottomRightCorner(nv, nv).setIdentity();
    out.dx_dtau.setZero(2 * nv, R * nv);
    for (long k = K - 1; k >= 0; --k) {
      const Eigen::MatrixXd& J = steps[size_t(k)];
      out.dx_dtau.middleCols(row(k) * nv, nv).noalias() += lambda * J.middleCols(ny, nv);
      out.dx_dtau.middleCols(row(k + 1) * nv, nv).noalias() += lambda * J.rightCols(nv);
      lambda = lambda * J.leftCols(ny);
    }
    tangent_to_configuration(model, y0.head(nq), E.topLeftCorner(nq, nv));
    E.bottomRightCorner(nv, nv).setIdentity();
    out.dx_dx0 = lambda * E;
  }
};

}  // namespace

void check_options(const SimulationOptions& o) {
  if (!(o.dt > 0) || !std::isfinite(o.dt))
    throw InvalidArgument("dt must be a positive number of seconds, got " + std::to_string(o.dt));
  if (o.steps < 1) throw InvalidArgument("steps must be >= 1, got " + std::to_string(o.steps));
  if (!(o.rtol > 0) || !(o.atol > 0)) throw InvalidArgument("rtol and atol must be > 0");
  if (o.max_substeps < 1) throw InvalidArgument("max_substeps must be >= 1");
  if (o.record_every < 1)
    throw InvalidArgument("record_every must be a whole number of steps >= 1, got " + std::to_string(o.record_every));
}

long recorded_knots(const SimulationOptions& o) {
  return (long(o.steps) + o.record_every - 1) / o.record_every + 1;
}

// The bound saturate() clips joint dof k to: 0 without a motor, none for an infinite or 0 (unspecified) limit.
static double effort_bound(const Model& model, int k) {
  return !model.actuated[k] ? 0.0 : model.effort_limit[k] > 0 ? model.effort_limit[k] : std::numeric_limits<double>::infinity();
}

// The joints' dofs (a floating base's 6 come first and are left as they are: they have no motor).
static int first_joint_dof(const Model& model) { return model.floating_base ? 6 : 0; }

void saturate(const Model& model, OutVec tau) {
  assert(tau.size() == model.nv);
  for (int k = first_joint_dof(model); k < model.nv; ++k)
    tau[k] = std::clamp(tau[k], -effort_bound(model, k), effort_bound(model, k));
}

Eigen::VectorXd saturation_slope(const Model& model, const ConstVec& tau) {
  assert(tau.size() == model.nv);
  Eigen::VectorXd slope = Eigen::VectorXd::Ones(model.nv);
  for (int k = first_joint_dof(model); k < model.nv; ++k) slope[k] = std::abs(tau[k]) < effort_bound(model, k) ? 1.0 : 0.0;
  return slope;
}

Trajectory SimulationResult::view() {
  return {{q.data(), q.rows(), q.cols()}, {v.data(), v.rows(), v.cols()}, {a.data(), a.rows(), a.cols()},
          {tau.data(), tau.rows(), tau.cols()}, {energy.data(), energy.size()},
          contact_forces.size() ? contact_forces.data() : nullptr, contact_active.size() ? contact_active.data() : nullptr};
}

void simulate(const Model& model, const ConstVec& q0, const ConstVec& v0, const TorqueSource& source,
              const SimulationOptions& opt, SimulationResult& out) {
  check_options(opt);
  const long rows = recorded_knots(opt);
  out.t.resize(rows);
  for (long j = 0; j < rows; ++j) out.t[j] = double(recorded_step(opt, j)) * opt.dt;
  out.q.resize(rows, model.nq), out.v.resize(rows, model.nv), out.a.resize(rows, model.nv), out.tau.resize(rows, model.nv);
  out.energy.resize(rows);
  const long slots = opt.contacts ? long(opt.contacts->frames().size()) : 0;
  out.contact_forces.resize(slots ? rows : 0, 3 * slots), out.contact_active.resize(slots ? rows : 0, slots);
  out.substeps = simulate(model, q0, v0, source, opt, out.view());
}

long simulate(const Model& model, const ConstVec& q0, const ConstVec& v0, const TorqueSource& source,
              const SimulationOptions& opt, Trajectory out, Sensitivities* sensitivities) {
  check_options(opt);
  assert(q0.size() == model.nq && v0.size() == model.nv && out.q.rows() == recorded_knots(opt) &&
         out.q.cols() == model.nq && out.v.cols() == model.nv && out.a.cols() == model.nv &&
         out.tau.cols() == model.nv && out.energy.size() == recorded_knots(opt));
  source.check(model, opt.steps);
  Workspace workspace(model);  // (calls made by the source, e.g. a Python controller, get their own)
  Data& data = *workspace;
  const int nq = model.nq, nv = model.nv, K = opt.steps;
  const double dt = opt.dt;
  long accepted = 0;  // dopri5 substeps

  Dynamics f{model, data, dt};
  StepTorque torque{model, source, opt.saturate, 0, Vec()};
  Vec x(nq + nv), dx(nq + nv), tmp(nq + nv), buffer(nv);
  x << q0, v0;
  normalize_configuration(model, x.head(nq));
  Vec k1(nq + nv), k2(nq + nv), k3(nq + nv), k4(nq + nv), k5(nq + nv), k6(nq + nv), k7(nq + nv);
  double h = dt;  // dopri5 substep, carried over between steps
  std::unique_ptr<Linearization> lin;
  if (sensitivities) {
    const auto* table = dynamic_cast<const OpenLoop*>(&source);
    if (!table)
      throw InvalidArgument("sensitivities need an open-loop torque table (torque=...), not a controller: "
                            "differentiate the closed loop by giving the controller's torques as a table");
    if (opt.method == Method::dopri5)
      throw InvalidArgument("sensitivities are computed for euler, semi_implicit_euler and rk4, not dopri5 "
                            "(its step sizes depend on the state)");
    lin = std::make_unique<Linearization>(model, data, *table, opt.saturate, K);
  }
  std::unique_ptr<ContactStepper> contact;
  if (opt.contacts) {
    if (opt.method == Method::dopri5)
      throw InvalidArgument("contacts are stepped with euler, semi_implicit_euler or rk4, not dopri5 (a step in "
                            "which a contact can touch is semi-implicit Euler with impulses; the method integrates "
                            "the steps without contact, and an adaptive substep has no contact step)");
    if (sensitivities) throw InvalidArgument("sensitivities are not computed through contacts");
    contact = std::make_unique<ContactStepper>(model, opt.contacts);
    assert(out.contact_forces && out.contact_active);
    f.contact = contact.get();
  }
  const Vec x0 = x;

  // Row j, knot k: the state, the torque held over step k and a_k = aba(q_k, v_k, tau_k) (= the
  // first stage of every method, so it costs nothing extra), and the energy from the joint
  // placements that ABA just computed at q_k.
  const int every = opt.record_every;
  auto record = [&](long j, const Vec& dx_k) {
    const auto q = x.head(nq), v = x.tail(nv);
    out.q.row(j) = q.transpose();
    out.v.row(j) = v.transpose();
    out.tau.row(j) = torque.held.transpose();
    out.a.row(j) = dx_k.tail(nv).transpose();
    out.energy[j] = opt.record_energy ? mechanical_energy_at_placements(model, data, v)
                                      : std::numeric_limits<double>::quiet_NaN();
    if (!contact || !out.contact_forces || !out.contact_active) return;
    const int S = contact->slots();
    Eigen::Map<RowMatrix>(out.contact_forces + j * 3 * S, S, 3) = contact->forces();
    for (int s = 0; s < S; ++s) out.contact_active[j * S + s] = contact->active(s);
  };

  for (int k = 0; k < K; ++k) {
    torque.begin_step(k, x);
    f.step = k;
    f(x, torque.held, k1, true);  // stage 1 of every method: dx/dt at (x_k, tau_k)
    if (k % every == 0) record(k / every, k1);
    if (lin) lin->stage(x, torque.held, 0.0, lin->dy0, lin->dk1);
    // (a step whose contacts impulses changed v is semi-implicit Euler: velocity-level time stepping)
    switch (contact && contact->touches() ? Method::semi_implicit_euler : opt.method) {
      case Method::euler:
        x += dt * k1;
        if (lin) lin->dy = lin->dy0 + dt * lin->dk1;
        break;
      case Method::semi_implicit_euler:
        dx = k1;
        x.tail(nv) += dt * dx.tail(nv);                                  // v_new = v + dt a(q, v)
        if (lin) {
          lin->dy.bottomRows(nv) = lin->dy0.bottomRows(nv) + dt * lin->dk1.bottomRows(nv);
          lin->position_update(x, dt);
        }
        configuration_rate(model, x.head(nq), x.tail(nv), dx.head(nq));  // q_new = q + dt qdot(q, v_new)
        x.head(nq) += dt * dx.head(nq);
        break;
      case Method::rk4: {
        tmp = x + 0.5 * dt * k1;
        const Vec& tau2 = torque.at(0.5, tmp, buffer);
        f(tmp, tau2, k2);
        if (lin) lin->stage_after(0.5 * dt, lin->dk1, tmp, tau2, 0.5, lin->dk2);
        tmp = x + 0.5 * dt * k2;
        const Vec& tau3 = torque.at(0.5, tmp, buffer);
        f(tmp, tau3, k3);
        if (lin) lin->stage_after(0.5 * dt, lin->dk2, tmp, tau3, 0.5, lin->dk3);
        tmp = x + dt * k3;
        const Vec& tau4 = torque.at(1.0, tmp, buffer);
        f(tmp, tau4, k4);
        if (lin) lin->stage_after(dt, lin->dk3, tmp, tau4, 1.0, lin->dk4);
        x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        if (lin) lin->dy = lin->dy0 + dt / 6.0 * (lin->dk1 + 2.0 * lin->dk2 + 2.0 * lin->dk3 + lin->dk4);
        break;
      }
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
    if (lin) lin->end_step(k, x);
    normalize_configuration(model, x.head(nq));
    check_finite(x, k + 1, dt);
  }
  torque.begin_step(K, x);
  f.step = K;
  f(x, torque.held, k1, true);
  record(recorded_knots(opt) - 1, k1);
  if (lin) lin->finish(x0, x, *sensitivities);
  return opt.method == Method::dopri5 ? accepted : K;
}

Trajectory Trajectories::rollout(const Model& model, long K1, long b) const {
  const long nq = model.nq, nv = model.nv;
  const long S = contact_slots;
  return {{q + b * K1 * nq, K1, nq}, {v + b * K1 * nv, K1, nv}, {a + b * K1 * nv, K1, nv},
          {tau + b * K1 * nv, K1, nv}, {energy + b * K1, K1},
          contact_forces ? contact_forces + b * K1 * 3 * S : nullptr, contact_active ? contact_active + b * K1 * S : nullptr};
}

void simulate_batch(const Model& model, long B, const Eigen::Ref<const RowMatrix>& q0,
                    const Eigen::Ref<const RowMatrix>& v0,
                    const std::vector<std::shared_ptr<const TorqueSource>>& sources,
                    const SimulationOptions& opt, const Trajectories& out, int threads,
                    Sensitivities* sensitivities) {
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
  // (rollouts handed out in order: the first failure by index is the one reported, whatever the threads)
  const ParallelFailure failure = parallel_for(B, thread_safe ? worker_count(B, threads) : 1, [&](long b, long) {
    const auto& source = *sources[sources.size() == 1 ? 0 : b];
    simulate(model, q0.row(q0.rows() == 1 ? 0 : b).transpose(), v0.row(v0.rows() == 1 ? 0 : b).transpose(), source,
             opt, out.rollout(model, recorded_knots(opt), b), sensitivities ? sensitivities + b : nullptr);
  });
  if (failure.index < 0) return;
  try {
    std::rethrow_exception(failure.error);
  } catch (const InvalidArgument& e) {
    throw InvalidArgument("rollout " + std::to_string(failure.index) + ": " + e.what());
  }
}

}  // namespace pyoptc
