#pragma once
// Paths for tests: the bundled data, and the reference files in ../shared when present.
#include <sys/wait.h>

#include <unistd.h>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace bruce::test {

inline std::string source(const std::string& rel) { return std::string(BRUCE_SOURCE_DIR) + "/" + rel; }
inline std::string urdf() { return source("data/bruce/bruce.urdf"); }
inline std::string plantYaml() { return source("data/bruce/plant.yaml"); }
inline std::string standConfig() { return source("data/configs/stand_push.yaml"); }
/// ../shared/reference/bruce next to the checkout, or "" when absent.
/// A reference file of other people's data that the repository does not ship (the manufacturer's
/// URDF): BRUCE_REFERENCE_DIR/<file> when that variable is set, else a reference/bruce folder
/// beside an ancestor of the source folder (the workplace's layout); "" when absent.
inline std::string sharedReference(const std::string& file) {
  namespace fs = std::filesystem;
  if (const char* dir = std::getenv("BRUCE_REFERENCE_DIR")) {
    const fs::path cand = fs::path(dir) / file;
    return fs::exists(cand) ? cand.string() : std::string();
  }
  for (fs::path p = fs::path(BRUCE_SOURCE_DIR); !p.empty() && p != p.root_path(); p = p.parent_path()) {
    const fs::path cand = p.parent_path() / "shared" / "reference" / "bruce" / file;
    if (fs::exists(cand)) return cand.string();
  }
  return "";
}
/// A fresh temporary folder.
inline std::string tempDir(const std::string& tag) {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / ("bruce_test_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

/// Exit code and combined stdout + stderr of `bruce ARGS` (the CLI under test).
struct Result {
  int code = -1;
  std::string out;
};
inline Result run(const std::string& args) {
  const std::string cmd = std::string(BRUCE_BINARY_DIR) + "/bin/bruce " + args + " 2>&1";
  Result r;
  FILE* f = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (f && fgets(buf.data(), static_cast<int>(buf.size()), f)) r.out += buf.data();
  const int st = f ? pclose(f) : -1;
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace bruce::test
