#pragma once
// The small ILC inputs several tests start from: a short trial (what the trainer and replay tests
// run to keep their seconds down) and an export carrying only what the writer and the player need.
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/ilc/trial_spec.hpp"

#include <Eigen/Core>
#include <utility>

namespace bruce::test {

/// 3 s settle, 0.5 s warm-up, the default 0.05 s to the push, a 0.3 s window and a 0.2 s tail.
inline ilc::TrialSpec shortTrial() { return ilc::TrialSpec{3.0, 0.5, 0.05, 0.3, 0.2}; }

/// An export of the samples `u` (rows at 1 ms, columns f_x, f_y, f_z): the window starts 2 samples
/// before the trigger (trigger_delay 2), zero P and D, the trial's window as long as `u`, a fixed
/// model hash and version "test"; every other field its default.
inline ilc::CompensationExport minimalExport(Eigen::MatrixXd u) {
  ilc::CompensationExport c;
  c.u = std::move(u);
  c.dt = 1e-3;
  c.window_start_relative_to_trigger = -2e-3;
  c.trigger_delay = 2;
  c.P = Eigen::MatrixXd::Zero(3, 2);
  c.D = Eigen::MatrixXd::Zero(3, 2);
  c.trial.window = static_cast<double>(c.u.rows()) * c.dt;
  c.model_hash = "fnv1a64:0123456789abcdef";
  c.version = "test";
  return c;
}

}  // namespace bruce::test
