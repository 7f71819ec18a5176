// bruce evaluate: replay an exported CF-IL-CIC compensation (bruce train's folder) on a plant,
// time-indexed and trigger-activated, and report the improvement against the training model
// (the transfer gap), the settling-time change and, with --random-push N, the hardware-like
// check: pushes at random times the player is not told (ilc/evaluate.hpp, docs/ilc.md).
#include "bruce/common/error.hpp"
#include "bruce/ilc/compensation_file.hpp"
#include "bruce/ilc/evaluate.hpp"
#include "bruce/ilc/plant_hash.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/version.hpp"
#include "commands.hpp"
#include "option_checks.hpp"
#include "output.hpp"
#include "run_folder.hpp"
#include "sim_options.hpp"
#include "svg_plot.hpp"
#include "trial_states.hpp"

#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

namespace bruce::app {

namespace {

struct EvaluateArgs {
  std::string compensation;
  SimOptions sim = {"", dataPath("bruce/plant.yaml"), {}, {}};  // config, rtol: the training's
  std::string out;
  int random_push = 0;
  unsigned long long seed = 1;
  double push_min = 0.05;
  double push_max = 0.55;
  double min_retention = 0.8;
  bool skip_model = false;
  double trigger_noise = 0;
};

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json rowJson(const ilc::IterationRow& r) {
  return {{"com_peak_m", num(r.com_peak)},      {"steady_state_error_m", num(r.e_ss)},
          {"settling_time_s", num(r.settling)}, {"zmp_rms_m", num(r.zmp_rms)},
          {"zmp_error_norm2_m", num(r.e_norm)}, {"fell", r.fell}};
}

nlohmann::json pushJson(const ilc::PushEvaluation& e) {
  return {{"push_delay_s", e.push_delay},
          {"push_time_s", e.baseline_trial.t_push},
          {"baseline", rowJson(e.baseline)},
          {"time_indexed", rowJson(e.time_indexed)},
          {"triggered", rowJson(e.triggered)},
          {"improvement_time_indexed", num(e.improvement_time)},
          {"improvement_triggered", num(e.improvement_triggered)},
          {"trigger_sample", e.fired ? nlohmann::json(e.trigger_sample) : nlohmann::json(nullptr)},
          {"trigger_sample_definition",
           "window sample (ticks after the push tick) of the player's first trigger; "
           "negative: it fired before the push; null: never"},
          {"player_windows", e.triggers},
          {"trigger_quantity_max_before_push_m_per_s", e.quiet_max},
          {"settling_change_time_indexed_s", num(e.time_indexed.settling - e.baseline.settling)},
          {"settling_change_triggered_s", num(e.triggered.settling - e.baseline.settling)}};
}

Series comSeries(const std::string& label, const ilc::TrialRecord& tr) {
  Series s{label, {}, {}};
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    s.x.push_back(tr.t[i] - tr.t_push);
    s.y.push_back(1e3 * tr.com_e[i]);
  }
  return s;
}

std::string pct(double v) { return std::isfinite(v) ? fmt::format("{:.2f} %", 100 * v) : std::string("n/a"); }
std::string sec(double v) {
  return std::isfinite(v) ? fmt::format("{:.3f} s", v) : std::string("not settled");
}

int runEvaluate(const EvaluateArgs& a) {
  const auto w0 = std::chrono::steady_clock::now();
  const ilc::CompensationExport c = ilc::readCompensation(a.compensation);
  requireCompleteRun(a.compensation, "--compensation");  // a finished train (run_folder.hpp)
  const std::string jpath = a.compensation + "/compensation.json";
  scenario::SimConfig cfg = scenario::loadSimConfig(a.sim.config.empty() ? c.config : a.sim.config);
  cfg.integrator.rtol = c.rtol;
  applySimOptions(a.sim, cfg);
  if (std::abs(c.dt - cfg.control_dt) > 1e-12)
    throw InputError(jpath, "sample_time_s",
                     fmt::format("{} s differs from the config's control_dt {} s", c.dt, cfg.control_dt));
  if (a.random_push < 0) throw InputError("", "--random-push", "must be >= 0");
  if (!(a.trigger_noise >= 0)) throw InputError("", "--trigger-noise", "must be >= 0");
  if (!(a.push_min >= 0) || !(a.push_max > a.push_min))
    throw InputError("", "--push-min/--push-max", "need 0 <= min < max");
  const model::PlantParams truth = model::loadPlantParams(a.sim.plant);
  if (!truth.floating_base)
    throw InputError(a.sim.plant, "floating_base",
                     "is false: a hanging plant; evaluate pushes the standing robot");
  const std::string truth_hash = ilc::plantHash(truth);
  std::vector<std::string> warnings;
  if (truth_hash != c.model_hash)
    warnings.push_back(fmt::format("the plant {} ({}) is not the model the compensation was trained on ({})",
                                   a.sim.plant, truth_hash, c.model_hash));
  const std::string model_file = a.compensation + "/" + c.model_plant;
  const bool have_model = !a.skip_model && !c.model_plant.empty() && std::filesystem::exists(model_file);
  std::string model_file_hash;
  if (have_model) {
    model_file_hash = ilc::plantHash(model::loadPlantParams(model_file));
    if (model_file_hash != c.model_hash)
      warnings.push_back(fmt::format("{} hashes to {}, not the export's model hash {}: it was changed",
                                     model_file, model_file_hash, c.model_hash));
  }
  for (const auto& w : warnings) std::cerr << "evaluate: warning: " << w << "\n";
  ilc::TrainerOptions opt = ilc::replayOptions(c);
  opt.keep_states = true;  // the replay files of the trials on the plant (bruce view)

  nlohmann::json j;
  j["command"] = "evaluate";
  j["version"] = kVersion;
  j["seed"] = a.seed;
  j["inputs"] = {{"compensation", a.compensation},
                 {"compensation_fingerprint", fileFingerprint(a.compensation + "/compensation.csv")},
                 {"compensation_version", c.version},
                 {"compensation_seed", c.seed},
                 {"model_hash", c.model_hash},
                 {"plant", a.sim.plant},
                 {"plant_hash", truth_hash},
                 {"hash_match", truth_hash == c.model_hash},
                 {"config", a.sim.config.empty() ? c.config : a.sim.config},
                 {"rtol", cfg.integrator.rtol},
                 {"trigger",
                  {{"threshold_m_per_s", c.trigger.threshold},
                   {"debounce_samples", c.trigger.debounce},
                   {"holdoff_samples", c.trigger.holdoff},
                   {"window_start_relative_to_trigger_s", c.window_start_relative_to_trigger}}}};
  j["improvement_definition"] =
      "(peak_1 - peak) / (peak_1 - e_ss_1), CoM x error, peak_1 and e_ss_1 of the "
      "uncompensated trial with the same push (paper: 16.85 %)";

  // On the training model (replayed from the export's plant file).
  ilc::PushEvaluation em;
  if (have_model) {
    scenario::SimConfig mcfg = cfg;
    mcfg.plant = model_file;
    std::cout << "evaluate: replaying on the training model " << model_file << "\n" << std::flush;
    ilc::Trainer tm(mcfg, opt);
    em = ilc::evaluatePush(tm, c, tm.prePush());
    j["model"] = pushJson(em);
    j["model"]["plant"] = model_file;
    j["model"]["plant_hash"] = model_file_hash;
  }
  // On the plant under test.
  std::cout << "evaluate: replaying on " << a.sim.plant << "\n" << std::flush;
  ilc::Trainer tt(cfg, opt);
  const ilc::PushEvaluation et = ilc::evaluatePush(tt, c, tt.prePush());
  j["truth"] = pushJson(et);
  const double tr_imp = c.training.value("improvement", std::nan(""));
  j["training_reported_improvement"] = num(tr_imp);
  if (have_model) {
    j["transfer_gap"] = {
        {"definition",
         "improvement on the training model minus improvement on the plant (percentage points / 100)"},
        {"time_indexed", num(em.improvement_time - et.improvement_time)},
        {"triggered", num(em.improvement_triggered - et.improvement_triggered)}};
  }
  j["settling"] = {{"baseline_s", num(et.baseline.settling)},
                   {"time_indexed_s", num(et.time_indexed.settling)},
                   {"triggered_s", num(et.triggered.settling)},
                   {"change_time_indexed_s", num(et.time_indexed.settling - et.baseline.settling)},
                   {"change_triggered_s", num(et.triggered.settling - et.baseline.settling)},
                   {"paper_change_s", -0.3}};

  // The hardware-like check.
  int code = 0;
  std::vector<ilc::PushEvaluation> rp;
  double mean_t = std::nan(""), mean_g = std::nan(""), retention = std::nan("");
  bool pass = false;
  if (a.random_push > 0) {
    const std::vector<double> delays = ilc::randomPushDelays(a.random_push, a.seed, a.push_min, a.push_max);
    double sum_t = 0, sum_g = 0, min_ratio = INFINITY;
    for (std::size_t i = 0; i < delays.size(); ++i) {
      rp.push_back(ilc::evaluatePush(tt, c, delays[i],
                                     ilc::TriggerNoise{a.trigger_noise, a.seed + 1000003 * (i + 1)}));
      const auto& e = rp.back();
      sum_t += e.improvement_time;
      sum_g += e.improvement_triggered;
      min_ratio = std::min(min_ratio, e.improvement_triggered / e.improvement_time);
      std::cout << fmt::format(
                       "evaluate: random push {}/{} at snapshot + {:.4f} s: improvement time-indexed {}, "
                       "triggered {} (trigger at sample {})\n",
                       i + 1, delays.size(), delays[i], pct(e.improvement_time), pct(e.improvement_triggered),
                       e.fired ? std::to_string(e.trigger_sample) : std::string("never"))
                << std::flush;
    }
    const double n = static_cast<double>(delays.size());
    mean_t = sum_t / n;
    mean_g = sum_g / n;
    retention = sum_t > 0 ? sum_g / sum_t : std::nan("");
    pass = std::isfinite(retention) && retention >= a.min_retention;
    nlohmann::json pushes = nlohmann::json::array();
    for (const auto& e : rp) pushes.push_back(pushJson(e));
    j["random_push"] = {
        {"count", a.random_push},
        {"seed", a.seed},
        {"rng", "mt19937_64, delay = min + (draw >> 11) 2^-53 (max - min)"},
        {"push_delay_range_s", {a.push_min, a.push_max}},
        {"push_delay_reference", "after the settled snapshot (CF-CIC running); the player is not told"},
        {"trigger_noise_m_per_s", a.trigger_noise},
        {"trigger_noise_definition",
         "N(0, sigma) on c_dot_x and c_dot_y of the triggered player's input, Box-Muller on mt19937_64 "
         "seeded "
         "seed + 1000003 (push + 1), push = 0, 1, ...; the time-indexed trials see no noise"},
        {"mean_improvement_time_indexed", num(mean_t)},
        {"mean_improvement_triggered", num(mean_g)},
        {"retention", num(retention)},
        {"retention_definition",
         "mean triggered improvement / mean time-indexed improvement over the pushes"},
        {"min_retention_per_push", num(min_ratio)},
        {"required", a.min_retention},
        {"pass", pass},
        {"pushes", pushes}};
    if (!pass) code = 1;
  }
  // A fall under compensation is a failed evaluation whatever the improvement figures say.
  bool compensated_fell = et.time_indexed.fell || et.triggered.fell;
  for (const auto& e : rp) compensated_fell = compensated_fell || e.time_indexed.fell || e.triggered.fell;
  if (compensated_fell) code = 1;
  j["warnings"] = warnings;
  j["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();

  ensureDirectory(a.out);
  writeEvaluateStates(a.out, cfg, et);
  if (!rp.empty()) {
    std::ostringstream s;
    s.precision(10);
    s << "push,delay[s],com_peak_baseline[m],com_peak_time_indexed[m],com_peak_triggered[m],e_ss_baseline[m],"
         "improvement_time_indexed,improvement_triggered,trigger_sample,player_windows\n";
    for (std::size_t i = 0; i < rp.size(); ++i) {
      const auto& e = rp[i];
      s << i << ',' << e.push_delay << ',' << e.baseline.com_peak << ',' << e.time_indexed.com_peak << ','
        << e.triggered.com_peak << ',' << e.baseline.e_ss << ',' << e.improvement_time << ','
        << e.improvement_triggered << ',' << (e.fired ? std::to_string(e.trigger_sample) : std::string())
        << ',' << e.triggers << '\n';
    }
    writeFileAtomic(a.out + "/pushes.csv", s.str());
  }
  Figure fig;
  fig.title = fmt::format("bruce evaluate: CoM error on {}", a.sim.plant);
  fig.x_label = "t from push [s]";
  fig.markers.push_back({0.0, "push"});
  // The triggered line often lies on the time-indexed one: dashed, so both show.
  auto dashed = [](Series s) {
    s.dashed = true;
    return s;
  };
  Panel p{"CoM error x (CoM minus its value at the push)",
          "[mm]",
          {comSeries("no compensation", et.baseline_trial), comSeries("time-indexed", et.time_trial),
           dashed(comSeries("triggered", et.triggered_trial))}};
  fig.panels = {p};
  if (have_model)
    fig.panels.push_back(
        Panel{"the same on the training model",
              "[mm]",
              {comSeries("no compensation", em.baseline_trial), comSeries("time-indexed", em.time_trial),
               dashed(comSeries("triggered", em.triggered_trial))}});
  writeFileAtomic(a.out + "/figure.svg", renderSvg(fig));
  writeJsonAtomic(a.out + "/summary.json", j);

  std::cout << "evaluate: improvement (paper 16.85 %), settling time (paper: about 0.3 s shorter)\n";
  std::cout << fmt::format("  {:<28} {:>13} {:>13} {:>13} {:>13}\n", "", "time-indexed", "triggered",
                           "CoM peak 1", "settling 1");
  if (have_model)
    std::cout << fmt::format("  {:<28} {:>13} {:>13} {:>10.3f} mm {:>13}\n", "training model",
                             pct(em.improvement_time), pct(em.improvement_triggered),
                             1e3 * em.baseline.com_peak, sec(em.baseline.settling));
  std::cout << fmt::format("  {:<28} {:>13} {:>13} {:>10.3f} mm {:>13}\n", "plant " + a.sim.plant,
                           pct(et.improvement_time), pct(et.improvement_triggered),
                           1e3 * et.baseline.com_peak, sec(et.baseline.settling));
  if (have_model)
    std::cout << fmt::format("  transfer gap: {:.2f} points (time-indexed), {:.2f} points (triggered)\n",
                             100 * (em.improvement_time - et.improvement_time),
                             100 * (em.improvement_triggered - et.improvement_triggered));
  std::cout << fmt::format("  settling on the plant: {} -> {} (time-indexed), {} (triggered)\n",
                           sec(et.baseline.settling), sec(et.time_indexed.settling),
                           sec(et.triggered.settling));
  if (a.random_push > 0)
    std::cout << fmt::format(
        "  random pushes ({}, seed {}): mean improvement time-indexed {}, triggered {}: retention {} "
        "(required {:.0f} %): {}\n",
        a.random_push, a.seed, pct(mean_t), pct(mean_g), pct(retention), 100 * a.min_retention,
        pass ? "pass" : "FAIL");
  std::cout << "  -> " << a.out << "/summary.json, figure.svg" << (rp.empty() ? "" : ", pushes.csv") << "\n";
  if (compensated_fell)
    std::cout << "  the robot FELL in a compensated trial on the plant: evaluation failed\n";
  return code;
}

}  // namespace

Action addEvaluate(CLI::App& app) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* sub = app.add_subcommand(
      "evaluate",
      "Replay a learned compensation (bruce train's export) on a plant: transfer gap, random pushes");
  sub->add_option("--compensation", args->compensation,
                  "folder with compensation.csv/.json (bruce train --out)")
      ->required();
  sub->add_option("--out,-o", args->out, "output folder")->required();
  const SimOptionHandles h = addSimOptions(sub, args->sim);
  h.plant->description("the plant to evaluate on (the truth)");
  h.config->description("run configuration (default: the one trained with)");
  h.rtol->description("integrator relative tolerance, in (0, 0.1] (default: the training's)");
  sub->add_option("--random-push", args->random_push,
                  "hardware-like check: N pushes at random times the player is not told")
      ->check(integerIn(0, 100000))
      ->capture_default_str();
  sub->add_option("--seed", args->seed, "seed of the random push times")
      ->check(integerIn(0, 1LL << 62))
      ->capture_default_str();
  sub->add_option("--push-min", args->push_min, "earliest random push after the snapshot [s]")
      ->check(finiteIn(0, 3600))
      ->capture_default_str();
  sub->add_option("--push-max", args->push_max, "latest random push after the snapshot [s]")
      ->check(finiteIn(0, 3600))
      ->capture_default_str();
  sub->add_option("--min-retention", args->min_retention,
                  "random pushes: required triggered / time-indexed improvement")
      ->check(finiteIn(0, 10))
      ->capture_default_str();
  sub->add_option("--trigger-noise", args->trigger_noise,
                  "random pushes: estimator noise on the player's c_dot_x, c_dot_y [m/s, per axis]")
      ->check(finiteIn(0, 10))
      ->capture_default_str();
  sub->add_flag("--skip-model", args->skip_model, "do not replay on the training model (no transfer gap)");
  sub->footer(
      "Exit code: 0 done, 1 a compensated trial fell or the random-push retention is below --min-retention, "
      "2 "
      "bad input, 3 integration failure.");
  return [args] { return runEvaluate(*args); };
}

namespace {
const CommandRegistrar kRegister{"evaluate", &addEvaluate};
}  // namespace

}  // namespace bruce::app
