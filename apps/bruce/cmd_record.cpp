// bruce record: an identification log from the simulator through the sensor model
// (docs/logs.md), with the plant.yaml that made it beside it.
#include "bruce/common/error.hpp"
#include "bruce/identification/recorder.hpp"
#include "bruce/model/plant_params.hpp"
#include "bruce/version.hpp"
#include "commands.hpp"
#include "option_checks.hpp"
#include "output.hpp"
#include "progress.hpp"
#include "run_folder.hpp"
#include "sim_options.hpp"
#include "stages.hpp"

#include <fmt/core.h>

#include <cstdio>
#include <iostream>
#include <memory>

namespace bruce::app {

RecordOutcome recordStage(const RecordRequest& a) {
  namespace id = bruce::identification;
  id::RecordOptions o = a.options;
  if (a.experiment == "hanging")
    o.experiment = id::Experiment::Hanging;
  else if (a.experiment == "standing")
    o.experiment = id::Experiment::Standing;
  else
    throw InputError("", "--experiment", "must be hanging or standing, got '" + a.experiment + "'");
  if (!(o.duration > 0 && o.duration <= 600)) throw InputError("", "--duration", "must be in (0, 600] s");
  o.plant = a.sim.plant;
  o.config = a.sim.config;
  applySimOptions(a.sim, o.integrator);
  const scenario::SimConfig cfg = loadSimConfig(a.sim);
  o.sensing = cfg.sensing;  // the config's sensing, with --sensing / --sensing-seed
  o.link_columns = !a.no_link;
  if (a.f_max != 0) {
    if (!(a.f_max > o.excitation.f_min && a.f_max < 500.0))
      throw InputError("", "--f-max",
                       "must lie between the lowest excitation frequency and 500 Hz (Nyquist)");
    o.excitation.f_max = a.f_max;
  }
  o.excitation.amplitude =
      a.amplitude > 0 ? a.amplitude : (o.experiment == id::Experiment::Hanging ? 1.0 : 0.8);
  if (a.noise_free) {
    o.sensor.noise = false;
    o.sensor.quantise = false;
  }
  Progress progress("record", o.duration, "s");
  const id::Recording r = id::record(o, [&](double f) { progress.update(f * o.duration); });
  progress.finish();
  const std::string name = a.name.empty() ? a.experiment : a.name;
  ensureDirectory(a.out);
  const std::string log = a.out + "/" + name + ".csv";
  const std::string truth = a.out + "/" + name + ".truth.yaml";
  // The header names the truth file; written atomically like every output.
  writeFileAtomic(log,
                  "# truth: " + name + ".truth.yaml\n# version: " + std::string(kVersion) + "\n" + r.csv);
  model::savePlantParams(r.truth, truth);  // atomic
  nlohmann::json j = summaryHead("record", a.sim, cfg);
  j["seed"] = o.seed;  // the recording's: sensor noise and excitation phases
  j["inputs"].update({{"experiment", a.experiment},
                      {"duration_s", o.duration},
                      {"urdf", o.urdf},
                      {"joints", o.joints},
                      {"amplitude_Nm", o.excitation.amplitude},
                      {"f_max_Hz", o.excitation.f_max},
                      {"noise_free", a.noise_free},
                      {"link_columns", o.link_columns}});
  j["outputs"] = {{"log", name + ".csv"}, {"truth", name + ".truth.yaml"}};
  j["ticks"] = r.ticks;
  j["wall_time_s"] = r.wall_time;
  j["fell"] = r.fell;
  j["failure"] = r.fell ? fallFailureJson(r.fall_time,
                                          "the standing robot fell (scenario/run.hpp's fall rule); "
                                          "the log holds the whole record, fall included")
                        : nlohmann::json(nullptr);
  writeJsonAtomic(a.out + "/summary.json", j);
  std::cout << fmt::format("record: {} {:g} s (seed {}), {} ticks in {:.1f} s wall{}\n  -> {}, {}\n",
                           a.experiment, o.duration, o.seed, r.ticks, r.wall_time,
                           r.fell ? "; the robot FELL" : "", log, truth);
  return {r.fell ? 1 : 0, log, truth};
}

Action addRecord(CLI::App& app) {
  auto args = std::make_shared<RecordRequest>();
  CLI::App* sub = app.add_subcommand(
      "record",
      "Simulate an identification experiment and write a log (docs/logs.md) and its truth plant.yaml");
  sub->add_option("--experiment,-e", args->experiment,
                  "hanging (fixed base, multisine torques) | standing (joint PD + small multisine)")
      ->capture_default_str();
  sub->add_option("--out,-o", args->out, "output folder")->required();
  sub->add_option("--name", args->name, "file stem (default: the experiment)")->check(plainFileName());
  sub->add_option("--duration", args->options.duration, "recorded time [s]")
      ->check(positiveAtMost(600))
      ->capture_default_str();
  sub->add_option("--seed", args->options.seed, "sensor noise and excitation phases")
      ->check(integerIn(0, 1LL << 62))
      ->capture_default_str();
  sub->add_option("--amplitude", args->amplitude,
                  "multisine peak per joint [N m] (default 1.0 hanging, 0.8 standing)")
      ->check(positiveAtMost(100));
  sub->add_option("--f-max", args->f_max, "highest multisine frequency [Hz] (default 80)")
      ->check(positiveAtMost(500));
  sub->add_option("--joint", args->options.joints,
                  "log (and excite) only this joint; repeatable (default: all leg joints)");
  // --help shows the recorder's integrator (unset, the request keeps it).
  args->sim.integrator = model::toString(args->options.integrator.type);
  args->sim.rtol = args->options.integrator.cvode.rtol;
  const SimOptionHandles h = addSimOptions(sub, args->sim);
  h.plant->description("truth plant parameters (YAML)");
  h.config->description("standing: run configuration (stance, PD gains)");
  sub->add_option("--urdf", args->options.urdf, "URDF")->capture_default_str();
  sub->add_flag("--noise-free", args->noise_free,
                "no sensor noise and no quantisation (the on-board filter stays)");
  sub->add_option("--digits", args->options.digits,
                  "significant digits in the CSV (7 keeps sample logs small)")
      ->check(integerIn(3, 17))
      ->capture_default_str();
  sub->add_flag("--no-link", args->no_link, "omit the link-side columns (as BRUCE itself logs)");
  sub->footer("Exit code: 0 ok, 1 the standing robot fell, 2 bad input, 3 integration failure.");
  return [args] { return recordStage(*args).exit_code; };
}

namespace {
const CommandRegistrar kRegister{"record", &addRecord};
}  // namespace

}  // namespace bruce::app
