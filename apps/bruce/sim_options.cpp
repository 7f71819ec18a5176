#include "sim_options.hpp"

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
  return h;
}

void applySimOptions(const SimOptions& o, model::IntegratorOptions& io) {
  if (o.integrator) scenario::setIntegrator(io, *o.integrator, "", "--integrator");
  if (o.rtol) scenario::setRtol(io, *o.rtol, "", "--rtol");
}

void applySimOptions(const SimOptions& o, scenario::SimConfig& cfg) {
  if (!o.plant.empty()) scenario::setPlant(cfg, o.plant);
  applySimOptions(o, cfg.integrator);
}

scenario::SimConfig loadSimConfig(const SimOptions& o) {
  scenario::SimConfig cfg = scenario::loadSimConfig(o.config);
  applySimOptions(o, cfg);
  return cfg;
}

}  // namespace bruce::app
