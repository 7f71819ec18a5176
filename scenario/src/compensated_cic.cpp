#include "bruce/scenario/compensated_cic.hpp"

namespace bruce::scenario {

CompensatedCic::CompensatedCic(const control::CicOptions& options, const Eigen::MatrixXd& u,
                               const ilc::TriggerRule& rule, int start_offset, double arm_delay)
    : cic_(options), player_(u, rule, start_offset), arm_delay_(arm_delay) {}

void CompensatedCic::reset(const Observation& first) {
  cic_.reset(first);
  player_.reset();
  t_reset_ = first.t;
}

void CompensatedCic::compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept {
  // While arming the player is told the robot moves (it stays disarmed); after it, it arms by
  // its own rule, on rearm_quiet quiet samples (a robot still moving does not fire).
  const bool arming = obs.t < t_reset_ + arm_delay_;
  const double moving = player_.rule().threshold + 1.0;
  cic_.setCompensation(player_.step(arming ? moving : ilc::CompensationPlayer::triggerQuantity(obs)));
  cic_.compute(obs, tau);
}

}  // namespace bruce::scenario
