// bruce: simulation-first control of articulated-soft humanoids (BRUCE).
// One binary, one subcommand per job; each writes a folder with summary.json and CSV files.
#include "bruce/campaign/campaign.hpp"
#include "bruce/common/error.hpp"
#include "bruce/model/simulation.hpp"
#include "bruce/version.hpp"
#include "commands.hpp"
#include "output.hpp"
#include "progress.hpp"
#include "run_folder.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace {

// The whole command line; also what a campaign case's child process runs (campaign::setInProcessCommand).
int runCommandLine(int argc, char** argv) {
  CLI::App app{"bruce: stiff-ODE simulation and control of the BRUCE articulated-soft humanoid"};
  app.set_version_flag("--version", bruce::kVersion);
  app.require_subcommand(1);
  std::map<CLI::App*, bruce::app::Action> actions;
  bool overwrite = false;
  auto registry = bruce::app::commandRegistry();
  std::sort(registry.begin(), registry.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  // The registry's names, one a line (the CLI test iterates them; scripts may too).
  app.add_flag_callback(
      "--list-commands",
      [&registry] {
        for (const auto& entry : registry) std::cout << entry.name << "\n";
        throw CLI::Success();
      },
      "Print the name of every subcommand, one a line, and exit");
  for (const auto& entry : registry) {
    const std::size_t before = app.get_subcommands({}).size();
    bruce::app::Action a = entry.add(app);
    auto subs = app.get_subcommands({});
    if (subs.size() > before) actions[subs.back()] = a;
  }
  // Every command writing an --out folder gets --overwrite (bruce::app::prepareOutputFolder);
  // inspect's and view's --out are one file, replaced atomically.
  auto writesFolder = [](const CLI::App* sub) {
    return sub->get_name() != "inspect" && sub->get_name() != "view" &&
           sub->get_option_no_throw("--out") != nullptr;
  };
  for (auto& [sub, action] : actions)
    if (writesFolder(sub))
      sub->add_flag("--overwrite", overwrite, "clear a non-empty --out folder first (default: refuse it)");
  // --progress on every command: plain progress lines with the time left (apps/bruce/progress.hpp).
  bool plain_progress = false;
  for (auto& [sub, action] : actions)
    sub->add_flag("--progress", plain_progress,
                  "print plain progress lines with the time left on stderr (for batch logs)");
  try {
    app.parse(argc, argv);
    bruce::app::setPlainProgress(plain_progress);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const bruce::InputError& e) {  // an option's value checked while parsing (sim_options)
    std::cerr << "bruce: error: " << e.what() << "\n";
    return 2;
  }
  // The --out folder of the command that runs (empty when it writes none) and whether it existed:
  // a run that fails leaves no partial outputs behind (exit 2: nothing; exit 3: the failure's
  // summary.json only).
  std::string out_dir, command;
  bool out_existed = false;
  auto discardOutputs = [&] {
    if (!out_dir.empty()) bruce::app::clearOutputFolder(out_dir, !out_existed);
  };
  try {
    for (auto& [sub, action] : actions) {
      if (!sub->parsed()) continue;
      command = sub->get_name();
      if (const CLI::Option* out = sub->get_option_no_throw("--out"); writesFolder(sub) && out->count() > 0) {
        // Every other value on the command line, and every default, may name an input: --overwrite
        // must not delete it.
        std::vector<std::string> inputs;
        for (const CLI::Option* o : sub->get_options())
          if (o != out) {
            for (const std::string& v : o->results()) inputs.push_back(v);
            inputs.push_back(o->get_default_str());
          }
        bruce::app::prepareOutputFolder(out->as<std::string>(), overwrite, inputs);
        out_dir = out->as<std::string>();
        out_existed = std::filesystem::exists(out_dir);
      }
      const int rc = action();
      // The run finished (0 or a result, 1): its folder is complete once the manifest is written.
      if (!out_dir.empty() && (rc == 0 || rc == 1)) bruce::app::finishRunFolder(out_dir, command, rc);
      // 2: nothing stays; 3 (a run that started, e.g. verify's audited run): its summary.json only.
      if (!out_dir.empty() && rc == 2) discardOutputs();
      if (!out_dir.empty() && rc == 3) bruce::app::keepOnlySummary(out_dir);
      return rc;
    }
  } catch (const bruce::InputError& e) {
    std::cerr << "bruce: error: " << e.what() << "\n";
    discardOutputs();
    return 2;
  } catch (const bruce::model::SimulationError& e) {
    std::cerr << "bruce: simulation failed: " << e.what() << "\n";
    discardOutputs();
    if (!out_dir.empty())
      bruce::app::writeFailureSummary(out_dir, command, 3, bruce::app::integrationFailureJson(e));
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "bruce: error: " << e.what() << "\n";
    discardOutputs();
    return 2;
  }
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  // A campaign's cases (campaign run, verify --sweep, push --max-impulse) run this same function in a
  // forked child instead of exec'ing the binary again.
  bruce::campaign::setInProcessCommand(&runCommandLine);
  return runCommandLine(argc, argv);
}
