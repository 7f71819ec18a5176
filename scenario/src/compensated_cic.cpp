#include "bruce/scenario/compensated_cic.hpp"

namespace bruce::scenario {

CompensatedCic::CompensatedCic(const control::CicOptions& options, const Eigen::MatrixXd& u,
                               const ilc::TriggerRule& rule, int start_offset)
    : cic_(options), player_(u, rule, start_offset) {}

void CompensatedCic::reset(const Observation& first) {
  cic_.reset(first);
  player_.reset();
}

void CompensatedCic::compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept {
  cic_.setCompensation(player_.step(ilc::CompensationPlayer::triggerQuantity(obs)));
  cic_.compute(obs, tau);
}

}  // namespace bruce::scenario
