#pragma once
// Replaying an exported compensation on a (possibly different) simulated plant: `bruce evaluate`
// and the hardware-like random-push check (docs/ilc.md, "Evaluation").
//
// Per push: three trials from the same settled snapshot with the same push,
//   baseline      no compensation (peak_1 and e_ss of the improvement)
//   time-indexed  u(i) at window sample i = ticks since the push tick (the player knows the push)
//   triggered     a CompensationPlayer fed |c_dot_xy| of every observation; it is not told the
//                 push time and starts playback when its trigger fires (from sample -offset)
// improvement = (peak_1 - peak) / (peak_1 - e_ss_1) (docs/theory.md section 6), CoM x error.
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/ilc/trainer.hpp"

#include <cstdint>
#include <vector>

namespace bruce::ilc {

/// Window sample (relative to the push tick) at which `rule` fires on a trial's recorded trigger
/// quantity, running the CompensationPlayer state machine from the trial's first tick; -1 if never.
long triggerSample(const TrialRecord& tr, const TriggerRule& rule);

struct PushEvaluation {
  double push_delay = 0;  ///< [s] snapshot to push start
  IterationRow baseline, time_indexed, triggered;
  double improvement_time = 0, improvement_triggered = 0;
  double quiet_max = 0;     ///< max |c_dot_xy| before the push tick in the baseline trial [m/s]
  bool fired = false;       ///< the player's trigger fired during the trial
  long trigger_sample = 0;  ///< window sample of its first trigger (negative: before the push tick)
  long triggers = 0;        ///< windows the player started during the trial
  /// With an adapting export: the last window's estimate (player.hpp, Adaptation).
  bool adaptation_known = false, adaptation_valid = false;
  double adaptation_scale = 0, adaptation_angle = 0;  ///< [-, rad]
  TrialRecord baseline_trial, time_trial, triggered_trial;
};

/// Estimator noise on the triggered player's input: N(0, sigma) added to c_dot_x and c_dot_y of
/// every observation before the norm (Box-Muller on mt19937_64 draws, seeded). sigma 0: exact.
struct TriggerNoise {
  double sigma = 0;  ///< [m/s] per axis
  std::uint64_t seed = 0;
};

/// The three trials for one push at snapshot + push_delay.
PushEvaluation evaluatePush(Trainer& trainer, const CompensationExport& c, double push_delay,
                            const TriggerNoise& noise = {});

/// One push of evaluatePushes().
struct PushRequest {
  double push_delay = 0;  ///< [s] after the snapshot
  TriggerNoise noise;
};

/// evaluatePush() for every push, their 3 x n trials run together on the trainer's rigs
/// (Trainer::trialsWith, TrainerOptions::threads): the evaluations in the order of `pushes`, each
/// bit-identical to evaluatePush() of that push alone, whatever the thread count.
std::vector<PushEvaluation> evaluatePushes(Trainer& trainer, const CompensationExport& c,
                                           const std::vector<PushRequest>& pushes);

/// Trainer options that repeat the export's training setup (iterations 0, no estimate).
TrainerOptions replayOptions(const CompensationExport& c);

/// n push delays in [lo, hi) [s] from a seeded mt19937_64 (53-bit mantissa of each draw, so the
/// sequence is the same with every standard library).
std::vector<double> randomPushDelays(int n, std::uint64_t seed, double lo, double hi);

}  // namespace bruce::ilc
