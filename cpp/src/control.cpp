#include "pyoptc/control.hpp"

#include "pyoptc/errors.hpp"
#include "pyoptc/rnea.hpp"

namespace pyoptc {

void JointController::check() const {
  if (law != FeedbackLaw::computed_torque || !model->underactuated()) return;
  std::string passive;
  for (int i = 0; i < model->n_bodies(); ++i)
    for (int k = model->idx_v[i]; k < model->idx_v[i] + model->nv_joint[i]; ++k)
      if (!model->actuated[k] && model->joint_type[i] != JointType::free_flyer)
        passive += (passive.empty() ? "'" : ", '") + model->joint_name[i] + "'";
  throw InvalidArgument("computed torque needs a motor on every joint; " + passive +
                        " are passive: track a plan's torques with PD feedback on the actuated joints "
                        "instead (law pd_feedforward, Solution.track(controller=\"pd-feedforward\"))");
}

void JointController::torque(int k, double, const ConstVec& q, const ConstVec& v, Data& data, OutVec tau) const {
  data.resize(*model);  // the controller's own model; a no-op once sized
  const Eigen::VectorXd feedback = kp.cwiseProduct(q_ref.row(k) - q) + kd.cwiseProduct(v_ref.row(k) - v);
  switch (law) {
    case FeedbackLaw::pd:
      tau = feedback;
      break;
    case FeedbackLaw::pd_gravity:
      gravity(*model, data, q, tau);
      tau += feedback;
      break;
    case FeedbackLaw::computed_torque:  // M (a_ref + feedback) + h = rnea(q, v, a_ref + feedback)
      rnea(*model, data, q, v, a_ref.row(k) + feedback, tau);
      break;
    case FeedbackLaw::pd_feedforward:
      tau = tau_ref.row(k) + feedback;
      break;
  }
  tau = model->actuated.select(tau, 0.0);  // no motor, no torque
}

}  // namespace pyoptc
