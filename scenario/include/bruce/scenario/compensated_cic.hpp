#pragma once
// CF-IL-CIC as the robot runs it: CF-CIC with a learned compensation's trigger-activated player in
// front of it (ilc/player.hpp). Per tick the player reads the trigger quantity |c_dot_xy| of the
// observation the controller gets (under robot sensing: the estimate, what the robot's player
// sees), and its output goes into CF-CIC's compensation before CF-CIC computes. The player re-arms
// after each window (holdoff, then rearm_quiet quiet samples), so repeated impacts each get the
// learned window if they come after the player re-armed (`bruce push --compensation`).
// `arm_delay` [s]: for this long after reset() the player is told the robot moves (it stays
// disarmed), then it arms by its own rule on quiet samples, so the hand-over transient does not
// start a window: a controller that takes over
// from the settled PD snapshot restarts the state estimator, whose start-up transient in the CoM
// rate fires the trigger within milliseconds (docs/sensing.md); the ILC trainer's 1 s of CF-CIC
// before its snapshot does the same for the training trials.
// The player is fed the CoM-rate vector, so an export with a push adaptation plays it adapted
// (ilc/player.hpp); without one, the output is the same as from the rate's norm.
// compute() neither allocates nor throws (the player's step() and CF-CIC's compute() do not).
#include "bruce/common/controller.hpp"
#include "bruce/control/cic.hpp"
#include "bruce/ilc/player.hpp"

#include <Eigen/Core>

namespace bruce::scenario {

class CompensatedCic final : public Controller {
 public:
  /// The player of an export (ilc::CompensationExport::player(): its series, trigger rule, start
  /// offset and, when the export has one, its push adaptation).
  CompensatedCic(const control::CicOptions& options, ilc::CompensationPlayer player, double arm_delay = 0.0);
  /// u: N x 3 [N] from the window start; rule and start_offset as CompensationPlayer's (no adaptation).
  CompensatedCic(const control::CicOptions& options, const Eigen::MatrixXd& u, const ilc::TriggerRule& rule,
                 int start_offset, double arm_delay = 0.0);
  void reset(const Observation& first) override;
  void compute(const Observation& obs, Eigen::Ref<Eigen::VectorXd> tau) noexcept override;
  const char* name() const noexcept override { return "cic+ilc"; }
  const control::CicController& cic() const noexcept { return cic_; }
  const ilc::CompensationPlayer& player() const noexcept { return player_; }

 private:
  control::CicController cic_;
  ilc::CompensationPlayer player_;
  double arm_delay_ = 0, t_reset_ = 0;
};

}  // namespace bruce::scenario
