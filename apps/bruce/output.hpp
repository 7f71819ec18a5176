#pragma once
// Output helpers shared by the subcommands: atomic file writes (temporary name, then rename),
// so a failed run never leaves a half-written file.
#include "bruce/common/atomic_file.hpp"

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace bruce::app {

void ensureDirectory(const std::string& dir);
/// Before a command runs: an existing non-empty --out folder is refused (InputError naming --out)
/// unless `overwrite`, which clears it first - but never a folder holding one of `inputs` (the
/// command's own input files or folders), the working directory or a git checkout.
void prepareOutputFolder(const std::string& out, bool overwrite, const std::vector<std::string>& inputs);
/// After a failed run: remove what it wrote in `out` (the folder was empty or absent before it),
/// and the folder itself when `remove_folder`. Never throws.
void clearOutputFolder(const std::string& out, bool remove_folder) noexcept;
/// The summary.json a failed run leaves: command, version, exit code and the failure block (kind,
/// message and what else is known: run_folder.hpp's integrationFailureJson). Never throws (a
/// failure to write it is reported on stderr).
void writeFailureSummary(const std::string& out, const std::string& command, int exit_code,
                         const nlohmann::json& failure) noexcept;
using bruce::writeFileAtomic;  // bruce/common/atomic_file.hpp
void writeJsonAtomic(const std::string& path, const nlohmann::json& j);
/// SHA-256-free content fingerprint (FNV-1a 64) of a file, hex, for recording inputs.
std::string fileFingerprint(const std::string& path);
/// Whether stderr is a terminal (progress is shown only then).
bool stderrIsTerminal();

/// {"ticks": ..., "steps": ..., ...} from any counters struct with forEach(name, value).
template <class Counters>
nlohmann::json countersJson(const Counters& c) {
  nlohmann::json j;
  c.forEach([&](const char* name, long v) { j[name] = v; });
  return j;
}

}  // namespace bruce::app
