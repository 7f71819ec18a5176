#pragma once
// The replay state of a run: one row per control tick (1 kHz, no decimation) with everything
// `bruce view` needs to redraw the robot and its balance quantities, written as a file of its own
// next to a command's other outputs (states.csv, trial_<name>_states.csv, ...; docs/view.md):
//
//   # bruce-states 1
//   # urdf: <absolute path>          the robot description the run used
//   # plant: <absolute path>         its plant file (contact points)
//   # push: <link> <x> <y> <z>       the pushed body and the point in its frame [m]
//   t[s],base_x[m],base_y[m],base_z[m],base_qw,base_qx,base_qy,base_qz,q_<joint>[rad]...,
//   com_x[m],com_y[m],com_z[m],zmp_x[m],zmp_y[m],fz_r_toe[N],fz_r_heel[N],fz_l_toe[N],fz_l_heel[N],
//   push_fx[N],push_fy[N],push_fz[N]
//
// The base pose and the link-side joint angles (URDF order) are the full configuration: with the
// URDF they give every link's pose. zmp is empty when the feet carry no load. Numbers are "%.9g"
// (a nanometre on a metre), so the file is about 350 bytes per tick.
#include "bruce/common/observation.hpp"
#include "bruce/model/plant.hpp"

#include <string>
#include <vector>

namespace bruce::app {

class StateLog {
 public:
  /// The header from the plant (joint names, URDF, push); `plant_file` is the plant.yaml used.
  StateLog(const model::Plant& plant, const std::string& plant_file);
  /// One row: the observation of a tick and the push force acting at that time.
  void add(const Observation& o, const Eigen::Vector3d& push_force_W);
  /// Rows since construction (or since clear()).
  long rows() const { return rows_; }
  /// Drops the rows, keeps the header.
  void clear();
  const std::string& text() const { return text_; }
  /// Writes the file atomically.
  void write(const std::string& path) const;

 private:
  std::string header_, text_;
  long rows_ = 0;
};

/// Writes `path` (atomically) from a run's kept observations and push forces (the trials of train
/// and evaluate: ilc::TrialRecord::obs; verify's audited run: scenario::AuditedPscRun::obs).
void writeStates(const std::string& path, const model::Plant& plant, const std::string& plant_file,
                 const std::vector<Observation>& obs, const std::vector<Eigen::Vector3d>& push_force);

}  // namespace bruce::app
