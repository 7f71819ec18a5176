#pragma once
// A run folder is written as a unit: the command writes its files into --out (each one atomically,
// output.hpp), and main() writes manifest.json LAST, only when the command finished (exit 0 or 1).
// A reader of a run folder (bruce view, evaluate --compensation) requires the manifest, so a folder
// that an interrupted run (killed, out of memory, power loss) left behind is refused instead of read
// half-written. A command that fails with an error (exit 2 or 3) removes what it wrote (main(),
// clearOutputFolder); one that started and failed (exit 3) leaves summary.json with the failure and
// no manifest. docs/outputs.md says why a manifest rather than a staged folder.
#include "bruce/model/simulation.hpp"

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace bruce::app {

/// The manifest's file name inside a run folder.
inline constexpr const char* kManifestName = "manifest.json";

/// A finished run (exit 0 or 1): writes report.html (report.hpp), then the manifest.
void finishRunFolder(const std::string& out, const std::string& command, int exit_code);

/// Writes `out`/manifest.json: the command, version, exit code and every file below `out` (sorted,
/// relative paths; the manifest itself excluded). Throws bruce::InputError when it cannot.
void writeRunManifest(const std::string& out, const std::string& command, int exit_code);

/// The files a manifest lists; throws InputError(dir, option, ...) when `dir` has no manifest (an
/// interrupted or failed run: its summary.json, if any, says which) or a listed file is missing.
std::vector<std::string> requireCompleteRun(const std::string& dir, const std::string& option);

/// Removes every file below `out` but summary.json (a run that failed after it started). Never throws.
void keepOnlySummary(const std::string& out) noexcept;

/// The "failure" block of a failed run's summary.json: kind "integration", the simulated time, the
/// integrator and its flag, the message.
nlohmann::json integrationFailureJson(const model::SimulationError& e);

/// The "failure" block of a run in which the robot fell (exit 1): kind "fall", the time, a message.
nlohmann::json fallFailureJson(double time_s, const std::string& message);

}  // namespace bruce::app
