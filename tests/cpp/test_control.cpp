// Joint controllers (control.hpp): the four laws at a state, computed torque on the exact model
// tracking a reachable reference to round-off, feedforward reproducing the open loop bit for bit,
// set-point regulation (PD leaves the gravity error G/Kp, PD + gravity none), passive joints, errors.
#include <doctest/doctest.h>

#include "common.hpp"
#include "pyoptc/errors.hpp"
#include "pyoptc/rnea.hpp"
#include "pyoptc/simulate.hpp"
#include "pyoptc/urdf.hpp"

using namespace pyoptc;
using Eigen::VectorXd;

namespace {

Samples rows(const Eigen::MatrixXd& x) { return Samples{x}; }

std::shared_ptr<JointController> controller(FeedbackLaw law, std::shared_ptr<const Model> model, const Samples& q_ref,
                                            const Samples& v_ref, const Samples& a_ref, double kp, double kd,
                                            const Samples& tau_ref = {}) {
  const int nv = model->nv;
  return std::make_shared<JointController>(law, std::move(model), q_ref, v_ref, a_ref, VectorXd::Constant(nv, kp),
                                           VectorXd::Constant(nv, kd), tau_ref);
}

SimulationResult simulate_for(const Model& model, const VectorXd& q0, const VectorXd& v0, const TorqueSource& source,
                     int steps, double dt = 1e-3) {
  SimulationOptions options;
  options.steps = steps, options.dt = dt;
  SimulationResult result;
  simulate(model, q0, v0, source, options, result);
  return result;
}

}  // namespace

TEST_CASE("the four laws at a state: PD, PD + g(q), computed torque M (a_ref + PD) + h, feedforward tau_ref + PD") {
  const test::CraigArm arm;
  const auto model = arm.model();
  test::Rng rng;
  const Eigen::MatrixXd q_ref = Eigen::MatrixXd::Random(4, 2), v_ref = Eigen::MatrixXd::Random(4, 2),
                        a_ref = Eigen::MatrixXd::Random(4, 2), tau_ref = Eigen::MatrixXd::Random(4, 2);
  const double kp = 30.0, kd = 4.0;
  const VectorXd q = rng.normal(2), v = rng.normal(2);
  const int k = 2;  // reference row k at step k
  const VectorXd e = q_ref.row(k).transpose() - q, de = v_ref.row(k).transpose() - v, pd = kp * e + kd * de;
  VectorXd tau(2);
  controller(FeedbackLaw::pd, model, rows(q_ref), rows(v_ref), rows(a_ref), kp, kd)->torque(k, 0.0, q, v, tau);
  CHECK(test::relative_error(tau, pd) < 1e-15);
  controller(FeedbackLaw::pd_gravity, model, rows(q_ref), rows(v_ref), rows(a_ref), kp, kd)->torque(k, 0.0, q, v, tau);
  CHECK(test::relative_error(tau, pd + arm.G(q)) < 1e-13);
  controller(FeedbackLaw::computed_torque, model, rows(q_ref), rows(v_ref), rows(a_ref), kp, kd)->torque(k, 0.0, q, v, tau);
  const VectorXd a_star = a_ref.row(k).transpose() + pd;
  CHECK(test::relative_error(tau, arm.M(q) * a_star + arm.V(q, v) + arm.G(q)) < 1e-13);
  controller(FeedbackLaw::pd_feedforward, model, rows(q_ref), rows(v_ref), rows(a_ref), kp, kd, rows(tau_ref))
      ->torque(k, 0.0, q, v, tau);
  CHECK(test::relative_error(tau, tau_ref.row(k).transpose() + pd) < 1e-15);
  // a one-row reference is a set point for every step
  controller(FeedbackLaw::pd, model, rows(q_ref.topRows(1)), rows(v_ref.topRows(1)), rows(a_ref.topRows(1)), kp, kd)
      ->torque(40, 0.0, q, v, tau);
  CHECK(test::relative_error(tau, kp * (q_ref.row(0).transpose() - q) + kd * (v_ref.row(0).transpose() - v)) < 1e-15);
}

