#pragma once
// One push trial of the trainer, as the trainer runs it, the export records it and evaluate
// replays it (ilc/trainer.hpp, compensation_file.hpp, evaluate.hpp): settle under the joint PD,
// hand over to CF-CIC for `warmup`, snapshot, push `pre_push` later, learn over `window` from the
// push and record `tail` more for the push-recovery metrics. Times in seconds; these initialisers
// are the only defaults (bruce train's options are bound to them).
namespace bruce::ilc {

struct TrialSpec {
  double settle = 8.0;     ///< [s] under the joint PD
  double warmup = 1.0;     ///< [s] of CF-CIC before the snapshot
  double pre_push = 0.05;  ///< [s] snapshot to push
  double window = 1.5;     ///< [s] learning window from the push
  double tail = 1.0;       ///< [s] recorded after the window (metrics only)
  /// CF-CIC's integral held while the compensation plays (control::CicOptions::
  /// hold_integral_while_compensated; docs/ilc.md, "Settling: the integral and the learned window"). Trained
  /// so, the export says so (setup.cic_integral_held_while_compensated) and every replay runs its CF-CIC the
  /// same way; an export without the key was trained with the integral free (false).
  bool hold_integral = true;
};

}  // namespace bruce::ilc
