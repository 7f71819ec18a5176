#pragma once
// The real-time CompensationPlayer: plays a learned f_GD^c series (rows = 1 kHz samples, columns
// f_x, f_y, f_z [N]) into CF-CIC when a push is detected (docs/ilc.md, "Export and player").
//
// Trigger quantity: the horizontal norm of the CoM error rate, |e_E_dot|_xy = |c_dot_xy| (CIC's
// c_E_dot = -c_dot, cic.hpp), from the observation of the tick (triggerQuantity()).
// States, one transition per step():
//   Disarmed  -> Armed      after rearm_quiet consecutive samples with quantity <= threshold
//                           (the initial state: a robot already moving does not fire)
//   Armed     -> Playing    after debounce consecutive samples with quantity > threshold; the
//                           tick that completes the debounce is the trigger tick
//   Playing                 output u(i), i = (ticks since the trigger) - start_offset, zero
//                           while i < 0; after the last sample -> Holdoff
//   Holdoff   -> Disarmed   after holdoff samples of zero output; the sample after them
//                           already counts as quiet (or not) for re-arming
// So with debounce 1, rearm_quiet 1 the earliest re-trigger is holdoff + 2 samples after the
// last played sample.
// start_offset is the window start relative to the trigger in samples: the series was learned
// from the push, the trigger fires `delay` samples later, so start_offset = -delay and playback
// starts at sample `delay` (the first `delay` samples are lost: the player cannot act before it
// knows). fire() triggers by hand (time-indexed playback: fire() at the push tick with
// start_offset 0 replays exactly what the trainer applied).
// step() does not allocate, does not throw and runs in constant time; the series is copied into
// preallocated storage by the constructor (which may allocate and throw).
//
// Example (per control tick, before CicController::compute()):
//   CompensationPlayer player(u, rule, -delay);
//   cic.setCompensation(player.step(CompensationPlayer::triggerQuantity(obs)));
#include "bruce/common/observation.hpp"

#include <Eigen/Core>

namespace bruce::ilc {

struct TriggerRule {
  double threshold = 0.006;  ///< [m/s] on |e_E_dot|_xy (strictly greater fires)
  int debounce = 1;          ///< consecutive samples above the threshold (>= 1)
  int holdoff = 500;         ///< samples of zero output after the window before re-arming (>= 0)
  int rearm_quiet = 1;       ///< consecutive samples at or below the threshold to arm (>= 1)
};

class CompensationPlayer {
 public:
  enum class State { Disarmed, Armed, Playing, Holdoff };

  CompensationPlayer() = default;
  /// series: N x 3 [N]; start_offset [samples] (window start relative to the trigger).
  /// Throws std::invalid_argument on an empty or non-finite series or an impossible rule.
  CompensationPlayer(const Eigen::MatrixXd& series, const TriggerRule& rule, int start_offset);

  /// The trigger quantity from an observation: sqrt(c_dot_x^2 + c_dot_y^2) [m/s].
  static double triggerQuantity(const Observation& o) noexcept { return o.com_vel_W.head<2>().norm(); }

  /// One control tick: update the trigger with this tick's quantity, return f_GD^c for it.
  const Eigen::Vector3d& step(double quantity) noexcept;
  /// Trigger now (from any state); the next step() is the trigger tick.
  void fire() noexcept;
  /// Back to Disarmed, zero output, counters kept.
  void reset() noexcept;

  State state() const noexcept { return state_; }
  const Eigen::Vector3d& output() const noexcept { return out_; }
  int samples() const noexcept { return static_cast<int>(u_.rows()); }
  int startOffset() const noexcept { return offset_; }
  const TriggerRule& rule() const noexcept { return rule_; }
  long triggers() const noexcept { return triggers_; }             ///< windows started so far
  long ticks() const noexcept { return tick_; }                    ///< step() calls so far
  long lastTriggerTick() const noexcept { return last_trigger_; }  ///< -1 before the first

 private:
  Eigen::Matrix<double, Eigen::Dynamic, 3> u_;
  TriggerRule rule_;
  int offset_ = 0;
  State state_ = State::Disarmed;
  bool fire_pending_ = false;
  int count_ = 0;   ///< debounce / quiet / holdoff counter
  long since_ = 0;  ///< ticks since the trigger (Playing)
  long tick_ = 0;
  long triggers_ = 0;
  long last_trigger_ = -1;
  Eigen::Vector3d out_ = Eigen::Vector3d::Zero();
};

}  // namespace bruce::ilc
