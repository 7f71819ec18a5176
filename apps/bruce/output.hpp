#pragma once
// Output helpers shared by the subcommands: atomic file writes (temporary name, then rename),
// so a failed run never leaves a half-written file.
#include "bruce/common/atomic_file.hpp"

#include <nlohmann/json.hpp>
#include <string>

namespace bruce::app {

void ensureDirectory(const std::string& dir);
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
