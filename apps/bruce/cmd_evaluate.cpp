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
#include "progress.hpp"
#include "run_folder.hpp"
#include "sim_options.hpp"
#include "stages.hpp"
#include "svg_plot.hpp"
#include "trial_states.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

namespace bruce::app {

namespace {

nlohmann::json rowJson(const ilc::IterationRow& r) {
  return {{"com_peak_m", jsonNumber(r.com_peak)},      {"steady_state_error_m", jsonNumber(r.e_ss)},
          {"settling_time_s", jsonNumber(r.settling)}, {"zmp_rms_m", jsonNumber(r.zmp_rms)},
          {"zmp_error_norm2_m", jsonNumber(r.e_norm)}, {"fell", r.fell}};
}

nlohmann::json pushJson(const ilc::PushEvaluation& e) {
  return {{"push_delay_s", e.push_delay},
          {"push_time_s", e.baseline_trial.t_push},
          {"baseline", rowJson(e.baseline)},
          {"time_indexed", rowJson(e.time_indexed)},
          {"triggered", rowJson(e.triggered)},
          {"improvement_time_indexed", jsonNumber(e.improvement_time)},
          {"improvement_triggered", jsonNumber(e.improvement_triggered)},
          {"trigger_sample", e.fired ? nlohmann::json(e.trigger_sample) : nlohmann::json(nullptr)},
          {"trigger_sample_definition",
           "window sample (ticks after the push tick) of the player's first trigger; "
           "negative: it fired before the push; null: never"},
          {"player_windows", e.triggers},
          {"trigger_quantity_max_before_push_m_per_s", e.quiet_max},
          {"settling_change_time_indexed_s", jsonNumber(e.time_indexed.settling - e.baseline.settling)},
          {"settling_change_triggered_s", jsonNumber(e.triggered.settling - e.baseline.settling)}};
}

Series comSeries(const std::string& label, const ilc::TrialRecord& tr) {
  Series s{label, {}, {}};
  for (std::size_t i = 0; i < tr.t.size(); ++i) {
    s.x.push_back(tr.t[i] - tr.t_push);
    s.y.push_back(1e3 * tr.com_e[i]);
  }
  return s;
}

/// What a replay needs, read and checked before any trial runs.
struct Replay {
  ilc::CompensationExport c;
  scenario::SimConfig cfg;  ///< the run configuration (the training's unless --config), on the truth
  std::string config;       ///< its file
  std::string truth_hash;
  std::string model_file, model_file_hash;  ///< the export's training plant (when replayed on)
  bool have_model = false;
  std::vector<std::string> warnings;
};

Replay loadReplay(const EvaluateRequest& a) {
  Replay p;
  p.c = ilc::readCompensation(a.compensation);
  requireCompleteRun(a.compensation, "--compensation");  // a finished train (run_folder.hpp)
  const ilc::CompensationExport& c = p.c;
  const std::string jpath = a.compensation + "/compensation.json";
  p.config = a.sim.config.empty() ? c.config : a.sim.config;
  p.cfg = scenario::loadSimConfig(p.config);
  p.cfg.integrator.cvode.rtol = c.rtol;
  applySimOptions(a.sim, p.cfg);
  if (std::abs(c.dt - p.cfg.control_dt) > 1e-12)
    throw InputError(jpath, "sample_time_s",
                     fmt::format("{} s differs from the config's control_dt {} s", c.dt, p.cfg.control_dt));
  if (a.random_push < 0) throw InputError("", "--random-push", "must be >= 0");
  if (!(a.trigger_noise >= 0)) throw InputError("", "--trigger-noise", "must be >= 0");
  if (!(a.push_min >= 0) || !(a.push_max > a.push_min))
    throw InputError("", "--push-min/--push-max", "need 0 <= min < max");
  if (!p.cfg.plant_params.floating_base)
    throw InputError(a.sim.plant, "floating_base",
                     "is false: a hanging plant; evaluate pushes the standing robot");
  p.truth_hash = ilc::plantHash(p.cfg.plant_params);
  if (p.truth_hash != c.model_hash)
    p.warnings.push_back(
        fmt::format("the plant {} ({}) is not the model the compensation was trained on ({})", a.sim.plant,
                    p.truth_hash, c.model_hash));
  p.model_file = a.compensation + "/" + c.model_plant;
  p.have_model = !a.skip_model && !c.model_plant.empty() && std::filesystem::exists(p.model_file);
  if (p.have_model) {
    p.model_file_hash = ilc::plantHash(model::loadPlantParams(p.model_file));
    if (p.model_file_hash != c.model_hash)
      p.warnings.push_back(fmt::format("{} hashes to {}, not the export's model hash {}: it was changed",
                                       p.model_file, p.model_file_hash, c.model_hash));
  }
  return p;
}

nlohmann::json inputsJson(const EvaluateRequest& a, const Replay& p) {
  const ilc::CompensationExport& c = p.c;
  return {{"compensation", a.compensation},
          {"compensation_fingerprint", fileFingerprint(a.compensation + "/compensation.csv")},
          {"compensation_version", c.version},
          {"compensation_seed", c.seed},
          {"model_hash", c.model_hash},
          {"plant", a.sim.plant},
          {"plant_hash", p.truth_hash},
          {"hash_match", p.truth_hash == c.model_hash},
          {"config", p.config},
          {"rtol", p.cfg.integrator.cvode.rtol},
          {"trigger",
           {{"threshold_m_per_s", c.trigger.threshold},
            {"debounce_samples", c.trigger.debounce},
            {"holdoff_samples", c.trigger.holdoff},
            {"window_start_relative_to_trigger_s", c.window_start_relative_to_trigger}}}};
}

/// The hardware-like check's pushes at random times (the time-indexed trials know them, the
/// triggered player does not): delays and trigger noise, in order.
std::vector<ilc::PushRequest> randomPushRequests(const EvaluateRequest& a) {
  std::vector<ilc::PushRequest> r;
  const std::vector<double> delays = ilc::randomPushDelays(a.random_push, a.seed, a.push_min, a.push_max);
  for (std::size_t i = 0; i < delays.size(); ++i)
    r.push_back({delays[i], ilc::TriggerNoise{a.trigger_noise, a.seed + 1000003 * (i + 1)}});
  return r;
}

/// The random pushes' report lines and their summary (retention against --min-retention).
RandomPushSummary randomPushSummary(const EvaluateRequest& a, const std::vector<ilc::PushEvaluation>& rp) {
  double sum_t = 0, sum_g = 0;
  RandomPushSummary s;
  s.min_ratio = INFINITY;
  for (std::size_t i = 0; i < rp.size(); ++i) {
    const auto& e = rp[i];
    sum_t += e.improvement_time;
    sum_g += e.improvement_triggered;
    s.min_ratio = std::min(s.min_ratio, e.improvement_triggered / e.improvement_time);
    std::cout << fmt::format(
                     "evaluate: random push {}/{} at snapshot + {:.4f} s: improvement time-indexed {}, "
                     "triggered {} (trigger at sample {})\n",
                     i + 1, rp.size(), e.push_delay, percent(e.improvement_time),
                     percent(e.improvement_triggered),
                     e.fired ? std::to_string(e.trigger_sample) : std::string("never"))
              << std::flush;
  }
  const double n = static_cast<double>(rp.size());
  s.mean_time_indexed = sum_t / n;
  s.mean_triggered = sum_g / n;
  s.retention = sum_t > 0 ? sum_g / sum_t : std::nan("");
  s.pass = std::isfinite(s.retention) && s.retention >= a.min_retention;
  return s;
}

nlohmann::json randomPushJson(const EvaluateRequest& a, const RandomPushSummary& s,
                              const std::vector<ilc::PushEvaluation>& rp) {
  nlohmann::json pushes = nlohmann::json::array();
  for (const auto& e : rp) pushes.push_back(pushJson(e));
  return {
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
      {"mean_improvement_time_indexed", jsonNumber(s.mean_time_indexed)},
      {"mean_improvement_triggered", jsonNumber(s.mean_triggered)},
      {"retention", jsonNumber(s.retention)},
      {"retention_definition", "mean triggered improvement / mean time-indexed improvement over the pushes"},
      {"min_retention_per_push", jsonNumber(s.min_ratio)},
      {"required", a.min_retention},
      {"pass", s.pass},
      {"pushes", pushes}};
}

std::string pushesCsv(const std::vector<ilc::PushEvaluation>& rp) {
  std::ostringstream s;
  s.precision(10);
  s << "push,delay[s],com_peak_baseline[m],com_peak_time_indexed[m],com_peak_triggered[m],e_ss_baseline[m],"
       "improvement_time_indexed,improvement_triggered,trigger_sample,player_windows\n";
  for (std::size_t i = 0; i < rp.size(); ++i) {
    const auto& e = rp[i];
    s << i << ',' << e.push_delay << ',' << e.baseline.com_peak << ',' << e.time_indexed.com_peak << ','
      << e.triggered.com_peak << ',' << e.baseline.e_ss << ',' << e.improvement_time << ','
      << e.improvement_triggered << ',' << (e.fired ? std::to_string(e.trigger_sample) : std::string()) << ','
      << e.triggers << '\n';
  }
  return s.str();
}

Figure evaluateFigure(const EvaluateRequest& a, const EvaluateOutcome& o) {
  Figure fig;
  fig.title = fmt::format("bruce evaluate: CoM error on {}", a.sim.plant);
  fig.x_label = "t from push [s]";
  fig.markers.push_back({0.0, "push"});
  // The triggered line often lies on the time-indexed one: dashed, so both show.
  auto dashed = [](Series s) {
    s.dashed = true;
    return s;
  };
  auto panel = [&dashed](const std::string& title, const ilc::PushEvaluation& e) {
    return Panel{title,
                 "[mm]",
                 {comSeries("no compensation", e.baseline_trial), comSeries("time-indexed", e.time_trial),
                  dashed(comSeries("triggered", e.triggered_trial))}};
  };
  fig.panels = {panel("CoM error x (CoM minus its value at the push)", o.truth)};
  if (o.model) fig.panels.push_back(panel("the same on the training model", *o.model));
  return fig;
}

void printEvaluate(const EvaluateRequest& a, const EvaluateOutcome& o, bool compensated_fell) {
  const ilc::PushEvaluation& et = o.truth;
  std::cout << "evaluate: improvement (paper 16.85 %), settling time (paper: about 0.3 s shorter)\n";
  std::cout << fmt::format("  {:<28} {:>13} {:>13} {:>13} {:>13}\n", "", "time-indexed", "triggered",
                           "CoM peak 1", "settling 1");
  if (o.model)
    std::cout << fmt::format("  {:<28} {:>13} {:>13} {:>10.3f} mm {:>13}\n", "training model",
                             percent(o.model->improvement_time), percent(o.model->improvement_triggered),
                             1e3 * o.model->baseline.com_peak,
                             secondsOrNotSettled(o.model->baseline.settling));
  std::cout << fmt::format("  {:<28} {:>13} {:>13} {:>10.3f} mm {:>13}\n", "plant " + a.sim.plant,
                           percent(et.improvement_time), percent(et.improvement_triggered),
                           1e3 * et.baseline.com_peak, secondsOrNotSettled(et.baseline.settling));
  if (o.model)
    std::cout << fmt::format("  transfer gap: {:.2f} points (time-indexed), {:.2f} points (triggered)\n",
                             100 * (o.model->improvement_time - et.improvement_time),
                             100 * (o.model->improvement_triggered - et.improvement_triggered));
  std::cout << fmt::format("  settling on the plant: {} -> {} (time-indexed), {} (triggered)\n",
                           secondsOrNotSettled(et.baseline.settling),
                           secondsOrNotSettled(et.time_indexed.settling),
                           secondsOrNotSettled(et.triggered.settling));
  if (o.random_summary)
    std::cout << fmt::format(
        "  random pushes ({}, seed {}): mean improvement time-indexed {}, triggered {}: retention {} "
        "(required {:.0f} %): {}\n",
        a.random_push, a.seed, percent(o.random_summary->mean_time_indexed),
        percent(o.random_summary->mean_triggered), percent(o.random_summary->retention),
        100 * a.min_retention, o.random_summary->pass ? "pass" : "FAIL");
  std::cout << "  -> " << a.out << "/summary.json, figure.svg" << (o.random.empty() ? "" : ", pushes.csv")
            << "\n";
  if (compensated_fell)
    std::cout << "  the robot FELL in a compensated trial on the plant: evaluation failed\n";
}

}  // namespace

EvaluateOutcome evaluateStage(const EvaluateRequest& a) {
  const auto w0 = std::chrono::steady_clock::now();
  const Replay p = loadReplay(a);
  const ilc::CompensationExport& c = p.c;
  for (const auto& w : p.warnings) std::cerr << "evaluate: warning: " << w << "\n";
  ilc::TrainerOptions opt = ilc::replayOptions(c);
  opt.keep_states = true;  // the replay files of the trials on the plant (bruce view)

  nlohmann::json j;
  j["command"] = "evaluate";
  j["version"] = kVersion;
  j["seed"] = a.seed;
  j["sensing"] = sensingJson(p.cfg);
  j["inputs"] = inputsJson(a, p);
  j["improvement_definition"] =
      "(peak_1 - peak) / (peak_1 - e_ss_1), CoM x error, peak_1 and e_ss_1 of the "
      "uncompensated trial with the same push (paper: 16.85 %)";

  EvaluateOutcome o;
  // The trials on each plant run together on up to --jobs rigs (ilc::evaluatePushes; every figure
  // bit-identical to one trial after another); the two trainers (each settles its plant) are
  // built side by side.
  opt.threads = a.jobs;
  const int jobs = a.jobs > 0 ? a.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const std::vector<ilc::PushRequest> random = randomPushRequests(a);
  // One unit per plant settled and per push evaluation (each the baseline, time-indexed and triggered).
  const double n_model = p.have_model ? 2.0 : 0.0;
  Progress progress("evaluate", n_model + 2.0 + static_cast<double>(random.size()), "");
  progress.update(0, "settling");
  scenario::SimConfig mcfg = p.cfg;
  if (p.have_model) {
    scenario::setPlant(mcfg, p.model_file);
    std::cout << "evaluate: replaying on the training model " << p.model_file << "\n";
  }
  std::cout << "evaluate: replaying on " << a.sim.plant << "\n" << std::flush;
  std::future<std::unique_ptr<ilc::Trainer>> model_trainer;
  if (p.have_model)
    model_trainer = std::async(jobs > 1 ? std::launch::async : std::launch::deferred,
                               [&mcfg, &opt] { return std::make_unique<ilc::Trainer>(mcfg, opt); });
  ilc::Trainer tt(p.cfg, opt);
  double done = 1;
  if (p.have_model) {  // on the training model (replayed from the export's plant file)
    const std::unique_ptr<ilc::Trainer> tm = model_trainer.get();
    progress.update(done += 1, "on the training model");
    o.model = ilc::evaluatePushes(*tm, c, {ilc::PushRequest{tm->prePush(), {}}}).front();
    j["model"] = pushJson(*o.model);
    j["model"]["plant"] = p.model_file;
    j["model"]["plant_hash"] = p.model_file_hash;
    done += 1;
  }
  progress.update(done, random.empty() ? "on the plant" : "on the plant and the random pushes");
  {
    std::vector<ilc::PushRequest> pushes{ilc::PushRequest{tt.prePush(), {}}};
    pushes.insert(pushes.end(), random.begin(), random.end());
    std::vector<ilc::PushEvaluation> ev = ilc::evaluatePushes(tt, c, pushes);
    o.truth = std::move(ev.front());
    o.random.assign(std::make_move_iterator(ev.begin() + 1), std::make_move_iterator(ev.end()));
  }
  done += 1 + static_cast<double>(random.size());
  const ilc::PushEvaluation& et = o.truth;
  j["truth"] = pushJson(et);
  j["training_reported_improvement"] = jsonNumber(c.training.value("improvement", std::nan("")));
  if (o.model)
    j["transfer_gap"] = {
        {"definition",
         "improvement on the training model minus improvement on the plant (percentage points / 100)"},
        {"time_indexed", jsonNumber(o.model->improvement_time - et.improvement_time)},
        {"triggered", jsonNumber(o.model->improvement_triggered - et.improvement_triggered)}};
  j["settling"] = {{"baseline_s", jsonNumber(et.baseline.settling)},
                   {"time_indexed_s", jsonNumber(et.time_indexed.settling)},
                   {"triggered_s", jsonNumber(et.triggered.settling)},
                   {"change_time_indexed_s", jsonNumber(et.time_indexed.settling - et.baseline.settling)},
                   {"change_triggered_s", jsonNumber(et.triggered.settling - et.baseline.settling)},
                   {"paper_change_s", -0.3}};
  if (a.random_push > 0) {
    o.random_summary = randomPushSummary(a, o.random);
    j["random_push"] = randomPushJson(a, *o.random_summary, o.random);
    if (!o.random_summary->pass) o.exit_code = 1;
  }
  // A fall under compensation is a failed evaluation whatever the improvement figures say.
  bool compensated_fell = et.time_indexed.fell || et.triggered.fell;
  for (const auto& e : o.random)
    compensated_fell = compensated_fell || e.time_indexed.fell || e.triggered.fell;
  if (compensated_fell) o.exit_code = 1;
  progress.update(done);
  progress.finish();
  j["warnings"] = p.warnings;
  j["wall_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();

  ensureDirectory(a.out);
  writeEvaluateStates(a.out, p.cfg, et);
  if (!o.random.empty()) writeFileAtomic(a.out + "/pushes.csv", pushesCsv(o.random));
  writeFileAtomic(a.out + "/figure.svg", renderSvg(evaluateFigure(a, o)));
  writeJsonAtomic(a.out + "/summary.json", j);
  printEvaluate(a, o, compensated_fell);
  return o;
}

Action addEvaluate(CLI::App& app) {
  auto args = std::make_shared<EvaluateRequest>();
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
  sub->add_option("--jobs,-j", args->jobs,
                  "trials run at a time (each on its own copy of the plant; 0: the hardware's threads); "
                  "the results do not depend on it")
      ->check(integerIn(0, 64))
      ->capture_default_str();
  sub->add_flag("--skip-model", args->skip_model, "do not replay on the training model (no transfer gap)");
  sub->footer(
      "Exit code: 0 done, 1 a compensated trial fell or the random-push retention is below --min-retention, "
      "2 "
      "bad input, 3 integration failure.");
  return [args] { return evaluateStage(*args).exit_code; };
}

namespace {
const CommandRegistrar kRegister{"evaluate", &addEvaluate};
}  // namespace

}  // namespace bruce::app
