#pragma once
// The export contract of a learned compensation (docs/ilc.md, "Export contract"): a folder with
//   compensation.csv   header "t_from_window_start[s],f_x[N],f_y[N],f_z[N]", one row per 1 kHz
//                      sample, every number printed "%.17g" (doubles round-trip exactly)
//   compensation.json  the metadata below ("format": "bruce-compensation", "format_version": 1)
// writeCompensation() writes both atomically (temporary name, then rename; JSON last, so a
// folder with a JSON has its CSV). readCompensation() validates every field it uses and throws
// bruce::InputError naming the file and the field; export -> import is exact (tested bit for bit).
#include "bruce/ilc/player.hpp"
#include "bruce/ilc/trial_spec.hpp"
#include "bruce/model/simulation.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

namespace bruce::ilc {

inline constexpr const char* kCompensationFormat = "bruce-compensation";
inline constexpr int kCompensationFormatVersion = 1;
/// The version written when the export carries the optional "adaptation" (player.hpp's Adaptation:
/// pushes of other sizes and directions). A version-1 file has none and plays as before.
inline constexpr int kCompensationFormatVersionAdapted = 2;
/// The trigger quantity's name in the file: |e_E_dot|_xy = sqrt(c_dot_x^2 + c_dot_y^2) [m/s].
inline constexpr const char* kTriggerQuantity = "com_error_rate_horizontal_norm";

struct CompensationExport {
  Eigen::MatrixXd u;  ///< N x 3 [N], f_GD^c from the window start
  double dt = 1e-3;   ///< sample time [s]
  /// Window start relative to the trigger [s]: -delay x dt (the series starts at the push, the
  /// trigger fires delay samples after it). A multiple of dt.
  double window_start_relative_to_trigger = 0;
  double window_start_relative_to_push = 0;  ///< [s] (0: the learning window starts at the push)
  TriggerRule trigger;                       ///< threshold [m/s], debounce, holdoff, rearm_quiet [samples]
  Adaptation adaptation;                     ///< enabled: format_version 2 (docs/ilc.md)
  int trigger_delay = 0;                     ///< samples from the push to the trigger in the training trial 0
  // Learning law and Q-filter (what produced u).
  std::string law = "pd";
  std::string error_signal = "dcm";
  int lead = 0;
  double gamma = 0, d_fraction = 0, k_dcm = 0;
  Eigen::MatrixXd P, D;  ///< 3 x 2 [N/m]
  int q_order = 0;       ///< 0: no Q-filter
  double q_cutoff = 0;   ///< [Hz]
  // The training run's setup, so that a replay repeats it (bruce evaluate).
  std::string config;                      ///< run configuration file trained with
  TrialSpec trial;                         ///< the trainer's (TrainerOptions::trial)
  double rtol = ode::CvodeOptions{}.rtol;  ///< integrator tolerance trained with
  // Provenance.
  std::string model_hash;    ///< plantHash() of the plant trained on
  std::string model_plant;   ///< that plant's file, relative to the export folder
  std::string model_source;  ///< where it came from (the --plant / --plant-elastic files)
  std::string version;       ///< software version of the trainer
  unsigned long long seed = 0;
  nlohmann::json training = nlohmann::json::object();  ///< training summary, carried verbatim

  /// Start offset in samples for CompensationPlayer (window_start_relative_to_trigger / dt).
  int startOffset() const;
  /// The real-time player of this export (its series, trigger, offset and adaptation).
  CompensationPlayer player() const;
};

/// A matrix as a JSON array of its rows (the export's P and D; train's summary.json uses it too).
nlohmann::json matrixJson(const Eigen::MatrixXd& m);
std::string compensationCsv(const CompensationExport& c);
nlohmann::json compensationJson(const CompensationExport& c);
/// Write dir/compensation.csv and dir/compensation.json (dir must exist). Atomic per file.
void writeCompensation(const std::string& dir, const CompensationExport& c);
/// Read and validate dir/compensation.json and the CSV it names.
CompensationExport readCompensation(const std::string& dir);

}  // namespace bruce::ilc
