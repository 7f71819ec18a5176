#pragma once
// A joint-level identification log (schema: docs/logs.md) on top of the generic LogTable.
//
// Columns (header cells name[unit]): time[s]; per leg joint J: theta_J[rad], dtheta_J[rad/s],
// tau_J[N m] (motor side, required as a triple), q_J[rad], dq_J[rad/s] (link side, optional as a
// pair). Other columns are allowed when their unit is a known one. '#' lines before the header
// carry metadata "key: value" (onboard_filter, seed, experiment, truth).
//
// Example:
//   MotorLog log = readMotorLog("data/logs/hanging_multisine.csv");
//   for (const JointSeries& j : log.joints) if (j.has_link) ...
#include "bruce/identification/log_table.hpp"

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace bruce::identification {

/// Units a log may use (any other is an error naming the column).
const std::vector<std::string>& knownUnits();

struct JointSeries {
  std::string name;        ///< URDF joint name
  Eigen::VectorXd theta;   ///< motor angle at the joint [rad] (as logged: on-board filtered)
  Eigen::VectorXd dtheta;  ///< motor rate [rad/s] (filtered)
  Eigen::VectorXd tau;     ///< motor torque from current [N m] (filtered)
  bool has_link = false;   ///< link-side columns present
  Eigen::VectorXd q;       ///< link angle [rad] (external encoder, not filtered)
  Eigen::VectorXd dq;      ///< link rate [rad/s]; q and dq NaN where the link stream has no sample
  long link_samples = 0;   ///< samples with q, dq present (set by readMotorLog)
};

/// Largest timestamp jitter accepted: a step may differ from the mean period by this fraction.
constexpr double kMaxJitter = 0.25;

struct MotorLog {
  std::string source;
  Eigen::VectorXd time;   ///< [s]
  double dt = 0;          ///< mean sample period [s] (every step within kMaxJitter of it)
  double max_jitter = 0;  ///< largest |step - dt| / dt in the log
  /// Weight of the raw sample in the on-board low-pass new = (1 - a) old + a raw on the motor
  /// columns (`# onboard_filter: a`); 1 = unfiltered. Default 0.1 (BRUCE, docs/robot.md).
  double filter_alpha = 0.1;
  std::map<std::string, std::string> meta;  ///< every '# key: value' line
  std::vector<JointSeries> joints;          ///< in column order of their theta_ column
  const JointSeries* find(const std::string& joint) const;
};

/// Read and validate a log: LogTable's checks (numbers, finite, increasing time, no gaps; missing
/// cells only in q_, dq_ columns, and then in both, not all) plus known units, the unit of each joint
/// column, complete column sets per joint, a sample period with at most kMaxJitter jitter and a
/// valid onboard_filter. Every failure is one InputError naming file, column, row.
MotorLog readMotorLog(const std::string& path);

/// Check an already-read table (readMotorLog = readLogCsv + this).
MotorLog motorLogFromTable(const LogTable& table);

}  // namespace bruce::identification
