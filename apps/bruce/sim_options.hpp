#pragma once
// The simulation options every command that runs the control loop takes (simulate, push, record,
// train, evaluate, verify, pipeline): --config, --plant, --integrator, --rtol, --sensing,
// --sensing-seed. One function adds them
// and one applies them, validated by the same checks as the YAML (scenario/config.hpp), so a bad
// value exits 2 with one line naming the option. README.md, "Simulation options".
//
// Adding an option to the set: a field in SimOptions, one add_option in addSimOptions and one line in
// applySimOptions (with a check in scenario/ that the YAML loader calls too).
#include "bruce/scenario/config.hpp"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace bruce::app {

/// The overrides; a command sets its own defaults in the initialiser before addSimOptions (they
/// are what --help shows). Unset / empty = the run configuration's value.
struct SimOptions {
  std::string config = scenario::bundledConfig();  ///< run configuration (YAML)
  std::string plant;                               ///< simulated plant (YAML); "" = config's model.plant
  std::optional<std::string> integrator;           ///< integrator.type
  std::optional<double> rtol;                      ///< integrator.rtol
  std::optional<std::string> sensing;              ///< sensing.mode (oracle | robot)
  std::optional<unsigned long> sensing_seed;       ///< sensing.seed
};

/// The options that addSimOptions created (a command may reword a description or hide one).
struct SimOptionHandles {
  CLI::Option* config = nullptr;
  CLI::Option* plant = nullptr;
  CLI::Option* integrator = nullptr;
  CLI::Option* rtol = nullptr;
  CLI::Option* sensing = nullptr;
  CLI::Option* sensing_seed = nullptr;
};

/// Adds --config/-c, --plant, --integrator, --rtol, --sensing and --sensing-seed to `sub`, bound to
/// `o`. --integrator, --rtol and --sensing are checked while parsing (InputError, which main() reports as
/// exit 2), before any command runs.
SimOptionHandles addSimOptions(CLI::App* sub, SimOptions& o);

/// Applies the set overrides to `cfg` (a value the YAML would reject throws InputError naming the
/// option). The plant replaces cfg.plant only when o.plant is not empty.
void applySimOptions(const SimOptions& o, scenario::SimConfig& cfg);
/// The integrator overrides alone (commands whose loop is not built from a SimConfig).
void applySimOptions(const SimOptions& o, model::IntegratorOptions& io);

/// What summary.json says about the sensing of a run: {"mode": oracle | robot, "seed": the sensor
/// noises' seed, "params": the sensing.yaml read (robot only)}.
nlohmann::json sensingJson(const scenario::SimConfig& cfg);
/// The head of a loop command's summary.json: command, version, seed, sensing, and the inputs every
/// such run has (config and plant with their fingerprints, integrator, rtol); the command adds its
/// own keys to it (nlohmann::json objects keep their keys sorted, so the order of the additions
/// does not change the file).
nlohmann::json summaryHead(const std::string& command, const SimOptions& o, const scenario::SimConfig& cfg);

/// The set sensing overrides as arguments ("--sensing", mode, "--sensing-seed", n) for a command
/// that passes them on to the stages it runs (pipeline).
std::vector<std::string> sensingArgs(const SimOptions& o);
/// Every set option as arguments (--config always; the others when given): the command line of a
/// child run with the same simulation (verify --sweep's and push --max-impulse's cases).
std::vector<std::string> simOptionArgs(const SimOptions& o);

/// loadSimConfig(o.config) with the overrides applied.
scenario::SimConfig loadSimConfig(const SimOptions& o);

}  // namespace bruce::app
