// bruce pipeline: the whole CF-IL-CIC job on bundled data, one command:
//   1. identify  the elastic joints from a hanging log (bruce identify)
//   2. train     on the standing plant with those joints (bruce train --plant-elastic)
//   3. evaluate  the export on the truth plant, time-indexed, triggered and with random pushes
//                (bruce evaluate --random-push)
// and a summary table. Each stage is the subcommand itself, run in-process with the same
// arguments a user would type (printed), into DIR/identify, DIR/train, DIR/evaluate.
#include "bruce/common/error.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/scenario/config.hpp"
#include "bruce/version.hpp"
#include "commands.hpp"
#include "option_checks.hpp"
#include "output.hpp"
#include "run_folder.hpp"
#include "sim_options.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>

namespace bruce::app {

namespace {

struct PipelineArgs {
  std::string out;
  std::string log = dataPath("logs/hanging_multisine.csv");
  std::string standing = dataPath("bruce/plant.yaml");
  /// --plant (alias --truth): the plant to evaluate on; rtol: the documented ILC figures' (docs/ilc.md).
  SimOptions sim = {dataPath("configs/stand_push.yaml"), dataPath("bruce/plant.yaml"), {}, 1e-6};
  int iterations = 20;
  int random_push = 5;
  unsigned long long seed = 1;
};

/// Run `bruce ARGS` in this process (the same dispatch as main()); returns its exit code.
int runSubcommand(const std::vector<std::string>& args) {
  std::cout << "\n$ bruce";
  for (const auto& s : args) std::cout << ' ' << s;
  std::cout << "\n" << std::flush;
  CLI::App app{"bruce"};
  app.require_subcommand(1);
  std::map<CLI::App*, Action> actions;
  for (const auto& entry : commandRegistry()) {
    if (entry.name == "pipeline") continue;
    const std::size_t before = app.get_subcommands({}).size();
    Action a = entry.add(app);
    auto subs = app.get_subcommands({});
    if (subs.size() > before) actions[subs.back()] = a;
  }
  std::vector<std::string> rev(args.rbegin(), args.rend());
  app.parse(rev);  // a CLI::ParseError here is a bug in this file's arguments
  for (auto& [sub, action] : actions)
    if (sub->parsed()) {
      const int rc = action();
      // Each step's folder is a finished run folder of its own (run_folder.hpp).
      const auto out = std::find(args.begin(), args.end(), "--out");
      if ((rc == 0 || rc == 1) && out != args.end() && out + 1 != args.end())
        finishRunFolder(out[1], args[0], rc);
      return rc;
    }
  return 2;
}

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "missing after its stage ran");
  return nlohmann::json::parse(in);
}

double get(const nlohmann::json& j, const std::vector<std::string>& path) {
  const nlohmann::json* p = &j;
  for (const auto& k : path) {
    if (!p->is_object() || !p->contains(k)) return std::nan("");
    p = &(*p)[k];
  }
  return p->is_number() ? p->get<double>() : std::nan("");
}

std::string pct(double v) { return std::isfinite(v) ? fmt::format("{:.2f} %", 100 * v) : "n/a"; }
std::string sec(double v) { return std::isfinite(v) ? fmt::format("{:.3f} s", v) : "not settled"; }

