#include "bruce/scenario/compensated_cic.hpp"

#include <utility>

namespace bruce::scenario {

CompensatedCic::CompensatedCic(const control::CicOptions& options, ilc::CompensationPlayer player,
                               double arm_delay)
    : cic_(options), player_(std::move(player)), arm_delay_(arm_delay) {}

CompensatedCic::CompensatedCic(const control::CicOptions& options, const Eigen::MatrixXd& u,
                               const ilc::TriggerRule& rule, int start_offset, double arm_delay)
    : CompensatedCic(options, ilc::CompensationPlayer(u, rule, start_offset), arm_delay) {}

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
  const Eigen::Vector2d rate = obs.com_vel_W.head<2>();
  cic_.setCompensation(arming ? player_.step(moving) : player_.step(rate));
  cic_.compute(obs, tau);
}

}  // namespace bruce::scenario
