#include "run_folder.hpp"
#include "bruce/common/atomic_file.hpp"

#include "bruce/common/error.hpp"
#include "bruce/version.hpp"
#include "output.hpp"
#include "report.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace bruce::app {

namespace fs = std::filesystem;

namespace {
nlohmann::json readJsonFile(const std::string& path) { return nlohmann::json::parse(bruce::readFile(path)); }
}  // namespace

void writeRunManifest(const std::string& out, const std::string& command, int exit_code) {
  std::error_code ec;
  std::vector<std::string> files;
  for (auto it = fs::recursive_directory_iterator(out, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const std::string rel = it->path().lexically_relative(out).generic_string();
    if (rel != kManifestName) files.push_back(rel);
  }
  if (ec) throw InputError(out, "--out", "cannot list the output folder: " + ec.message());
  std::sort(files.begin(), files.end());
  nlohmann::json j;
  j["command"] = command;
  j["version"] = kVersion;
  j["exit_code"] = exit_code;
  j["complete"] = true;
  j["files"] = files;
  writeJsonAtomic(out + "/" + kManifestName, j);
}

void finishRunFolder(const std::string& out, const std::string& command, int exit_code) {
  writeFileAtomic(out + "/report.html", runReportHtml(out, command));
  writeRunManifest(out, command, exit_code);
}

std::vector<std::string> requireCompleteRun(const std::string& dir, const std::string& option) {
  const std::string path = dir + "/" + kManifestName;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    std::string why = "is not a finished run folder (no manifest.json";
    if (fs::is_regular_file(dir + "/summary.json", ec)) {
      try {
        const nlohmann::json s = readJsonFile(dir + "/summary.json");
        const auto f = s.find("failure");
        if (f != s.end() && f->is_object()) {
          why += ": the run failed";
          const auto m = f->find("message");
          if (m != f->end() && m->is_string()) why += ", " + m->get<std::string>();
        }
      } catch (const std::exception&) {
      }
    } else {
      why += ": the run that wrote it was interrupted, or it is not a bruce output";
    }
    throw InputError(dir, option, why + ")");
  }
  std::vector<std::string> files;
  try {
    const nlohmann::json j = readJsonFile(path);
    const auto list = j.find("files");
    if (list == j.end() || !list->is_array()) throw std::runtime_error("no list 'files'");
    for (const auto& f : *list)
      if (f.is_string()) files.push_back(f.get<std::string>());
  } catch (const std::exception& e) {
    throw InputError(path, "files", std::string("unreadable manifest: ") + e.what());
  }
  for (const auto& f : files)
    if (!fs::is_regular_file(dir + "/" + f, ec))
      throw InputError(dir, option, "is incomplete: manifest.json lists " + f + ", which is missing");
  return files;
}

void keepOnlySummary(const std::string& out) noexcept {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out, ec))
    if (e.path().filename() != "summary.json") fs::remove_all(e.path(), ec);
}

nlohmann::json integrationFailureJson(const model::SimulationError& e) {
  nlohmann::json j = {{"kind", "integration"}, {"flag", e.flag()}, {"message", e.what()}};
  j["time_s"] = std::isfinite(e.time()) ? e.time() : -1.0;  // -1: not known
  j["integrator"] = e.integrator();
  return j;
}

nlohmann::json fallFailureJson(double time_s, const std::string& message) {
  return {{"kind", "fall"}, {"time_s", time_s}, {"message", message}};
}

}  // namespace bruce::app
