#include "pyoptc/control.hpp"

#include "pyoptc/errors.hpp"
#include "pyoptc/integrate.hpp"
#include "pyoptc/rnea.hpp"

namespace pyoptc {

void Samples::check(const std::string& name, long n, long steps) const {
  if (rows.cols() != n)
    throw InvalidArgument(name + " has " + std::to_string(rows.cols()) + " columns, expected " + std::to_string(n));
  const long r = rows.rows();
  if (r < 1 || (steps >= 0 && r != 1 && r != steps && r != steps + 1))
    throw InvalidArgument(name + " has " + std::to_string(r) + " rows; expected 1 (constant), " +
                          std::to_string(steps) + " (one per step) or " + std::to_string(steps + 1) +
                          " (one per knot)");
}

static void check_gains(const Eigen::VectorXd& gains, const char* name, long nv) {
  if (gains.size() != nv)
    throw InvalidArgument(std::string(name) + " has " + std::to_string(gains.size()) + " entries, expected nv = " +
                          std::to_string(nv));
  if (!gains.allFinite() || (gains.array() < 0).any())  // (empty for a model without joints)
    throw InvalidArgument(std::string(name) + " must be finite and >= 0");
}

JointController::JointController(FeedbackLaw law, std::shared_ptr<const Model> model, Samples q_ref,
                                 Samples v_ref, Samples a_ref, Eigen::VectorXd kp, Eigen::VectorXd kd,
                                 Samples tau_ref)
    : law_(law), model_(std::move(model)), q_ref_(std::move(q_ref)), v_ref_(std::move(v_ref)),
      a_ref_(std::move(a_ref)), tau_ref_(std::move(tau_ref)), kp_(std::move(kp)), kd_(std::move(kd)) {
  if (!model_) throw InvalidArgument("a joint controller needs a model");
  if (model_->floating_base && law_ == FeedbackLaw::computed_torque)
    throw InvalidArgument("computed torque needs a motor on every coordinate; a floating base has none: track "
                          "with PD feedback on the joints instead (law pd, pd_gravity or pd_feedforward)");
  if (tau_ref_.rows.size() == 0) tau_ref_.rows = Eigen::MatrixXd::Zero(1, model_->nv);
  q_ref_.check("q_ref", model_->nq, -1);
  v_ref_.check("v_ref", model_->nv, -1);
  a_ref_.check("a_ref", model_->nv, -1);
  tau_ref_.check("tau_ref", model_->nv, -1);
  check_gains(kp_, "kp", model_->nv);
  check_gains(kd_, "kd", model_->nv);
  if (law_ == FeedbackLaw::computed_torque && model_->underactuated()) {
    std::string passive;
    for (int k = 0; k < model_->nv; ++k)
      if (!model_->actuated[k]) passive += (passive.empty() ? "'" : ", '") + model_->dof_joint_name(k) + "'";
    throw InvalidArgument("computed torque needs a motor on every joint; " + passive +
                          " are passive: track a plan's torques with PD feedback on the actuated joints "
                          "instead (law pd_feedforward, Solution.track(controller=\"pd-feedforward\"))");
  }
}

void JointController::check(const Model& model, int steps) const {
  if (model_->nq != model.nq || model_->nv != model.nv)
    throw InvalidArgument("the controller's model has nq=" + std::to_string(model_->nq) + ", nv=" +
                          std::to_string(model_->nv) + "; the simulated model has nq=" + std::to_string(model.nq) +
                          ", nv=" + std::to_string(model.nv));
  for (const Samples* s : {&q_ref_, &v_ref_, &a_ref_, &tau_ref_})
    if (s->rows.rows() != 1 && s->rows.rows() != steps + 1 && s->rows.rows() != steps)
      throw InvalidArgument("the controller's reference has " + std::to_string(s->rows.rows()) +
                            " rows; this simulation has " + std::to_string(steps + 1) + " knots");
}

void JointController::torque(int k, double, const ConstVec& q, const ConstVec& v, OutVec tau) const {
  assert(q.size() == model_->nq && v.size() == model_->nv && tau.size() == model_->nv);
  // the position error in the tangent space: q_ref - q for 1-dof joints, log(Q^-1 Q_ref) for a ball joint
  // (a floating base's part is not actuated: its torque is 0 below)
  Eigen::VectorXd error(model_->nv);
  difference_configuration(*model_, q, q_ref_.row(k), error);
  const Eigen::VectorXd feedback = kp_.cwiseProduct(error) + kd_.cwiseProduct(v_ref_.row(k) - v);
  switch (law_) {
    case FeedbackLaw::pd:
      tau = feedback;
      break;
    case FeedbackLaw::pd_gravity: {
      Workspace data(*model_);  // the controller's own model
      gravity(*model_, *data, q, tau);
      tau += feedback;
      break;
    }
    case FeedbackLaw::computed_torque: {  // M (a_ref + feedback) + h = rnea(q, v, a_ref + feedback)
      Workspace data(*model_);
      rnea(*model_, *data, q, v, a_ref_.row(k) + feedback, tau);
      break;
    }
    case FeedbackLaw::pd_feedforward:
      tau = tau_ref_.row(k) + feedback;
      break;
  }
  tau = model_->actuated.select(tau, 0.0);  // no motor, no torque
}

}  // namespace pyoptc
