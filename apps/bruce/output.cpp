#include "output.hpp"

#include "bruce/common/error.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace bruce::app {

namespace fs = std::filesystem;

void ensureDirectory(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) throw InputError(dir, "", "cannot create the output folder");
}

void writeJsonAtomic(const std::string& path, const nlohmann::json& j) {
  writeFileAtomic(path, j.dump(2) + "\n");
}

std::string fileFingerprint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  unsigned long long h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016llx", h);
  return buf;
}

bool stderrIsTerminal() { return ::isatty(2) != 0; }

}  // namespace bruce::app
