#include "bruce/common/data_paths.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <system_error>

// Set by common/CMakeLists.txt for this file only.
#ifndef BRUCE_DATA_FROM_BINDIR
#define BRUCE_DATA_FROM_BINDIR "../share/bruce"
#endif
#ifndef BRUCE_SOURCE_DATA_DIR
#define BRUCE_SOURCE_DATA_DIR ""
#endif
#ifndef BRUCE_BUILD_DIR
#define BRUCE_BUILD_DIR ""
#endif
#ifndef BRUCE_PREFIX_DATA_DIR
#define BRUCE_PREFIX_DATA_DIR ""
#endif

namespace bruce {

namespace fs = std::filesystem;

namespace {

struct Root {
  fs::path dir;
  const char* source;
};

fs::path executablePath() {
  std::error_code ec;
  fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : p;
}

bool isDataRoot(const fs::path& d) {
  std::error_code ec;
  return !d.empty() && fs::is_directory(d / "bruce", ec) && fs::is_directory(d / "configs", ec);
}

// Whether `p` lies below `dir` (both made canonical where they exist).
bool below(const fs::path& p, const fs::path& dir) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(p, ec), b = fs::weakly_canonical(dir, ec);
  if (b.empty()) return false;
  const auto mm = std::mismatch(b.begin(), b.end(), a.begin(), a.end());
  return mm.first == b.end();
}

Root findRoot() {
  if (const char* env = std::getenv("BRUCE_DATA_DIR"); env != nullptr && *env != '\0')
    return {fs::path(env), "BRUCE_DATA_DIR"};
  const fs::path exe = executablePath();
  if (!exe.empty()) {
    const fs::path installed = (exe.parent_path() / BRUCE_DATA_FROM_BINDIR).lexically_normal();
    if (isDataRoot(installed)) return {installed, "installed"};
    const std::string build = BRUCE_BUILD_DIR;
    if (!build.empty() && below(exe, build) && isDataRoot(BRUCE_SOURCE_DATA_DIR))
      return {fs::path(BRUCE_SOURCE_DATA_DIR), "build tree"};
  }
  if (isDataRoot(BRUCE_PREFIX_DATA_DIR)) return {fs::path(BRUCE_PREFIX_DATA_DIR), "install prefix"};
  return {fs::path("data"), "current directory"};
}

const Root& root() {
  static const Root r = findRoot();
  return r;
}

}  // namespace

std::string dataRoot() { return root().dir.string(); }

std::string dataRootSource() { return root().source; }

std::string dataPath(const std::string& relative) {
  fs::path p = root().dir / relative;
  if (!p.is_absolute()) return p.lexically_normal().string();
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  if (!ec) {
    const fs::path canon = fs::weakly_canonical(p, ec);
    if (!ec && below(canon, cwd)) return canon.lexically_relative(fs::weakly_canonical(cwd, ec)).string();
  }
  return p.lexically_normal().string();
}

}  // namespace bruce
