#pragma once
// Pushes as they come (docs/ilc.md, "Pushes from other directions"): an export learned for one
// push (the config's, 0.2 N s along +x) replayed on pushes of other sizes and directions, scored
// along the push and across it, against no compensation; and the measurement of the reference
// that lets the player rotate and scale the series into the push it sees (player.hpp, Adaptation).
//
// Scores of a trial for a push direction d (unit, ground plane) and its normal n (d rotated +90 deg),
// from the truth's observations (TrialRecord::obs: the trainer's keep_states), relative to the CoM
// and the ZMP at the push tick:
//   CoM along  (c - c_push).d   peak |.| after the push, its steady state (mean of the last 1 s)
//              and settling time (control/metrics.hpp's pushRecovery, the same as `evaluate`'s x)
//   CoM across (c - c_push).n   peak |.|
//   ZMP along / across          peak |.| of the measured ZMP (the last valid one when the feet
//                               carry almost nothing)
// improvement along = (peak_1 - peak) / (peak_1 - e_ss_1), peak_1 and e_ss_1 of no compensation.
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/ilc/trainer.hpp"

#include <functional>
#include <string>
#include <vector>

namespace bruce::ilc {

struct DirectionalScore {
  double com_along_peak = 0, com_along_ess = 0, com_along_settling = 0;  ///< [m, m, s]
  double com_across_peak = 0;                                            ///< [m]
  double zmp_along_peak = 0, zmp_across_peak = 0;                        ///< [m]
  bool fell = false;
};

/// Scores of a trial (needs TrialRecord::obs) for a push along direction_rad (from +x towards +y).
DirectionalScore directionalScore(const TrialRecord& tr, double direction_rad);

struct GridCase {
  double impulse = 0;        ///< [N s]
  double direction_deg = 0;  ///< from +x towards +y
  DirectionalScore none, played;
  double improvement_along = 0;     ///< of the CoM
  double com_across_ratio = 0;      ///< played / none, CoM across peak
  double zmp_along_ratio = 0;       ///< played / none, ZMP along peak
  double zmp_across_ratio = 0;      ///< played / none, ZMP across peak
  bool fired = false;               ///< the player triggered
  long trigger_sample = -1;         ///< window sample of the first trigger
  bool adaptation_valid = false;    ///< the adapting player played (export v2)
  double adaptation_scale = 0;      ///< its s (or a)
  double adaptation_angle_deg = 0;  ///< its theta
  double u_peak_played = 0;         ///< max |f_xy| played [N]
};

/// The trigger-activated player of `c` on every (impulse, direction) push at the export's pre-push
/// time: one trial without compensation and one with the player (fed the CoM-rate vector of the
/// observation the controller sees, so an adapting export adapts; a version-1 export plays as in
/// `evaluate`). The trainer must keep states (TrainerOptions::keep_states). The push keeps the
/// config's duration: amplitude = impulse / duration. The trainer's push is restored afterwards.
std::vector<GridCase> evaluatePushGrid(Trainer& trainer, const CompensationExport& c,
                                       const std::vector<double>& impulses,
                                       const std::vector<double>& directions_deg,
                                       const std::function<void(std::size_t, std::size_t)>& progress = {});

/// The reference of an Adaptation from the training push's uncompensated trial (trial 0): the
/// trigger rule of `c` run on its recorded trigger quantity finds the trigger tick T, then
/// r = v(T + estimate_samples) - v(T - baseline_samples) of its recorded CoM-rate vectors
/// (TrialRecord::com_rate_xy), exactly what the player computes for that push. Returns `params`
/// with ref_x, ref_y set and enabled; throws std::runtime_error when the rule never fires or the
/// record is too short.
/// The series with each row's (f_x, f_y) replaced by its projection on the direction (ref_x, ref_y)
/// (non-zero); f_z unchanged.
Eigen::MatrixXd alongReference(const Eigen::MatrixXd& u, double ref_x, double ref_y);

Adaptation measureAdaptation(const TrialRecord& trial0, const CompensationExport& c, Adaptation params);

}  // namespace bruce::ilc
