#pragma once
// What drives the joints in a simulation: an open-loop torque table or a joint-space
// feedback law (Lynch & Park, Modern Robotics, ch. 11), all evaluated in C++.
#include <memory>

#include "pyoptc/data.hpp"
#include "pyoptc/joint.hpp"

namespace pyoptc {

// tau(k, s, q, v) during step k at fraction s in [0, 1] of the step, stage state (q, v).
struct TorqueSource {
  virtual ~TorqueSource() = default;
  // true: queried at every integrator stage; false: once per step at s = 0 (a digital
  // controller holding its output over the step, zero-order hold).
  virtual bool varies_within_step() const { return false; }
  virtual void torque(int k, double s, const ConstVec& q, const ConstVec& v, Data& data, OutVec tau) const = 0;
};

// Rows of a table: either one row (constant) or one row per knot k = 0..steps.
struct Samples {
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows;  // (1 or steps + 1, n)
  Eigen::Ref<const Eigen::VectorXd> row(int k) const {
    return rows.row(rows.rows() == 1 ? 0 : std::min<Eigen::Index>(k, rows.rows() - 1)).transpose();
  }
};

// Open loop: tau_k held over step k (zero-order hold) or linearly interpolated to tau_{k+1}.
struct OpenLoop : TorqueSource {
  Samples tau;
  bool linear = false;
  bool varies_within_step() const override { return linear && tau.rows.rows() > 1; }
  void torque(int k, double s, const ConstVec&, const ConstVec&, Data&, OutVec out) const override {
    out = linear ? ((1.0 - s) * tau.row(k) + s * tau.row(k + 1)).eval() : Eigen::VectorXd(tau.row(k));
  }
};

enum class FeedbackLaw {
  pd,               // tau = Kp e + Kd de
  pd_gravity,       // tau = Kp e + Kd de + g(q)
  computed_torque,  // tau = M(q) (a_ref + Kp e + Kd de) + h(q, v)   (Lynch & Park, Modern Robotics, sec. 11.4)
  pd_feedforward,   // tau = tau_ref + Kp e + Kd de                  (a planned torque plus PD)
};

// Joint-space feedback around a reference trajectory, e = q_ref - q, de = v_ref - v. Passive joints
// (model.actuated false) get no torque from any law.
// `model` is the controller's own model: a different one reproduces model mismatch.
struct JointController : TorqueSource {
  FeedbackLaw law = FeedbackLaw::pd;
  std::shared_ptr<const Model> model;
  Samples q_ref, v_ref, a_ref, tau_ref;
  Eigen::VectorXd kp, kd;
  // Throws InvalidArgument when the law cannot be applied to the model: computed torque on an
  // underactuated model (it would need torque on the passive joints).
  void check() const;
  void torque(int k, double s, const ConstVec& q, const ConstVec& v, Data& data, OutVec tau) const override;
};

}  // namespace pyoptc
