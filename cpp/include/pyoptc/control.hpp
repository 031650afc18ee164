#pragma once
// What drives the joints in a simulation: an open-loop torque table or a joint-space
// feedback law (Craig ch. 10: PD, PD + gravity, computed torque; Lynch & Park, Modern Robotics,
// ch. 11), all evaluated in C++.
#include <memory>
#include <string>

#include "pyoptc/data.hpp"
#include "pyoptc/joint.hpp"

namespace pyoptc {

// tau(k, s, q, v) during step k at fraction s in [0, 1] of the step, stage state (q, v).
struct TorqueSource {
  virtual ~TorqueSource() = default;
  // true: queried at every integrator stage; false: once per step at s = 0 (a digital
  // controller holding its output over the step, zero-order hold).
  virtual bool varies_within_step() const { return false; }
  // false: must not be called from several threads at once (simulate_batch then runs serially).
  virtual bool thread_safe() const { return true; }
  // Throws InvalidArgument unless this source can drive `model` for `steps` steps.
  virtual void check(const Model& model, int steps) const = 0;
  virtual void torque(int k, double s, const ConstVec& q, const ConstVec& v, OutVec tau) const = 0;
};

// Rows of a table: either one row (constant) or one row per knot k = 0..steps (a table of
// `steps` rows holds its last row over the final knot).
struct Samples {
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows;  // (1, steps or steps + 1, n)
  Eigen::Ref<const Eigen::VectorXd> row(int k) const {
    return rows.row(rows.rows() == 1 ? 0 : std::min<Eigen::Index>(k, rows.rows() - 1)).transpose();
  }
  // Throws InvalidArgument naming `name` unless there are n columns and 1, steps or steps + 1
  // rows (steps < 0: any number of rows).
  void check(const std::string& name, long n, long steps) const;
};

// Open loop: tau_k held over step k (zero-order hold) or linearly interpolated to tau_{k+1}.
struct OpenLoop : TorqueSource {
  Samples tau;
  bool linear = false;
  bool varies_within_step() const override { return linear && tau.rows.rows() > 1; }
  void check(const Model& model, int steps) const override { tau.check("torque", model.nv, steps); }
  void torque(int k, double s, const ConstVec&, const ConstVec&, OutVec out) const override {
    if (linear)
      out = (1.0 - s) * tau.row(k) + s * tau.row(k + 1);
    else
      out = tau.row(k);
  }
};

enum class FeedbackLaw {
  pd,               // tau = Kp e + Kd de
  pd_gravity,       // tau = Kp e + Kd de + g(q)
  computed_torque,  // tau = M(q) (a_ref + Kp e + Kd de) + h(q, v)
  pd_feedforward,   // tau = tau_ref + Kp e + Kd de   (a planned torque plus PD)
};

// Joint-space feedback around a reference trajectory, e = q_ref (-) q (difference_configuration: q_ref - q
// on a 1-dof joint, the rotation vector of Q^-1 Q_ref on a ball joint), de = v_ref - v. Passive joints
// (model.actuated false) get no torque from any law, and neither does a floating base (its 6 coordinates
// have no motor).
// `model` is the controller's own model: a different one reproduces model mismatch.
class JointController : public TorqueSource {
 public:
  // Throws InvalidArgument on references or gains of the wrong size, negative or non-finite gains,
  // and for computed torque on an underactuated model, a floating base included (it would need torque
  // on the passive coordinates: use pd_feedforward with the planned torques).
  JointController(FeedbackLaw law, std::shared_ptr<const Model> model, Samples q_ref, Samples v_ref,
                  Samples a_ref, Eigen::VectorXd kp, Eigen::VectorXd kd, Samples tau_ref = {});
  // The simulated model has the controller's sizes; references have 1, steps or steps + 1 rows.
  void check(const Model& model, int steps) const override;
  void torque(int k, double s, const ConstVec& q, const ConstVec& v, OutVec tau) const override;
  const Model& model() const { return *model_; }

 private:
  FeedbackLaw law_;
  std::shared_ptr<const Model> model_;
  Samples q_ref_, v_ref_, a_ref_, tau_ref_;
  Eigen::VectorXd kp_, kd_;
};

}  // namespace pyoptc
