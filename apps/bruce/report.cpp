#include "report.hpp"
#include "bruce/common/atomic_file.hpp"
#include "svg_plot.hpp"

#include "bruce/version.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace bruce::app {

namespace fs = std::filesystem;

namespace {

std::string readAll(const fs::path& p) { return bruce::readFile(p.string()); }

// Rows "key.path" -> value for every scalar (and short numeric array) of the summary.
void flatten(const nlohmann::json& j, const std::string& path,
             std::vector<std::pair<std::string, std::string>>& rows, int depth) {
  if (j.is_object() && depth < 6) {
    for (auto it = j.begin(); it != j.end(); ++it)
      flatten(it.value(), path.empty() ? it.key() : path + "." + it.key(), rows, depth + 1);
    return;
  }
  if (j.is_array()) {
    const bool short_numbers = j.size() <= 6 && std::all_of(j.begin(), j.end(), [](const nlohmann::json& e) {
                                 return e.is_primitive();
                               });
    if (short_numbers) {
      rows.emplace_back(path, j.dump());
    } else if (depth < 6 && j.size() <= 12) {
      for (std::size_t i = 0; i < j.size(); ++i)
        flatten(j[i], path + "[" + std::to_string(i) + "]", rows, depth + 1);
    } else {
      rows.emplace_back(path, "(" + std::to_string(j.size()) + " entries: see summary.json)");
    }
    return;
  }
  rows.emplace_back(path, j.is_string() ? j.get<std::string>() : j.dump());
}

}  // namespace

std::string runReportHtml(const std::string& dir, const std::string& command) {
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>bruce " << xmlEscape(command) << ": "
    << xmlEscape(fs::path(dir).filename().string())
    << "</title>\n<style>body{font-family:sans-serif;margin:16px}"
    << "table{border-collapse:collapse;font-size:13px}td{border-bottom:1px solid #ddd;padding:2px 8px}"
    << "td.k{color:#555}figure{margin:12px 0}</style></head><body>\n<h1>bruce " << xmlEscape(command)
    << "</h1>\n"
    << "<p>Run folder <code>" << xmlEscape(dir) << "</code>, bruce " << xmlEscape(kVersion)
    << ". The figures come first, then summary.json as a table.</p>\n";
  std::vector<fs::path> svgs;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file(ec) && e.path().extension() == ".svg") svgs.push_back(e.path());
  std::sort(svgs.begin(), svgs.end());
  for (const auto& p : svgs) {
    std::string svg = readAll(p);
    if (svg.rfind("<?xml", 0) == 0) svg = svg.substr(svg.find("?>") + 2);
    o << "<figure>" << svg << "<figcaption>" << xmlEscape(p.filename().string())
      << "</figcaption></figure>\n";
  }
  const fs::path summary = fs::path(dir) / "summary.json";
  if (fs::is_regular_file(summary, ec)) {
    std::vector<std::pair<std::string, std::string>> rows;
    try {
      flatten(nlohmann::json::parse(readAll(summary)), "", rows, 0);
    } catch (const std::exception& e) {
      rows.emplace_back("summary.json", std::string("unreadable: ") + e.what());
    }
    o << "<h2>summary.json</h2>\n<table>\n";
    for (const auto& [k, v] : rows)
      o << "<tr><td class=\"k\">" << xmlEscape(k) << "</td><td>" << xmlEscape(v) << "</td></tr>\n";
    o << "</table>\n";
  }
  o << "</body></html>\n";
  return o.str();
}

}  // namespace bruce::app
