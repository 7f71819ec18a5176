#pragma once
// Joint-space PD on the motor side that holds a pose:
//   tau_a = kp (theta_ref_a - theta_a) - kd theta_dot_a
// theta_ref defaults to the link angles at reset() (the initial pose). The first controller of
// the project, and the "pd" baseline of `bruce push`. No allocation in compute().
#include "bruce/common/controller.hpp"

namespace bruce::control {

struct JointPdOptions {
  double kp = 60.0;  ///< [N m/rad]
  double kd = 0.6;   ///< [N m s/rad]
};

class JointPd final : public Controller {
 public:
  explicit JointPd(const JointPdOptions& options = {}) : opt_(options) {}
  /// Hold this pose (actuator order) instead of the pose at reset().
  void setReference(const Eigen::VectorXd& theta_ref);
  void reset(const Observation& first) override;
  void compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept override;
  const char* name() const noexcept override { return "pd"; }
  std::vector<double> saveState() const override;
  void restoreState(const std::vector<double>& state) override;
  const Eigen::VectorXd& reference() const { return ref_; }

 private:
  JointPdOptions opt_;
  Eigen::VectorXd ref_;
  bool fixed_ref_ = false;
};

}  // namespace bruce::control
