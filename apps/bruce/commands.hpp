#pragma once
// Subcommands register themselves: a file apps/bruce/cmd_NAME.cpp defines
//   static const bruce::app::CommandRegistrar reg{"NAME", &addName};
// and main() adds every registered command (sorted by name). Adding a command touches no other file.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace bruce::app {

/// The action to run when the subcommand is selected; returns the process exit code.
using Action = std::function<int()>;
using AddCommand = Action (*)(CLI::App& app);

struct CommandEntry {
  std::string name;
  AddCommand add;
};

inline std::vector<CommandEntry>& commandRegistry() {
  static std::vector<CommandEntry> r;
  return r;
}

struct CommandRegistrar {
  CommandRegistrar(const char* name, AddCommand add) { commandRegistry().push_back({name, add}); }
};

}  // namespace bruce::app
