#pragma once
// A command's own sweep run as a campaign (docs/campaigns.md, "Sweeps of the commands"): verify
// --sweep's cases and push --max-impulse's bisection probes are cases of a plan in a sub-folder of
// the run's output, each run by the campaign's runner (campaign/src/run.cpp: a child process of this
// binary into a staging folder, renamed into place when it finished), so they are the same cases a
// Slurm array or `bruce campaign run --local` would run, and `bruce campaign collect` tabulates them.
#include "bruce/campaign/campaign.hpp"

#include <functional>
#include <string>
#include <vector>

namespace bruce::app {

/// One case: its value on each axis (the table's columns) and its command line after the program
/// name, without --out.
struct CommandCase {
  std::vector<std::string> values;
  std::vector<std::string> args;
};

/// The plan of a command's own sweep: `name` (recorded in the table), the command, the axes, the
/// exit codes that are results (the command's "fell" or "integration failure" is a point of the
/// sweep).
struct CommandSweep {
  std::string name, command;
  std::vector<campaign::Axis> axes;
  std::vector<int> outcome_exit_codes = {0, 1};
};

/// Plans `cases` into DIR (which must be absent or empty), runs every case on `jobs` local cores
/// through campaign::runLocal and returns each case's folder (DIR/cases/cNNNN). `done` (may be empty)
/// is called after each case. A case that crashed or met bad input throws std::runtime_error naming it
/// and its log.
std::vector<std::string> runCommandCases(const std::string& dir, const CommandSweep& sweep,
                                         const std::vector<CommandCase>& cases, int jobs,
                                         const std::function<void(std::size_t, double)>& done);

/// A plan whose cases are added one at a time, each run before the next is chosen (a bisection):
/// every add() rewrites DIR/plan.json and runs the new case through campaign::runCase.
class SequentialCases {
 public:
  SequentialCases(std::string dir, const CommandSweep& sweep);
  /// Runs the case; returns its folder and sets `exit_code` to the command's exit code.
  std::string run(const CommandCase& c, int& exit_code);
  std::size_t size() const { return plan_.cases.size(); }

 private:
  std::string dir_, exe_;
  campaign::Plan plan_;
};

/// Shortest round-trip text of a number (what a command line should carry to reproduce it exactly).
std::string exactNumber(double v);

}  // namespace bruce::app
