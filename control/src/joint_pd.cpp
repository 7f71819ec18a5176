#include "bruce/control/joint_pd.hpp"

namespace bruce::control {

void JointPd::setReference(const Eigen::VectorXd& theta_ref) {
  ref_ = theta_ref;
  fixed_ref_ = true;
}

void JointPd::reset(const Observation& first) {
  if (!fixed_ref_ || ref_.size() != first.motor_pos.size()) {
    ref_.resize(first.actuator_joint.size());
    for (Eigen::Index a = 0; a < ref_.size(); ++a) ref_[a] = first.joint_pos[first.actuator_joint[a]];
  }
}

std::vector<double> JointPd::saveState() const {
  return std::vector<double>(ref_.data(), ref_.data() + ref_.size());
}

void JointPd::restoreState(const std::vector<double>& state) {
  if (static_cast<Eigen::Index>(state.size()) == ref_.size())
    ref_ = Eigen::Map<const Eigen::VectorXd>(state.data(), ref_.size());
}

void JointPd::compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept {
  tau.noalias() = opt_.kp * (ref_ - obs.motor_pos) - opt_.kd * obs.motor_vel;
}

}  // namespace bruce::control
