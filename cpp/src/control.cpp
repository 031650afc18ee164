#include "pyoptc/control.hpp"

#include "pyoptc/rnea.hpp"

namespace pyoptc {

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
  }
}

}  // namespace pyoptc
