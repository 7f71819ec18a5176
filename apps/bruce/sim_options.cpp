#include "sim_options.hpp"

#include "bruce/version.hpp"
#include "output.hpp"

#include <fmt/core.h>

namespace bruce::app {

SimOptionHandles addSimOptions(CLI::App* sub, SimOptions& o) {
  SimOptionHandles h;
  // -c is --config's short name unless the command gave it to another option (evaluate).
  h.config = sub->add_option(sub->get_option_no_throw("-c") ? "--config" : "--config,-c", o.config,
                             "run configuration (YAML)");
  if (!o.config.empty()) h.config->capture_default_str();
  h.plant = sub->add_option("--plant", o.plant, "simulated plant parameters (YAML), overriding the config's");
  if (!o.plant.empty()) h.plant->capture_default_str();
  std::string names;
  for (const auto& n : scenario::integratorNames()) names += (names.empty() ? "" : " | ") + n;
  h.integrator = sub->add_option_function<std::string>(
      "--integrator",
      [&o](const std::string& v) {
        model::IntegratorOptions check;
        scenario::setIntegrator(check, v, "", "--integrator");  // at parse time, before any output
        o.integrator = v;
      },
      names + (o.integrator ? " (default: " + *o.integrator + ")" : " (default: the config's)"));
  h.rtol = sub->add_option_function<double>(
      "--rtol",
      [&o](double v) {
        model::IntegratorOptions check;
        scenario::setRtol(check, v, "", "--rtol");
        o.rtol = v;
      },
      "integrator relative tolerance, in (0, 0.1]" +
          (o.rtol ? fmt::format(" (default: {:g})", *o.rtol) : std::string(" (default: the config's)")));
  h.sensing = sub->add_option_function<std::string>(
      "--sensing",
      [&o](const std::string& v) {
        scenario::SensingConfig check;
        scenario::setSensing(check, v, "", "--sensing");
        o.sensing = v;
      },
      "what the controller sees: oracle (the simulator's truth) | robot (sensors, state estimator, "
      "actuator model; docs/sensing.md)" +
          (o.sensing ? " (default: " + *o.sensing + ")" : std::string(" (default: the config's)")));
  h.sensing_seed = sub->add_option_function<unsigned long>(
      "--sensing-seed", [&o](unsigned long v) { o.sensing_seed = v; },
      "seed of the sensor noises under --sensing robot (default: the config's sensing.seed)");
  return h;
}

void applySimOptions(const SimOptions& o, model::IntegratorOptions& io) {
  if (o.integrator) scenario::setIntegrator(io, *o.integrator, "", "--integrator");
  if (o.rtol) scenario::setRtol(io, *o.rtol, "", "--rtol");
}

void applySimOptions(const SimOptions& o, scenario::SimConfig& cfg) {
  if (!o.plant.empty()) scenario::setPlant(cfg, o.plant);
  applySimOptions(o, cfg.integrator);
  if (o.sensing) scenario::setSensing(cfg.sensing, *o.sensing, "", "--sensing");
  if (o.sensing_seed) cfg.sensing.seed = *o.sensing_seed;
}

std::vector<std::string> sensingArgs(const SimOptions& o) {
  std::vector<std::string> v;
  if (o.sensing) v.insert(v.end(), {"--sensing", *o.sensing});
  if (o.sensing_seed) v.insert(v.end(), {"--sensing-seed", std::to_string(*o.sensing_seed)});
  return v;
}

std::vector<std::string> simOptionArgs(const SimOptions& o) {
  std::vector<std::string> v = {"--config", o.config};
  if (!o.plant.empty()) v.insert(v.end(), {"--plant", o.plant});
  if (o.integrator) v.insert(v.end(), {"--integrator", *o.integrator});
  if (o.rtol) v.insert(v.end(), {"--rtol", fmt::format("{}", *o.rtol)});  // shortest round trip
  const std::vector<std::string> s = sensingArgs(o);
  v.insert(v.end(), s.begin(), s.end());
  return v;
}

nlohmann::json sensingJson(const scenario::SimConfig& cfg) {
  nlohmann::json j = {{"mode", cfg.sensing.mode}, {"seed", cfg.sensing.seed}};
  if (cfg.sensing.robot()) j["params"] = cfg.sensing.params;
  return j;
}

nlohmann::json summaryHead(const std::string& command, const SimOptions& o, const scenario::SimConfig& cfg) {
  nlohmann::json j;
  j["command"] = command;
  j["version"] = kVersion;
  j["seed"] = cfg.seed;
  j["sensing"] = sensingJson(cfg);
  j["inputs"] = {{"config", o.config},
                 {"config_fingerprint", fileFingerprint(o.config)},
                 {"plant", cfg.plant},
                 {"plant_fingerprint", fileFingerprint(cfg.plant)},
                 {"integrator", model::toString(cfg.integrator.type)},
                 {"rtol", cfg.integrator.cvode.rtol}};
  return j;
}

scenario::SimConfig loadSimConfig(const SimOptions& o) {
  scenario::SimConfig cfg = scenario::loadSimConfig(o.config);
  applySimOptions(o, cfg);
  return cfg;
}

}  // namespace bruce::app
