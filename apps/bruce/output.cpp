#include "output.hpp"

#include "bruce/common/error.hpp"
#include "bruce/version.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace bruce::app {

namespace fs = std::filesystem;

void prepareOutputFolder(const std::string& out, bool overwrite, const std::vector<std::string>& inputs) {
  std::error_code ec;
  if (!fs::exists(out, ec)) return;
  if (!fs::is_directory(out, ec)) throw InputError(out, "--out", "exists and is not a folder");
  if (fs::is_empty(out, ec)) return;
  if (!overwrite)
    throw InputError(out, "--out",
                     "is not empty: give another folder, or --overwrite to clear it first (a re-run must not "
                     "leave stale files beside new ones)");
  // --overwrite clears the folder: never one that holds this command's inputs, the working
  // directory, or a git checkout.
  auto canonical = [&](const fs::path& p) {
    fs::path c = fs::weakly_canonical(p, ec).lexically_normal();
    return c.filename().empty() ? c.parent_path() : c;
  };
  const fs::path o = canonical(out);
  auto inside = [&](const fs::path& p) {
    const fs::path c = canonical(p);
    const auto mm = std::mismatch(o.begin(), o.end(), c.begin(), c.end());
    return mm.first == o.end();
  };
  for (const auto& in : inputs)
    if (!in.empty() && fs::exists(in, ec) && inside(in))
      throw InputError(out, "--out",
                       "holds the input " + in + ": --overwrite would delete it; give another folder");
  if (inside(fs::current_path(ec)) || fs::exists(o / ".git", ec))
    throw InputError(out, "--out",
                     "holds the working directory or a git checkout: --overwrite refuses to clear it");
  for (const auto& e : fs::directory_iterator(o, ec)) fs::remove_all(e.path(), ec);
  if (ec) throw InputError(out, "--out", "could not be cleared: " + ec.message());
}

void clearOutputFolder(const std::string& out, bool remove_folder) noexcept {
  std::error_code ec;
  if (!fs::is_directory(out, ec)) return;
  if (remove_folder) {
    fs::remove_all(out, ec);
    return;
  }
  for (const auto& e : fs::directory_iterator(out, ec)) fs::remove_all(e.path(), ec);
}

void writeFailureSummary(const std::string& out, const std::string& command, int exit_code,
                         const nlohmann::json& failure) noexcept {
  try {
    nlohmann::json j;
    j["command"] = command;
    j["version"] = kVersion;
    j["exit_code"] = exit_code;
    j["failure"] = failure;
    ensureDirectory(out);
    writeJsonAtomic(out + "/summary.json", j);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bruce: could not write %s/summary.json: %s\n", out.c_str(), e.what());
  }
}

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