int runPipeline(const PipelineArgs& a) {
  const auto w0 = std::chrono::steady_clock::now();
  auto since = [](std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  };
  if (a.iterations < 1) throw InputError("", "--iterations", "must be >= 1");
  if (a.random_push < 1) throw InputError("", "--random-push", "must be >= 1");
  // Bad input fails here, before any stage writes (each stage validates its own inputs again).
  if (!std::ifstream(a.log)) throw InputError(a.log, "", "cannot read the log");
  (void)loadSimConfig(a.sim);
  if (!model::loadPlantParams(a.standing).floating_base)
    throw InputError(a.standing, "floating_base", "is false: --standing must be the standing plant");
  if (!model::loadPlantParams(a.sim.plant).floating_base)
    throw InputError(a.sim.plant, "floating_base", "is false: --plant (--truth) must be a standing plant");
  const std::string d_id = a.out + "/identify", d_tr = a.out + "/train", d_ev = a.out + "/evaluate";

  auto t = std::chrono::steady_clock::now();
  const int c_id = runSubcommand({"identify", "--log", a.log, "--plant", a.standing, "--out", d_id});
  const double w_id = since(t);
  if (c_id == 2) return 2;  // (1: some parameter not identifiable; plant.yaml keeps the nominal value)

  t = std::chrono::steady_clock::now();
  std::vector<std::string> train = {"train",
                                    "--config",
                                    a.sim.config,
                                    "--plant",
                                    a.standing,
                                    "--plant-elastic",
                                    d_id + "/plant.yaml",
                                    "--iterations",
                                    std::to_string(a.iterations),
                                    "--out",
                                    d_tr};
  train.push_back("--rtol");
  train.push_back(fmt::format("{}", *a.sim.rtol));
  if (a.sim.integrator) {
    train.push_back("--integrator");
    train.push_back(*a.sim.integrator);
  }
  const int c_tr = runSubcommand(train);
  const double w_tr = since(t);

  t = std::chrono::steady_clock::now();
  std::vector<std::string> evaluate = {"evaluate",
                                       "--compensation",
                                       d_tr,
                                       "--plant",
                                       a.sim.plant,
                                       "--random-push",
                                       std::to_string(a.random_push),
                                       "--seed",
                                       std::to_string(a.seed),
                                       "--out",
                                       d_ev};
  if (a.sim.integrator) {
    evaluate.push_back("--integrator");
    evaluate.push_back(*a.sim.integrator);
  }
  const int c_ev = runSubcommand(evaluate);
  const double w_ev = since(t);

  const nlohmann::json id = readJson(d_id + "/report.json");
  const nlohmann::json tr = readJson(d_tr + "/summary.json");
  const nlohmann::json ev = readJson(d_ev + "/summary.json");
  nlohmann::json s;
  s["command"] = "pipeline";
  s["version"] = kVersion;
  s["seed"] = a.seed;
  s["inputs"] = {{"log", a.log},
                 {"log_fingerprint", fileFingerprint(a.log)},
                 {"standing_plant", a.standing},
                 {"truth_plant", a.sim.plant},
                 {"config", a.sim.config},
                 {"iterations", a.iterations},
                 {"random_push", a.random_push}};
  s["stages"] = {{"identify", {{"folder", d_id}, {"exit_code", c_id}, {"wall_s", w_id}}},
                 {"train", {{"folder", d_tr}, {"exit_code", c_tr}, {"wall_s", w_tr}}},
                 {"evaluate", {{"folder", d_ev}, {"exit_code", c_ev}, {"wall_s", w_ev}}}};
  nlohmann::json joints = nlohmann::json::array();
  std::string ks;
  if (id.contains("joints") && id["joints"].is_array())
    for (const auto& jj : id["joints"]) {
      std::string name = "?";
      if (jj.is_object())
        if (const auto it = jj.find("joint"); it != jj.end())
          if (const std::string d = it->dump(); d.size() >= 2 && d.front() == '"')
            name = d.substr(1, d.size() - 2);  // (get<std::string>() trips GCC 12's -Wnull-dereference here)
      const double K = get(jj, {"parameters", "stiffness", "value"});
      const double sK = get(jj, {"parameters", "stiffness", "sigma"});
      joints.push_back({{"joint", name}, {"stiffness", K}, {"sigma", sK}});
      ks += fmt::format("{}{} {}", ks.empty() ? "" : ", ", name,
                        std::isfinite(K) ? fmt::format("{:.2f}", K) : "n/i");
    }
  const double imp_model = get(ev, {"model", "improvement_time_indexed"});
  const double imp_truth = get(ev, {"truth", "improvement_time_indexed"});
  const double imp_trig = get(ev, {"truth", "improvement_triggered"});
  const double retention = get(ev, {"random_push", "retention"});
  s["result"] = {{"identified_stiffness", joints},
                 {"improvement_training_model", imp_model},
                 {"improvement_truth_time_indexed", imp_truth},
                 {"improvement_truth_triggered", imp_trig},
                 {"transfer_gap", get(ev, {"transfer_gap", "time_indexed"})},
                 {"settling_baseline_s", get(ev, {"settling", "baseline_s"})},
                 {"settling_time_indexed_s", get(ev, {"settling", "time_indexed_s"})},
                 {"random_push_retention", retention},
                 {"train_wall_s", get(tr, {"result", "wall_total_s"})},
                 {"wall_s", since(w0)}};
  writeJsonAtomic(a.out + "/summary.json", s);

  std::cout << "\npipeline: summary (" << a.out << "/summary.json)\n";
  std::cout << fmt::format("  {:<52} {}\n", "stage", "result");
  std::cout << fmt::format("  {:<52} K [N m/rad]: {} ({:.1f} s)\n", "identify " + a.log, ks, w_id);
  std::cout << fmt::format(
      "  {:<52} {} iterations run, best {}: improvement {} ({:.1f} s)\n", "train on the identified model",
      tr.contains("iterations") ? tr["iterations"].size() - 1 : 0, get(tr, {"result", "best_iteration"}),
      pct(get(tr, {"result", "improvement"})), w_tr);
  std::cout << fmt::format("  {:<52} {} time-indexed, {} triggered (paper 16.85 %)\n",
                           "evaluate on " + a.sim.plant, pct(imp_truth), pct(imp_trig));
  std::cout << fmt::format("  {:<52} {:.2f} points\n", "transfer gap (training model - truth)",
                           100 * get(ev, {"transfer_gap", "time_indexed"}));
  std::cout << fmt::format("  {:<52} {} -> {} (paper: about 0.3 s shorter)\n",
                           "settling time on the truth plant", sec(get(ev, {"settling", "baseline_s"})),
                           sec(get(ev, {"settling", "time_indexed_s"})));
  std::cout << fmt::format("  {:<52} {} of time-indexed ({} pushes, seed {}; required 80 %)\n",
                           "random-time pushes, trigger-activated", pct(retention), a.random_push, a.seed);
  std::cout << fmt::format("  {:<52} {:.1f} s\n", "wall", since(w0));
  std::cout << "  export: " << d_tr << "/compensation.csv + compensation.json\n";
  if (c_tr != 0 || c_ev != 0) return 1;
  return 0;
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
  sub->footer("Exit code: 0 done, 1 training diverged or the random-push check failed, 2 bad input.");
  return [args] { return runPipeline(*args); };
}

namespace {
const CommandRegistrar kRegister{"pipeline", &addPipeline};
}  // namespace

}  // namespace bruce::app