TEST_CASE("closed loop on the exact model: computed torque tracks a reachable reference to round-off, feedforward "
          "bit for bit") {
  // The reference is an open-loop rollout of the same model and integrator (RK4, torque held over each
  // step): on it the errors are 0, computed torque's M a_ref + h is the table's torque, and the closed
  // loop retraces it.
  const auto model = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  const int steps = 150;  // 0.3 s
  test::Rng rng;
  auto table = std::make_shared<OpenLoop>();
  table->tau.rows = Eigen::MatrixXd::Zero(steps, 4);
  for (int k = 0; k < steps; ++k)
    table->tau.rows.row(k) = 5.0 * Eigen::RowVector4d(std::sin(0.04 * k), std::cos(0.06 * k), 0.5, -1.0);
  const VectorXd q0 = rng.configuration(*model), v0 = rng.normal(4);
  const SimulationResult open = simulate_for(*model, q0, v0, *table, steps, 2e-3);
  const auto ct = controller(FeedbackLaw::computed_torque, model, rows(open.q), rows(open.v), rows(open.a), 100.0, 20.0);
  const SimulationResult closed = simulate_for(*model, q0, v0, *ct, steps, 2e-3);
  CHECK((closed.q - open.q).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((closed.tau.topRows(steps) - table->tau.rows).cwiseAbs().maxCoeff() < 1e-11);
  const auto ff = controller(FeedbackLaw::pd_feedforward, model, rows(open.q), rows(open.v), rows(open.a), 100.0, 20.0,
                             rows(table->tau.rows));
  const SimulationResult fed = simulate_for(*model, q0, v0, *ff, steps, 2e-3);
  CHECK(fed.q == open.q);
  CHECK(fed.v == open.v);
  // off the reference, computed torque's error decays as e'' + Kd e' + Kp e = 0 (critically damped, 20 rad/s)
  const auto ct_fast =
      controller(FeedbackLaw::computed_torque, model, rows(open.q), rows(open.v), rows(open.a), 400.0, 40.0);
  const VectorXd q_off = q0 + VectorXd::Constant(4, 0.05);
  const SimulationResult tracked = simulate_for(*model, q_off, v0, *ct_fast, steps, 2e-3);
  const double e_end = (tracked.q.row(steps) - open.q.row(steps)).cwiseAbs().maxCoeff();
  CHECK(e_end == doctest::Approx(0.05 * 7.0 * std::exp(-6.0)).epsilon(0.03));  // e0 (1 + w t) exp(-w t), w t = 6
}

TEST_CASE("set-point regulation of Craig's arm: PD settles G(q)/Kp short of the set point, PD + gravity on it") {
  const test::CraigArm arm;
  const auto model = arm.model();
  const Eigen::MatrixXd target = Eigen::RowVector2d(0.6, -0.4), zero = Eigen::MatrixXd::Zero(1, 2);
  const double kp = 200.0, kd = 30.0;  // the slowest mode decays as exp(-6 t)
  const VectorXd q0 = VectorXd::Zero(2), v0 = VectorXd::Zero(2);
  const int steps = 600;  // 3 s
  const auto regulate = [&](FeedbackLaw law) {
    return simulate_for(*model, q0, v0, *controller(law, model, rows(target), rows(zero), rows(zero), kp, kd), steps, 5e-3);
  };
  const SimulationResult pd = regulate(FeedbackLaw::pd), pdg = regulate(FeedbackLaw::pd_gravity);
  const VectorXd q_pd = pd.q.row(steps).transpose(), q_pdg = pdg.q.row(steps).transpose();
  const VectorXd steady = target.row(0).transpose() - q_pd;  // Kp e = G(q) at rest
  CHECK(test::relative_error(kp * steady, arm.G(q_pd)) < 1e-5);
  CHECK(steady.norm() > 0.01);
  CHECK((q_pdg - target.row(0).transpose()).norm() < 1e-6);
}

TEST_CASE("passive joints get no torque from any law; the controllers refuse what they cannot drive") {
  const test::CraigArm arm;
  const auto model = arm.model();
  ModelChanges changes;
  changes.passive_joints = std::vector<std::string>{"link1_to_link2"};
  const auto passive = with_parameters(*model, changes);
  const Samples one = rows(Eigen::MatrixXd::Constant(1, 2, 0.3));
  VectorXd tau(2);
  for (const FeedbackLaw law : {FeedbackLaw::pd, FeedbackLaw::pd_gravity, FeedbackLaw::pd_feedforward}) {
    controller(law, passive, one, one, one, 10.0, 1.0, one)->torque(0, 0.0, VectorXd::Zero(2), VectorXd::Zero(2), tau);
    CHECK(tau[1] == 0.0);
    CHECK(tau[0] != 0.0);
  }
  CHECK_THROWS_WITH_AS(controller(FeedbackLaw::computed_torque, passive, one, one, one, 10.0, 1.0),
                       doctest::Contains("'link1_to_link2' are passive"), InvalidArgument);
  const auto floating = model_from_urdf(test::tree_urdf, true, Vec3(0, 0, -9.81));
  const Samples zeros = rows(Eigen::MatrixXd::Zero(1, 10));
  // a floating base has no motor: PD acts on its joints only (q_ref (-) q), computed torque is refused
  Eigen::MatrixXd q_ref = Eigen::MatrixXd::Zero(1, 11);
  q_ref(0, 6) = 1.0, q_ref(0, 7) = 0.5;  // unit quaternion; the first joint 0.5 rad away
  VectorXd q_now = VectorXd::Zero(11), tau_fb(10);
  q_now[6] = 1.0, q_now[2] = 3.0;  // the base elsewhere: no torque for it
  controller(FeedbackLaw::pd, floating, rows(q_ref), zeros, zeros, 2.0, 1.0)->torque(0, 0.0, q_now, VectorXd::Zero(10), tau_fb);
  CHECK(tau_fb.head(6).isZero(0.0));
  CHECK(tau_fb[6] == 2.0 * 0.5);
  CHECK_THROWS_WITH_AS(controller(FeedbackLaw::computed_torque, floating, rows(q_ref), zeros, zeros, 1.0, 1.0),
                       doctest::Contains("floating base"), InvalidArgument);
  CHECK_THROWS_WITH_AS(JointController(FeedbackLaw::pd, model, one, one, one, VectorXd::Ones(3), VectorXd::Ones(2)),
                       doctest::Contains("kp has 3 entries, expected nv = 2"), InvalidArgument);
  CHECK_THROWS_WITH_AS(controller(FeedbackLaw::pd, model, one, one, one, -1.0, 1.0),
                       doctest::Contains("kp must be finite and >= 0"), InvalidArgument);
  CHECK_THROWS_WITH_AS(controller(FeedbackLaw::pd, model, rows(Eigen::MatrixXd::Zero(1, 3)), one, one, 1.0, 1.0),
                       doctest::Contains("q_ref has 3 columns, expected 2"), InvalidArgument);
  // a reference of 7 rows cannot drive 10 steps; a controller of another model cannot drive this one
  const auto pd7 = controller(FeedbackLaw::pd, model, rows(Eigen::MatrixXd::Zero(7, 2)), one, one, 1.0, 1.0);
  CHECK_THROWS_WITH_AS(pd7->check(*model, 10), doctest::Contains("reference has 7 rows"), InvalidArgument);
  CHECK_NOTHROW(pd7->check(*model, 6));
  const auto tree = model_from_urdf(test::tree_urdf, false, Vec3(0, 0, -9.81));
  CHECK_THROWS_WITH_AS(pd7->check(*tree, 6), doctest::Contains("the simulated model has nq=4"), InvalidArgument);
}

TEST_CASE("on a floating base PD + g(q) and feedforward act on the joints: g's joint rows are the fixed robot's under "
          "the gravity the base feels") {
  // g(q) of a floating base at orientation R, joint rows = g of the robot bolted down with gravity R^T g_world
  const Vec3 g_world(0, 0, -9.81);
  const auto floating = model_from_urdf(test::tree_urdf, true, g_world);
  const double half = 0.35;  // a base turned by 0.7 rad about x
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2 * half, Vec3::UnitX()).toRotationMatrix();
  const auto fixed = model_from_urdf(test::tree_urdf, false, R.transpose() * g_world);
  VectorXd q(11);
  q << 0.4, -0.2, 1.5, std::sin(half), 0, 0, std::cos(half), 0.3, -0.7, 1.1, 0.5;
  const VectorXd v = VectorXd::LinSpaced(10, -1.0, 1.0);
  const Samples q_ref = rows(Eigen::MatrixXd(q.transpose())), zeros = rows(Eigen::MatrixXd::Zero(1, 10));
  VectorXd tau(10), g_fixed(4);
  controller(FeedbackLaw::pd_gravity, floating, q_ref, zeros, zeros, 0.0, 0.0)->torque(0, 0.0, q, v, tau);
  Workspace data(*fixed);
  gravity(*fixed, *data, q.tail(4), g_fixed);
  CHECK(tau.head(6).isZero(0.0));
  CHECK(test::relative_error(tau.tail(4), g_fixed) < 1e-12);
  CHECK(g_fixed.norm() > 0.1);
  // feedforward: tau_ref + Kd (v_ref - v) on the joints, nothing on the base whatever tau_ref holds there
  const Samples tau_ref = rows(Eigen::MatrixXd::Constant(1, 10, 2.0));
  controller(FeedbackLaw::pd_feedforward, floating, q_ref, zeros, zeros, 0.0, 0.5, tau_ref)->torque(0, 0.0, q, v, tau);
  CHECK(tau.head(6).isZero(0.0));
  CHECK(test::relative_error(tau.tail(4), VectorXd::Constant(4, 2.0) - 0.5 * v.tail(4)) < 1e-15);
}
