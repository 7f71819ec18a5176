#pragma once
#include <CLI/CLI.hpp>
#include <functional>

namespace bruce::app {

/// Each subcommand registers itself and returns the action to run when selected.
using Action = std::function<int()>;
Action addSimulate(CLI::App& app);
Action addInspect(CLI::App& app);

}  // namespace bruce::app
