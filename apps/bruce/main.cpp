// bruce: simulation-first control of articulated-soft humanoids (BRUCE).
// One binary, one subcommand per job; each writes a folder with summary.json and CSV files.
#include "bruce/common/error.hpp"
#include "bruce/model/simulation.hpp"
#include "bruce/version.hpp"
#include "commands.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <iostream>
#include <map>

int main(int argc, char** argv) {
  CLI::App app{"bruce: stiff-ODE simulation and control of the BRUCE articulated-soft humanoid"};
  app.set_version_flag("--version", bruce::kVersion);
  app.require_subcommand(1);
  std::map<CLI::App*, bruce::app::Action> actions;
  auto registry = bruce::app::commandRegistry();
  std::sort(registry.begin(), registry.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& entry : registry) {
    const std::size_t before = app.get_subcommands({}).size();
    bruce::app::Action a = entry.add(app);
    auto subs = app.get_subcommands({});
    if (subs.size() > before) actions[subs.back()] = a;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const bruce::InputError& e) {  // an option's value checked while parsing (sim_options)
    std::cerr << "bruce: error: " << e.what() << "\n";
    return 2;
  }
  try {
    for (auto& [sub, action] : actions)
      if (sub->parsed()) return action();
  } catch (const bruce::InputError& e) {
    std::cerr << "bruce: error: " << e.what() << "\n";
    return 2;
  } catch (const bruce::model::SimulationError& e) {
    std::cerr << "bruce: simulation failed: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "bruce: error: " << e.what() << "\n";
    return 2;
  }
  return 2;
}
