#pragma once
// scenario/psc_run.hpp: the audited PSC run (`bruce verify`, its sweep, the audit tests). From a
// settled snapshot the PSC controller (on its own actuator model) takes over, the push acts, and
// every control step is audited (audit.hpp) from the simulator's true state until t_end or the
// fall rule (run.hpp) fires. Units: s, J; each field says its own.
#include "bruce/control/psc.hpp"
#include "bruce/ilc/player.hpp"
#include "bruce/model/plant.hpp"
#include "bruce/model/simulation.hpp"
#include "bruce/scenario/audit.hpp"
#include "bruce/scenario/config.hpp"

#include <optional>
#include <string>
#include <vector>

namespace bruce::scenario {

/// CF-IL-CIC: a learned compensation f_GD^c played into the PSC's CF-CIC, tick by tick, before the
/// law's compute() (ilc/player.hpp; the player sees what the controller sees).
struct CompensationPlayback {
  Eigen::MatrixXd u;       ///< N x 3 [N] from the window start; empty: none (plain CF-CIC)
  bool triggered = false;  ///< false: time-indexed, sample 0 at the push tick (what the trainer applied)
  ilc::TriggerRule rule;   ///< triggered: the export's trigger rule
  int start_offset = 0;    ///< triggered: the export's window start relative to the trigger [samples]
};

struct AuditedPscSpec {
  control::PscActuators actuators;      ///< the controller's own model (pscActuators(), maybe scaled)
  control::PscOptions options;          ///< the law's gains (cfg.controller.psc.options)
  model::IntegratorOptions integrator;  ///< of the simulator
  double control_dt = 1e-3;             ///< [s]; the snapshot's tick is recounted in it
  model::PushParams push;               ///< set on the plant; start is absolute [s]
  double t_end = 0;                     ///< [s] absolute
  AuditOptions audit;                   ///< tolerances and the energy scale
  double inject = 0;                    ///< [J] added to r_k at inject_at (negative control only)
  double inject_at = -1;                ///< [s] absolute; < 0: never
  bool keep_rows = false;               ///< keep every AuditRow (the CSV of `bruce verify`)
  /// A measurement (docs/psc.md section 10): > 1 steps the simulator at control_dt / n with the
  /// controller's torques held over the control period and samples the truth's contact power at
  /// every sub-step (LyapunovAudit::sampleContacts). The law and the audit still act at control_dt;
  /// the integrator's stop times differ, so the run is not bit-identical to n = 1.
  int audit_substeps = 1;
  /// What the PSC sees (robot: the sensed loop of robot_sensing.hpp around it; the audit stays on
  /// the simulator's truth and the law's own step) and the URDF of its dynamics model.
  SensingConfig sensing;
  std::string urdf = bundledUrdf();
  CompensationPlayback compensation;  ///< the learned compensation (none by default)
};

struct AuditedPscRun {
  AuditSummary summary;
  std::vector<AuditRow> rows;  ///< if keep_rows
  control::PscCounters counters;
  bool fell = false;                            ///< the fall rule stopped the run
  bool integration_failed = false;              ///< model::SimulationError stopped it
  std::string failure;                          ///< why it stopped early ("" if it did not)
  double failure_time = -1.0;                   ///< [s] when it stopped early; -1 if it did not
  std::optional<model::SimulationError> error;  ///< the integration failure, if one stopped it
  /// If keep_rows: every tick's observation from the snapshot on, and the push force then [N].
  std::vector<Observation> obs;
  std::vector<Eigen::Vector3d> push_force;
  long player_triggers = 0;  ///< windows the compensation player started
  long trigger_tick = -1;    ///< tick of its first trigger (-1: never)
  long push_tick = 0;        ///< first tick at or after the push start
};

/// Restores `snap` on `plant` (the PSC starts fresh: the snapshot's controller state is dropped).
AuditedPscRun runAuditedPsc(model::Plant& plant, const model::Snapshot& snap, const AuditedPscSpec& spec);

}  // namespace bruce::scenario
