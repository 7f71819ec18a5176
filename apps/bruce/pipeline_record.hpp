#pragma once
// `bruce pipeline --record` / `--hardware`: the identification experiments recorded on the truth
// plant through the sensor model, in-process (the record stage, stages.hpp), instead of reading a
// bundled log; and the identified parameters beside the truth's for the summary.
//
// The experiments, as a lab would run them on the robot (docs/hardware_truth.md, "The pipeline
// across the reality gap"):
//   hanging   the robot hangs from a fixture (fixed base), every leg joint excited by a multisine on
//             top of a hold PD on its motor encoder; the motor columns through the robot's own
//             actuator sensors (sensing.params), the link columns from the rig's 17-bit link encoders;
//   standing  the robot stands on the floor under the joint PD (run under the config's sensing:
//             robot = on what the robot senses), excited by a smaller multisine; the same columns.
// identify fits both logs together (the hanging ankle is not identifiable, docs/identification.md:
// the standing log gives it).
#include "bruce/identification/identify.hpp"
#include "bruce/model/plant_params.hpp"
#include "sim_options.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace bruce::app {

/// The hardware-like truth's bundled files (docs/hardware_truth.md).
std::string hardwarePlant();   ///< data/bruce/plant_hardware.yaml
std::string hardwareConfig();  ///< data/configs/stand_push_hardware.yaml (robot sensing, IMU 1 deg off)

struct ExperimentsRequest {
  std::string truth;   ///< the plant the experiments run on
  std::string config;  ///< its run configuration: sensing (the sensors' figures), stance, PD gains
  std::optional<std::string> sensing;         ///< --sensing: the standing experiment's loop
  std::optional<unsigned long> sensing_seed;  ///< --sensing-seed
  /// --record-integrator, --record-rtol: the experiments' integrator (unset: the recorder's, CVODE
  /// at rtol 1e-6; `--hardware` sets ROS34PW2, docs/hardware_truth.md "Wall time")
  std::optional<std::string> integrator;
  std::optional<double> rtol;
  double hanging_s = 20.0;  ///< [s] recorded, all ten leg joints
  /// [s] recorded, all ten leg joints; 0 = not run (the default: on the hardware-like truth the
  /// standing experiment falls about 1 s in, whatever the excitation: RESULTS.md)
  double standing_s = 0.0;
  unsigned long seed = 1;  ///< excitation phases and the logs' sensor noise (both)
  std::string out;         ///< the logs and their summaries go here
};

struct ExperimentsOutcome {
  int exit_code = 0;  ///< 0 both recorded, 1 the standing robot fell (the log is kept, not used)
  std::vector<std::string> logs;
  double wall = 0;  ///< [s]
};

/// `--hardware`'s integrators, each unless given (docs/hardware_truth.md, "Wall time"): the truth's
/// sharp friction and dead band make CVODE take short steps, so every stage runs ROS34PW2, and the
/// experiments at rtol 1e-4 (their logs are as close to CVODE at rtol 1e-8 as CVODE's at 1e-6).
inline constexpr const char* kHardwareIntegrator = "ros34pw2";
inline constexpr double kHardwareRecordRtol = 1e-4;
/// The train and evaluate stages' tolerance under `--hardware` (the hardware config's own, unless
/// --rtol is given): under robot sensing the ILC figures agree with rtol 1e-5 to 0.3 points at 0.4x
/// the evaluation's CPU time (docs/hardware_truth.md, "Wall time").
inline constexpr double kHardwareStageRtol = 1e-4;
/// Sets the integrators; the stages' rtol too unless `rtol_given`.
void setHardwareIntegrators(SimOptions& stages, ExperimentsRequest& experiments, bool rtol_given = true);

/// Adds --record-integrator and --record-rtol (checked while parsing, as --integrator and --rtol)
/// bound to r.integrator and r.rtol.
void addRecordIntegratorOptions(CLI::App* sub, ExperimentsRequest& r);

/// Records the two experiments on r.truth (exit codes as `bruce record`'s).
ExperimentsOutcome recordExperiments(const ExperimentsRequest& r);

/// Per identified joint: K, D, J, F_c (value, sigma, identifiable) beside the truth's and the error.
nlohmann::json identifiedVsTruth(const identification::IdentifyResult& r, const model::PlantParams& truth);

/// The same as a few lines of text (the pipeline's console summary).
std::string identifiedVsTruthText(const nlohmann::json& table);

}  // namespace bruce::app
