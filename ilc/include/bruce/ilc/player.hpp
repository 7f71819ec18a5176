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

/// Direction and size of the push (docs/ilc.md, "Pushes from other directions"; export
/// format_version 2, field "adaptation"): the series was learned for one push; a push of another
/// size or from another direction is estimated from the CoM-rate vector the player is fed
/// (step(Eigen::Vector2d)) and the series is rotated and scaled into it, or not played at all.
///   d   = v(T + estimate_samples) - v(T - baseline_samples), T the trigger tick, v the CoM rate
///         (the change the push made; the reference r is the same quantity of the training push)
///   s   = |d| / |r|, theta = the angle from r to d
///   mode Rotate:  G = s R(theta) if s_min <= s <= s_max and |theta| <= max_angle, else 0
///   mode Project: a = d.r / |r|^2 (the impulse along the training push, signed);
///                 G = a I if s_min <= a <= s_max, else 0
///   played: f_xy = G u_xy(i), f_z = (G != 0 ? s or a : 0) u_z(i), from the sample at
///   T + estimate_samples on (before it the player does not know the push: zero output).
struct Adaptation {
  enum class Mode { Rotate, Project };
  bool enabled = false;
  Mode mode = Mode::Rotate;
  int baseline_samples = 5;     ///< [1, kMaxBaseline]: the pre-push rate, ticks before the trigger tick
  int estimate_samples = 6;     ///< >= 0: the rate after the push, ticks after the trigger tick
  double ref_x = 0, ref_y = 0;  ///< r [m/s]: the training push's d (non-zero)
  double scale_min = 0.4, scale_max = 1.6;
  double max_angle = 3.141592653589793;  ///< [rad] (mode Rotate)
  /// Provenance only (the player does not read it): `bruce adapt` removed the series' part across
  /// the reference (what the learning fitted across the training push).
  bool along_only = false;
  static constexpr int kMaxBaseline = 60;
};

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
  /// The same with the push adaptation (throws std::invalid_argument on an impossible one).
  CompensationPlayer(const Eigen::MatrixXd& series, const TriggerRule& rule, int start_offset,
                     const Adaptation& adaptation);

  /// The trigger quantity from an observation: sqrt(c_dot_x^2 + c_dot_y^2) [m/s].
  static double triggerQuantity(const Observation& o) noexcept { return o.com_vel_W.head<2>().norm(); }

  /// One control tick: update the trigger with this tick's quantity, return f_GD^c for it.
  const Eigen::Vector3d& step(double quantity) noexcept;
  /// One control tick fed the CoM-rate vector (c_dot_x, c_dot_y) [m/s]: the trigger sees its norm;
  /// with an enabled Adaptation the output is the adapted one. Without, equal to step(v.norm()).
  const Eigen::Vector3d& step(const Eigen::Vector2d& com_rate_xy) noexcept;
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
  const Adaptation& adaptation() const noexcept { return adapt_; }
  /// The current window's adaptation: known (estimate taken), valid (played), scale, angle [rad].
  bool adaptationKnown() const noexcept { return gain_known_; }
  bool adaptationValid() const noexcept { return gain_valid_; }
  double adaptationScale() const noexcept { return gain_scale_; }
  double adaptationAngle() const noexcept { return gain_angle_; }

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
  // Adaptation: the last kHistory CoM-rate vectors (ring, by tick), the window's gain.
  static constexpr int kHistory = 64;
  Adaptation adapt_;
  double hist_x_[kHistory] = {};
  double hist_y_[kHistory] = {};
  double base_x_ = 0, base_y_ = 0;
  bool gain_known_ = false, gain_valid_ = false;
  double gain_scale_ = 0, gain_angle_ = 0, g_c_ = 0, g_s_ = 0;  ///< G = [g_c -g_s; g_s g_c]
};

}  // namespace bruce::ilc
