// bruce pipeline: the whole CF-IL-CIC job on bundled data, one command:
//   1. identify  the elastic joints from a hanging log (bruce identify)
//   2. train     on the standing plant with those joints (bruce train --plant-elastic)
//   3. evaluate  the export on the truth plant, time-indexed, triggered and with random pushes
//                (bruce evaluate --random-push)
// and a summary table. Each stage is the subcommand's own stage function (stages.hpp), called
// in-process with the request the subcommand would build from its options, into DIR/identify,
// DIR/train, DIR/evaluate; the summary takes its figures from the stages' typed results.
#include "bruce/common/error.hpp"
#include "bruce/identification/recorder.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/version.hpp"
#include "commands.hpp"
#include "option_checks.hpp"
#include "output.hpp"
#include "pipeline_record.hpp"
#include "random_impulses.hpp"
#include "run_folder.hpp"
#include "sim_options.hpp"
#include "stages.hpp"
#include "train_errors.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iostream>
#include <thread>

namespace bruce::app {

namespace {

struct PipelineArgs {
  std::string out;
  std::string log = dataPath("logs/hanging_multisine.csv");
  std::string standing = scenario::bundledPlant();
  /// --plant (alias --truth): the plant to evaluate on; rtol 1e-5: the documented ILC figures'
  /// (docs/ilc.md "The trainer's tolerance": the same results as 1e-6 to 0.03 points, about 1.5x faster).
  SimOptions sim = {scenario::bundledConfig(), scenario::bundledPlant(), {}, 1e-5, {}, {}};
  int iterations = 20;
  int random_push = 5;
  unsigned long long seed = 1;
  ilc::TriggerRule trigger{0.0, 0};  ///< the training's export trigger (0: the sensing's default)
  int jobs = 0;  ///< threads of every stage (0: the hardware's); the results do not depend on it
  /// --record: the identification experiments recorded on the truth (pipeline_record.hpp), not --log.
  bool record = false;
  ExperimentsRequest experiments;  ///< --record-hanging, --record-standing, --record-seed
  std::string truth_config;        ///< --truth-config: evaluate's run configuration ("": the training's)
  bool hardware = false;           ///< --hardware: the above set for the hardware-like truth
  std::string backlash;            ///< identify's --backlash (empty: auto with --hardware, else off)
  int impulse_pushes = 0;          ///< --impulse-pushes: the fall check (random_impulses.hpp)
  /// --warmup: CF-CIC's run before the snapshot the pushes start from [s] (train's --warmup; the
  /// export records it and every replay repeats it). Negative: the trainer's 1 s, with --hardware
  /// kHardwareWarmup (docs/hardware_truth.md, "At rest before the push").
  double warmup = -1;
};

/// [s] --hardware's CF-CIC warm-up: under the IMU mounting error CF-CIC's hand-over from the joint
/// PD moves the CoM by about 4 mm over 15-20 s (its integral working off the estimate's bias), so
/// a push 1 s after the hand-over finds the robot drifting (docs/hardware_truth.md).
constexpr double kHardwareWarmup = 20.0;

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

/// [s] CPU time of the process so far, every thread's (the stages' profile under --record).
double cpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

/// Prints what the stage is and runs it, timed. A stage that finished (exit 0 or 1) leaves a
/// finished run folder of its own (run_folder.hpp), as the subcommand `command` would.
template <class Stage, class Request>
auto runStage(const std::string& what, const std::string& command, Stage stage, const Request& request,
              double& wall) {
  std::cout << "\npipeline: " << what << "\n" << std::flush;
  const auto t = std::chrono::steady_clock::now();
  auto outcome = stage(request);
  wall = since(t);
  if (outcome.exit_code == 0 || outcome.exit_code == 1)
    finishRunFolder(request.out, command, outcome.exit_code);
  return outcome;
}

/// trainStage with the trainer's exceptions turned into errors naming the options (train_errors.hpp).
TrainOutcome trainNamingOptions(const TrainRequest& r) {
  TrainOutcome o;
  withTrainOptionNames([&] {
    o = trainStage(r);
    return o.exit_code;
  });
  return o;
}

struct JointStiffness {
  std::string joint;
  double value = 0, sigma = 0;  ///< [N m/rad]; NaN when not identified
};

std::vector<JointStiffness> identifiedStiffness(const identification::IdentifyResult& r) {
  std::vector<JointStiffness> out;
  for (const identification::JointResult& jr : r.joints) {
    JointStiffness k{jr.joint, std::nan(""), std::nan("")};
    for (const identification::ParamEstimate& p : jr.params)
      if (p.name == "stiffness" && jr.fitted && p.identifiable) {
        k.value = p.value;
        k.sigma = p.sigma;
      }
    out.push_back(k);
  }
  return out;
}

/// The figures of the summary table, from the stages' results.
struct PipelineFigures {
  double imp_model = std::nan(""), imp_truth = 0, imp_trig = 0, transfer_gap = std::nan("");
  double settling_baseline = 0, settling_time_indexed = 0, retention = std::nan("");
};

PipelineFigures figuresOf(const EvaluateOutcome& ev) {
  PipelineFigures f;
  if (ev.model) {
    f.imp_model = ev.model->improvement_time;
    f.transfer_gap = ev.model->improvement_time - ev.truth.improvement_time;
  }
  f.imp_truth = ev.truth.improvement_time;
  f.imp_trig = ev.truth.improvement_triggered;
  f.settling_baseline = ev.truth.baseline.settling;
  f.settling_time_indexed = ev.truth.time_indexed.settling;
  if (ev.random_summary) f.retention = ev.random_summary->retention;
  return f;
}

/// The three stages' results, in order, each with its wall time [s].
struct PipelineRun {
  std::string d_rec, d_id, d_tr, d_ev;          ///< their folders
  ExperimentsOutcome rec;                       ///< --record only
  std::optional<ImpulseCheckOutcome> impulses;  ///< --impulse-pushes only
  double w_imp = 0;
  IdentifyOutcome id;
  TrainOutcome tr;
  EvaluateOutcome ev;
  double w_id = 0, w_tr = 0, w_ev = 0;
  double c_rec = 0, c_id = 0, c_tr = 0, c_ev = 0;  ///< CPU time [s] of each stage, every thread's
};

/// identify the log, train on the standing plant with the identified joints, evaluate on the truth.
PipelineRun runStages(const PipelineArgs& a) {
  PipelineRun p;
  p.d_id = a.out + "/identify";
  p.d_tr = a.out + "/train";
  p.d_ev = a.out + "/evaluate";
  IdentifyRequest ir;
  ir.logs = {a.log};
  if (a.record) {  // the experiments on the truth (its config's sensors), then identify from them
    p.d_rec = a.out + "/record";
    ExperimentsRequest xr = a.experiments;
    xr.truth = a.sim.plant;
    xr.config = a.truth_config.empty() ? a.sim.config : a.truth_config;
    xr.sensing = a.sim.sensing;
    xr.sensing_seed = a.sim.sensing_seed;
    xr.out = p.d_rec;
    const double c0 = cpuSeconds();
    p.rec = recordExperiments(xr);
    p.c_rec = cpuSeconds() - c0;
    finishRunFolder(p.d_rec, "record", p.rec.exit_code);
    ir.logs = p.rec.logs;
    ir.truth = a.sim.plant;
  }
  ir.plant = a.standing;
  ir.out = p.d_id;
  ir.backlash = !a.backlash.empty() ? a.backlash : a.hardware ? "auto" : "off";
  const int jobs = a.jobs > 0 ? a.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  ir.options.threads = jobs;
  // (exit 1: some parameter not identifiable; plant.yaml keeps the nominal value)
  double c0 = cpuSeconds();
  p.id = runStage("identify " + (a.record ? std::string("the recorded logs") : a.log), "identify",
                  identifyStage, ir, p.w_id);
  p.c_id = cpuSeconds() - c0;

  TrainRequest tq;
  tq.sim = {a.sim.config, a.standing, a.sim.integrator, a.sim.rtol, a.sim.sensing, a.sim.sensing_seed};
  tq.plant_elastic = p.id.plant_file;
  tq.trainer.iterations = a.iterations;
  if (a.warmup >= 0) tq.trainer.trial.warmup = a.warmup;
  tq.trigger = a.trigger;
  tq.trainer.threads = jobs;
  tq.out = p.d_tr;
  c0 = cpuSeconds();
  p.tr = runStage("train on the identified model", "train", trainNamingOptions, tq, p.w_tr);
  p.c_tr = cpuSeconds() - c0;

  EvaluateRequest eq;
  eq.compensation = p.d_tr;
  eq.sim.config = a.truth_config;
  eq.sim.plant = a.sim.plant;
  eq.sim.integrator = a.sim.integrator;
  eq.sim.sensing = a.sim.sensing;
  eq.sim.sensing_seed = a.sim.sensing_seed;
  eq.random_push = a.random_push;
  eq.seed = a.seed;
  eq.jobs = jobs;
  eq.out = p.d_ev;
  c0 = cpuSeconds();
  p.ev = runStage("evaluate on " + a.sim.plant, "evaluate", evaluateStage, eq, p.w_ev);
  p.c_ev = cpuSeconds() - c0;
  if (a.impulse_pushes > 0 && p.tr.exit_code == 0) {  // the fall check on the plant evaluate ran on
    std::cout << "\npipeline: " << a.impulse_pushes << " pushes of random impulse at random times on "
              << a.sim.plant << "\n";
    const auto t = std::chrono::steady_clock::now();
    const ilc::CompensationExport c = ilc::readCompensation(p.d_tr);
    ImpulseCheckRequest q;
    q.cfg = scenario::loadSimConfig(a.truth_config.empty() ? c.config : a.truth_config);
    q.cfg.integrator.cvode.rtol = c.rtol;
    applySimOptions(eq.sim, q.cfg);
    q.pushes = a.impulse_pushes;
    q.seed = a.seed;
    p.impulses = randomImpulses(q, c);
    p.w_imp = since(t);
  }
  return p;
}

nlohmann::json summaryJson(const PipelineArgs& a, const PipelineRun& p, const PipelineFigures& f,
                           double wall) {
  nlohmann::json s;
  s["command"] = "pipeline";
  s["version"] = kVersion;
  s["seed"] = a.seed;
  s["sensing"] = sensingJson(loadSimConfig(a.sim));
  s["inputs"] = {{"log", a.log},
                 {"log_fingerprint", fileFingerprint(a.log)},
                 {"standing_plant", a.standing},
                 {"truth_plant", a.sim.plant},
                 {"config", a.sim.config},
                 {"iterations", a.iterations},
                 {"random_push", a.random_push}};
  s["stages"] = {{"identify", {{"folder", p.d_id}, {"exit_code", p.id.exit_code}, {"wall_s", p.w_id}}},
                 {"train", {{"folder", p.d_tr}, {"exit_code", p.tr.exit_code}, {"wall_s", p.w_tr}}},
                 {"evaluate", {{"folder", p.d_ev}, {"exit_code", p.ev.exit_code}, {"wall_s", p.w_ev}}}};
  nlohmann::json joints = nlohmann::json::array();
  for (const JointStiffness& k : identifiedStiffness(p.id.result))
    joints.push_back({{"joint", k.joint}, {"stiffness", k.value}, {"sigma", k.sigma}});
  if (a.record || !a.truth_config.empty()) {  // the pipeline across a truth (absent by default)
    s["inputs"]["truth_config"] = a.truth_config;
    s["inputs"]["record"] = a.record;
    if (a.record) {
      const model::IntegratorOptions recorder = identification::RecordOptions{}.integrator;
      s["inputs"]["record_experiments"] = {
          {"hanging_s", a.experiments.hanging_s},
          {"standing_s", a.experiments.standing_s},
          {"seed", a.experiments.seed},
          {"integrator", a.experiments.integrator.value_or(model::toString(recorder.type))},
          {"rtol", a.experiments.rtol.value_or(recorder.cvode.rtol)}};
      s["stages"]["record"] = {
          {"folder", p.d_rec}, {"exit_code", p.rec.exit_code}, {"wall_s", p.rec.wall}, {"logs", p.rec.logs}};
      // the stages' CPU time beside their wall (the across-truth pipeline's profile; the nominal
      // summary keeps its keys)
      s["stages"]["record"]["cpu_s"] = p.c_rec;
      s["stages"]["identify"]["cpu_s"] = p.c_id;
      s["stages"]["train"]["cpu_s"] = p.c_tr;
      s["stages"]["evaluate"]["cpu_s"] = p.c_ev;
      s["identified_vs_truth"] = identifiedVsTruth(p.id.result, model::loadPlantParams(a.sim.plant));
    }
  }
  if (p.impulses) {
    ImpulseCheckRequest q;
    q.pushes = a.impulse_pushes;
    q.seed = a.seed;
    s["impulse_pushes"] = impulseCheckJson(q, *p.impulses);
    s["impulse_pushes"]["wall_s"] = p.w_imp;
  }
  s["result"] = {{"identified_stiffness", joints},
                 {"improvement_training_model", f.imp_model},
                 {"improvement_truth_time_indexed", f.imp_truth},
                 {"improvement_truth_triggered", f.imp_trig},
                 {"transfer_gap", f.transfer_gap},
                 {"settling_baseline_s", f.settling_baseline},
                 {"settling_time_indexed_s", f.settling_time_indexed},
                 {"random_push_retention", f.retention},
                 {"train_wall_s", p.tr.wall_total},
                 {"wall_s", wall}};
  return s;
}

void printSummary(const PipelineArgs& a, const PipelineRun& p, const PipelineFigures& f, double wall) {
  std::string ks;
  for (const JointStiffness& k : identifiedStiffness(p.id.result))
    ks += fmt::format("{}{} {}", ks.empty() ? "" : ", ", k.joint,
                      std::isfinite(k.value) ? fmt::format("{:.2f}", k.value) : "n/i");
  const ilc::TrainResult& r = p.tr.result;
  std::cout << "\npipeline: summary (" << a.out << "/summary.json)\n";
  std::cout << fmt::format("  {:<52} {}\n", "stage", "result");
  if (a.record) {
    std::cout << fmt::format("  {:<52} {} logs ({:.1f} s)\n", "record on " + a.sim.plant, p.rec.logs.size(),
                             p.rec.wall);
    std::cout << identifiedVsTruthText(identifiedVsTruth(p.id.result, model::loadPlantParams(a.sim.plant)));
  }
  std::cout << fmt::format("  {:<52} K [N m/rad]: {} ({:.1f} s)\n",
                           "identify " + (a.record ? std::string("the recorded logs") : a.log), ks, p.w_id);
  std::cout << fmt::format("  {:<52} {} iterations run, best {}: improvement {} ({:.1f} s)\n",
                           "train on the identified model", r.rows.size() - 1, r.best, percent(r.improvement),
                           p.w_tr);
  std::cout << fmt::format("  {:<52} {} time-indexed, {} triggered (paper 16.85 %)\n",
                           "evaluate on " + a.sim.plant, percent(f.imp_truth), percent(f.imp_trig));
  std::cout << fmt::format("  {:<52} {:.2f} points\n", "transfer gap (training model - truth)",
                           100 * f.transfer_gap);
  std::cout << fmt::format("  {:<52} {} -> {} (paper: about 0.3 s shorter)\n",
                           "settling time on the truth plant", secondsOrNotSettled(f.settling_baseline),
                           secondsOrNotSettled(f.settling_time_indexed));
  std::cout << fmt::format("  {:<52} {} of time-indexed ({} pushes, seed {}; required 80 %)\n",
                           "random-time pushes, trigger-activated", percent(f.retention), a.random_push,
                           a.seed);
  if (p.impulses)
    std::cout << fmt::format("  {:<52} falls {} compensated, {} without; mean improvement {}, worst {}\n",
                             fmt::format("{} pushes, 0.1-0.3 N s, random times", a.impulse_pushes),
                             p.impulses->falls_compensated, p.impulses->falls_baseline,
                             percent(p.impulses->mean_improvement_triggered),
                             percent(p.impulses->min_improvement_triggered));
  std::cout << fmt::format("  {:<52} {:.1f} s\n", "wall", wall);
  std::cout << "  export: " << p.d_tr << "/compensation.csv + compensation.json\n";
}

int runPipeline(const PipelineArgs& a) {
  const auto w0 = std::chrono::steady_clock::now();
  if (a.iterations < 1) throw InputError("", "--iterations", "must be >= 1");
  if (a.random_push < 1) throw InputError("", "--random-push", "must be >= 1");
  // Bad input fails here, before any stage writes (each stage validates its own inputs again).
  if (!std::ifstream(a.log)) throw InputError(a.log, "", "cannot read the log");
  (void)loadSimConfig(a.sim);
  if (!model::loadPlantParams(a.standing).floating_base)
    throw InputError(a.standing, "floating_base", "is false: --standing must be the standing plant");
  if (!model::loadPlantParams(a.sim.plant).floating_base)
    throw InputError(a.sim.plant, "floating_base", "is false: --plant (--truth) must be a standing plant");
  if (!a.truth_config.empty()) (void)scenario::loadSimConfig(a.truth_config);
  const PipelineRun p = runStages(a);
  const PipelineFigures f = figuresOf(p.ev);
  writeJsonAtomic(a.out + "/summary.json", summaryJson(a, p, f, since(w0)));
  printSummary(a, p, f, since(w0));
  const bool fell = p.impulses && p.impulses->falls_compensated > 0;
  return p.tr.exit_code != 0 || p.ev.exit_code != 0 || fell ? 1 : 0;
}

}  // namespace

Action addPipeline(CLI::App& app) {
  auto args = std::make_shared<PipelineArgs>();
  CLI::App* sub = app.add_subcommand(
      "pipeline", "Identify from a hanging log, train on the identified model, evaluate on the truth plant");
  sub->add_option("--out,-o", args->out, "output folder (identify/, train/, evaluate/, summary.json)")
      ->required();
  sub->add_option("--log", args->log, "identification log (docs/logs.md)")->capture_default_str();
  sub->add_option("--standing", args->standing, "standing plant the identified joints go onto")
      ->capture_default_str();
  const SimOptionHandles h = addSimOptions(sub, args->sim);
  h.plant->description("plant to evaluate on (the truth)");
  h.config->description("run configuration (push, integrator)");
  sub->add_option("--truth", args->sim.plant, "same as --plant");
  sub->add_option("--iterations,-n", args->iterations, "learning iterations")
      ->check(integerIn(0, 10000))
      ->capture_default_str();
  sub->add_option("--random-push", args->random_push, "random-time pushes in the hardware-like check")
      ->check(integerIn(0, 100000))
      ->capture_default_str();
  sub->add_option("--seed", args->seed, "seed of the random push times")
      ->check(integerIn(0, 1LL << 62))
      ->capture_default_str();
  sub->add_option("--trigger-threshold", args->trigger.threshold,
                  "as bruce train's: the player's trigger threshold [m/s] (default 0.006; under --sensing "
                  "robot 0.015)")
      ->check(positiveAtMost(10));
  sub->add_option(
         "--debounce", args->trigger.debounce,
         "as bruce train's: samples above the threshold to fire (default 1; under --sensing robot 2)")
      ->check(integerIn(1, 1000000));
  sub->add_option("--jobs,-j", args->jobs,
                  "threads of each stage: joints and friction laws fitted, estimation and evaluation trials "
                  "run at a time (0: the hardware's); the results do not depend on it")
      ->check(integerIn(0, 64))
      ->capture_default_str();
  sub->add_flag("--record", args->record,
                "record the identification experiments (hanging and standing, all leg joints) on the truth "
                "plant through the sensor model and identify from them instead of --log");
  sub->add_option("--record-hanging", args->experiments.hanging_s, "--record: hanging experiment [s]")
      ->check(positiveAtMost(600))
      ->capture_default_str();
  sub->add_option("--record-standing", args->experiments.standing_s,
                  "--record: standing experiment [s] (0: none)")
      ->check(finiteIn(0, 600))
      ->capture_default_str();
  sub->add_option("--record-seed", args->experiments.seed, "--record: excitation phases and log noise")
      ->check(integerIn(0, 1LL << 62))
      ->capture_default_str();
  addRecordIntegratorOptions(sub, args->experiments);
  sub->add_option("--impulse-pushes", args->impulse_pushes,
                  "fall check: N pushes of random impulse (0.1-0.3 N s) at random times on the truth, "
                  "each without compensation, time-indexed and triggered (seed --seed; 0: none)")
      ->check(integerIn(0, 10000))
      ->capture_default_str();
  CLI::Option* warmup =
      sub->add_option("--warmup", args->warmup,
                      "as bruce train's: CF-CIC's run before the pushes' snapshot [s] (default 1; with "
                      "--hardware 20: the robot at rest when pushed)")
          ->check(finiteIn(0, 3600));
  CLI::Option* truth_config =
      sub->add_option("--truth-config", args->truth_config,
                      "run configuration of the evaluation on the truth, e.g. its sensing (default: the "
                      "training's --config)");
  sub->add_flag("--hardware", args->hardware,
                "across the hardware-like truth (docs/hardware_truth.md): --record --truth "
                "data/bruce/plant_hardware.yaml --truth-config data/configs/stand_push_hardware.yaml "
                "--sensing robot --integrator ros34pw2 --rtol 1e-4 --record-integrator ros34pw2 "
                "--record-rtol 1e-4 --warmup 20, each unless "
                "given");
  sub->add_option(
      "--backlash", args->backlash,
      "identify's spring law: off, fit or auto (a dead band: backlash; default auto with --hardware, "
      "else off)");
  sub->footer(
      "Exit code: 0 done, 1 training diverged, the random-push check failed or a compensated "
      "--impulse-pushes trial fell, 2 bad input.");
  CLI::Option* plant = h.plant;
  CLI::Option* rtol = h.rtol;
  CLI::Option* truth = sub->get_option("--truth");
  return [args, plant, rtol, truth, truth_config, warmup] {
    if (args->hardware) {
      args->record = true;
      if (warmup->count() == 0) args->warmup = kHardwareWarmup;
      setHardwareIntegrators(args->sim, args->experiments, rtol->count() > 0);
      if (plant->count() == 0 && truth->count() == 0) args->sim.plant = hardwarePlant();
      if (truth_config->count() == 0) args->truth_config = hardwareConfig();
      if (!args->sim.sensing) args->sim.sensing = "robot";
    }
    return runPipeline(*args);
  };
}

namespace {
const CommandRegistrar kRegister{"pipeline", &addPipeline};
}  // namespace

}  // namespace bruce::app
