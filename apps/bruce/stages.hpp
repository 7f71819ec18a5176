#pragma once
// The job's stages as functions with typed results: record, identify, train and evaluate, each what its
// subcommand runs (the CLI commands bind their options to the request and call the stage) and
// what `bruce pipeline` chains in-process. A stage validates its request (InputError naming the
// option or the file, exit 2), writes its --out folder and returns its exit code with the figures
// the next stage or a summary needs. The options' defaults are the request's initialisers (the
// libraries' own: TrainerOptions, TriggerRule, IdentifyOptions).
#include "bruce/identification/identify.hpp"
#include "bruce/identification/recorder.hpp"
#include "bruce/ilc/evaluate.hpp"
#include "bruce/ilc/trainer.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/scenario/trigger.hpp"
#include "sim_options.hpp"

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace bruce::app {

// ---- record (cmd_record.cpp) ----------------------------------------------------------------
struct RecordRequest {
  std::string experiment = "hanging";
  std::string out;
  std::string name;
  /// --duration, --seed, --joint, --digits and --urdf are bound to it (its defaults are shown).
  bruce::identification::RecordOptions options;
  /// --plant: the truth; --config: standing only (stance, PD gains); the integrator: `options`'
  /// unless set.
  SimOptions sim = {scenario::bundledConfig(), scenario::bundledPlant(), {}, {}, {}, {}};
  double amplitude = 0;
  double f_max = 0;
  bool noise_free = false;
  bool no_link = false;
};

struct RecordOutcome {
  int exit_code = 0;  ///< 0 done, 1 the standing robot fell
  std::string log;    ///< out/NAME.csv
  std::string truth;  ///< out/NAME.truth.yaml, the plant that made it
};

RecordOutcome recordStage(const RecordRequest& r);

// ---- identify (cmd_identify.cpp) -------------------------------------------------------------
struct IdentifyRequest {
  std::vector<std::string> logs;
  std::string out;
  std::string plant = scenario::bundledPlant();  ///< the nominal plant the identified fields go onto
  std::string urdf = scenario::bundledUrdf();
  std::string truth;  ///< optional: the plant that made the logs (errors and z-scores)
  /// The fit: --joint, --segment, --holdout and --threads are bound to it; use_filter, friction and
  /// link.urdf come from the three options below.
  identification::IdentifyOptions options;
  bool ignore_filter = false;
  std::string friction = "auto";  ///< smooth | sharp | auto (the command's default: both laws tried)
  std::string backlash = "off";   ///< the spring: off (linear) | fit (a dead band) | auto (both tried)
};

struct IdentifyOutcome {
  int exit_code = 0;  ///< 0 every parameter identified, 1 some not (the plant keeps the nominal)
  identification::IdentifyResult result;
  model::PlantParams plant;  ///< what out/plant.yaml holds
  std::string plant_file;    ///< out/plant.yaml
};

IdentifyOutcome identifyStage(const IdentifyRequest& r);

// ---- train (cmd_train.cpp) -------------------------------------------------------------------
struct TrainRequest {
  SimOptions sim;
  std::string plant_elastic;  ///< the elastic joints from this plant.yaml onto the standing plant
  std::string out;
  ilc::TrainerOptions trainer;
  /// The export's player trigger (holdoff: from holdoff_s); threshold 0 and debounce 0 stand for
  /// the default of the run's sensing (defaultTrigger()).
  ilc::TriggerRule trigger{0.0, 0};
  /// [s]: the rule's default holdoff at the default 1 kHz control rate (SimConfig::control_dt).
  double holdoff_s = ilc::TriggerRule{}.holdoff * 1e-3;
};

struct TrainOutcome {
  int exit_code = 0;  ///< 0 learned, 1 diverged (the best iteration is kept)
  ilc::TrainResult result;
  double wall_total = 0;  ///< [s]
};

TrainOutcome trainStage(const TrainRequest& r);

/// The player trigger's default rule for the run's sensing (scenario/trigger.hpp).
using scenario::defaultTrigger;

// ---- evaluate (cmd_evaluate.cpp) -------------------------------------------------------------
struct EvaluateRequest {
  std::string compensation;                                         ///< bruce train's folder
  SimOptions sim = {"", scenario::bundledPlant(), {}, {}, {}, {}};  ///< config, rtol: the training's
  std::string out;
  int random_push = 0;
  unsigned long long seed = 1;
  double push_min = 0.05;  ///< [s] after the snapshot
  double push_max = 0.55;  ///< [s]
  double min_retention = 0.8;
  bool skip_model = false;
  double trigger_noise = 0;  ///< [m/s]
  int jobs = 0;              ///< trials at a time (0: the hardware's threads); results independent of it
};

struct RandomPushSummary {
  double mean_time_indexed = 0, mean_triggered = 0, retention = 0, min_ratio = 0;
  bool pass = false;
};

struct EvaluateOutcome {
  int exit_code = 0;  ///< 0 done, 1 a compensated trial fell or the retention is below the minimum
  std::optional<ilc::PushEvaluation> model;  ///< on the training model (unless skipped or absent)
  ilc::PushEvaluation truth;                 ///< on the plant under test
  std::vector<ilc::PushEvaluation> random;   ///< the random pushes
  std::optional<RandomPushSummary> random_summary;
};

EvaluateOutcome evaluateStage(const EvaluateRequest& r);

// ---- shared formatting of the stages' reports (stages.cpp) ------------------------------------
/// A JSON number, null when not finite.
nlohmann::json jsonNumber(double v);
/// "12.34 %" or "n/a".
std::string percent(double v);
/// "0.123 s" or "not settled".
std::string secondsOrNotSettled(double v);

}  // namespace bruce::app
