#include "pipeline_record.hpp"

#include "bruce/common/data_paths.hpp"
#include "stages.hpp"

#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <iostream>

namespace bruce::app {

std::string hardwarePlant() { return dataPath("bruce/plant_hardware.yaml"); }
std::string hardwareConfig() { return dataPath("configs/stand_push_hardware.yaml"); }

void setHardwareIntegrators(SimOptions& stages, ExperimentsRequest& experiments, bool rtol_given) {
  if (!stages.integrator) stages.integrator = kHardwareIntegrator;
  if (!rtol_given) stages.rtol = kHardwareStageRtol;
  if (!experiments.integrator) experiments.integrator = kHardwareIntegrator;
  if (!experiments.rtol) experiments.rtol = kHardwareRecordRtol;
}

void addRecordIntegratorOptions(CLI::App* sub, ExperimentsRequest& r) {
  std::string names;
  for (const auto& n : scenario::integratorNames()) names += (names.empty() ? "" : " | ") + n;
  sub->add_option_function<std::string>(
      "--record-integrator",
      [&r](const std::string& v) {
        model::IntegratorOptions check;
        scenario::setIntegrator(check, v, "", "--record-integrator");  // at parse time
        r.integrator = v;
      },
      "--record: the experiments' integrator, " + names + " (default: cvode; with --hardware " +
          kHardwareIntegrator + ")");
  sub->add_option_function<double>(
      "--record-rtol",
      [&r](double v) {
        model::IntegratorOptions check;
        scenario::setRtol(check, v, "", "--record-rtol");
        r.rtol = v;
      },
      fmt::format(
          "--record: the experiments' relative tolerance, in (0, 0.1] (default: 1e-6; with --hardware {:g})",
          kHardwareRecordRtol));
}

ExperimentsOutcome recordExperiments(const ExperimentsRequest& r) {
  const auto t0 = std::chrono::steady_clock::now();
  ExperimentsOutcome o;
  auto one = [&](const std::string& experiment, double duration, const std::optional<std::string>& sensing) {
    RecordRequest q;
    q.experiment = experiment;
    q.out = r.out;
    q.options.duration = duration;
    q.options.seed = r.seed;
    q.sim.config = r.config;
    q.sim.plant = r.truth;
    q.sim.sensing = sensing;
    q.sim.sensing_seed = r.sensing_seed;
    q.sim.integrator = r.integrator;
    q.sim.rtol = r.rtol;
    std::cout << "\npipeline: record " << experiment << " " << duration << " s on " << r.truth << "\n"
              << std::flush;
    const RecordOutcome ro = recordStage(q);
    if (ro.exit_code == 0) o.logs.push_back(ro.log);
    o.exit_code = std::max(o.exit_code, ro.exit_code);
  };
  // Hanging: the base is fixed, nothing to estimate; the hold PD reads the motor encoders (oracle:
  // the estimator needs the feet on the ground). The log's motor columns go through the
  // config's sensors either way.
  one("hanging", r.hanging_s, std::string("oracle"));
  if (r.standing_s > 0) one("standing", r.standing_s, r.sensing);
  o.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return o;
}

namespace {
/// The truth's value of an identification parameter (NaN when the law has no such field).
double truthValue(const model::JointParams& j, const std::string& name) {
  if (name == "stiffness") return j.stiffness;
  if (name == "motor_damping") return j.motor_damping;
  if (name == "motor_inertia") return j.motor_inertia;
  if (name == "coulomb_friction") return j.motor_coulomb;
  return std::nan("");
}
}  // namespace

nlohmann::json identifiedVsTruth(const identification::IdentifyResult& r, const model::PlantParams& truth) {
  nlohmann::json rows = nlohmann::json::array();
  for (const identification::JointResult& jr : r.joints) {
    const model::JointParams* tj = truth.find(jr.joint);
    nlohmann::json row = {{"joint", jr.joint}, {"fitted", jr.fitted}, {"converged", jr.converged}};
    for (const identification::ParamEstimate& p : jr.params) {
      if (p.name == "spring_offset") continue;
      const double tv = tj ? truthValue(*tj, p.name) : std::nan("");
      const bool ok = jr.fitted && p.identifiable;
      row[p.name] = {{"value", ok ? jsonNumber(p.value) : nlohmann::json(nullptr)},
                     {"sigma", ok ? jsonNumber(p.sigma) : nlohmann::json(nullptr)},
                     {"truth", jsonNumber(tv)},
                     {"error", ok && tv != 0 ? jsonNumber(p.value / tv - 1) : nlohmann::json(nullptr)}};
    }
    rows.push_back(row);
  }
  return rows;
}

std::string identifiedVsTruthText(const nlohmann::json& table) {
  std::string s = fmt::format("  {:<14} {:>20} {:>20} {:>22} {:>20}\n", "joint", "K [N m/rad]", "D [mN m s]",
                              "J [g m^2]", "F_c [mN m]");
  auto cell = [](const nlohmann::json& p, double scale) {
    if (p["value"].is_null()) return fmt::format("n/i ({:.4g})", scale * p["truth"].get<double>());
    return fmt::format("{:.4g} ({:.4g})", scale * p["value"].get<double>(), scale * p["truth"].get<double>());
  };
  for (const nlohmann::json& row : table)
    s += fmt::format("  {:<14} {:>20} {:>20} {:>22} {:>20}\n", row["joint"].get<std::string>(),
                     cell(row["stiffness"], 1), cell(row["motor_damping"], 1e3),
                     cell(row["motor_inertia"], 1e3), cell(row["coulomb_friction"], 1e3));
  return s + "  (identified (truth); n/i: not identifiable, the model keeps the nominal value)\n";
}

}  // namespace bruce::app
