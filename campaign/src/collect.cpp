// Every finished case's summary into one table (docs/campaigns.md, "The table").
// The table depends only on what the cases wrote and on the plan: rows in case order, columns in a
// fixed order (the case table's, the exit code, then the summary leaves sorted by name), numbers
// printed shortest-round-trip. Which order the cases ran in, on which machine, or how often one was
// re-submitted changes nothing.
#include "bruce/campaign/campaign.hpp"
#include "bruce/common/error.hpp"
#include "csv_field.hpp"

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace fs = std::filesystem;

namespace bruce::campaign {

namespace {

Cell cellOf(const nlohmann::json& v) {
  Cell c;
  c.present = true;
  if (v.is_boolean()) {
    c.numeric = true;
    c.number = v.get<bool>() ? 1 : 0;
    c.text = v.get<bool>() ? "1" : "0";
  } else if (v.is_number_integer()) {
    c.numeric = true;
    c.number = v.get<double>();
    c.text = v.dump();
  } else if (v.is_number()) {
    c.numeric = true;
    c.number = v.get<double>();
    c.text = fmt::format("{}", c.number);
  } else if (v.is_null()) {
    c.present = false;  // the command's "no value" (a NaN metric)
  } else {
    c.numeric = false;
    c.text = v.is_string() ? v.get<std::string>() : v.dump();
  }
  return c;
}

Cell textCell(const std::string& s) {
  Cell c;
  c.present = true;
  c.text = s;
  std::size_t used = 0;
  try {
    c.number = std::stod(s, &used);
    c.numeric = used == s.size() && std::isfinite(c.number);
  } catch (const std::exception&) {
    c.numeric = false;
  }
  return c;
}

void flatten(const nlohmann::json& j, const std::string& prefix, std::map<std::string, nlohmann::json>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (it.key().find("wall") != std::string::npos) continue;  // timings: not results
      flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    }
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) flatten(j[i], prefix + "." + std::to_string(i), out);
  } else {
    out[prefix] = j;
  }
}

// The unit a summary key carries by the project's naming (peak_com_error_m, impulse_Ns, ...).
std::string unitOfKey(const std::string& key) {
  static const std::vector<std::pair<std::string, std::string>> suffixes{
      {"_Ns", "N s"}, {"_Nm", "N m"}, {"_mm", "mm"}, {"_rad", "rad"}, {"_deg", "deg"}, {"_m", "m"},
      {"_s", "s"},    {"_N", "N"},    {"_J", "J"},   {"_W", "W"},     {"_Hz", "Hz"}};
  const std::string leaf = key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1);
  for (const auto& [suf, unit] : suffixes)
    if (leaf.size() > suf.size() && leaf.compare(leaf.size() - suf.size(), suf.size(), suf) == 0) return unit;
  return "";
}

void finishColumn(Column& c) {
  c.numeric = true;
  for (const auto& cell : c.cells)
    if (cell.present && !cell.numeric) c.numeric = false;
}

}  // namespace

Table collectTable(const std::string& dir, const Plan& p) {
  Table t;
  std::vector<std::map<std::string, nlohmann::json>> leaves;
  std::vector<int> exit_codes;
  for (const Case& k : p.cases) {
    const fs::path folder = fs::path(dir) / k.folder;
    const fs::path case_file = folder / "case.json";
    if (!fs::exists(case_file)) {
      t.missing.push_back(k.index);
      continue;
    }
    nlohmann::json cj, sj;
    try {
      std::ifstream in(case_file);
      cj = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(case_file.string(), "", std::string("malformed: ") + e.what());
    }
    const fs::path summary = folder / "summary.json";
    std::map<std::string, nlohmann::json> flat;
    if (fs::exists(summary)) {
      try {
        std::ifstream in(summary);
        sj = nlohmann::json::parse(in);
      } catch (const nlohmann::json::exception& e) {
        throw InputError(summary.string(), "", std::string("malformed: ") + e.what());
      }
      flatten(sj, "", flat);
    }
    t.rows.push_back(k.index);
    exit_codes.push_back(cj.at("exit_code").get<int>());
    leaves.push_back(std::move(flat));
  }
  const std::string src = fmt::format("campaign '{}' ({}, fingerprint {})", p.campaign.name, p.campaign.file,
                                      p.campaign.fingerprint);
  auto column = [&](std::string name, std::string unit, std::string prov) {
    Column c{std::move(name), std::move(unit), std::move(prov), true, {}};
    return c;
  };
  Column ci = column("case", "", "plan: the case index (cases.csv)");
  Column cs = column("seed", "", "plan: the case's seed, splitmix64 of the campaign seed and the index");
  Column cf = column("folder", "", "plan: the case's folder, relative to the campaign folder");
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const Case& k = p.cases[t.rows[r]];
    ci.cells.push_back(textCell(std::to_string(k.index)));
    cs.cells.push_back(textCell(std::to_string(k.seed)));
    cf.cells.push_back(textCell(k.folder));
    cf.cells.back().numeric = false;
  }
  t.columns = {ci, cs, cf};
  for (std::size_t a = 0; a < p.campaign.axes.size(); ++a) {
    const Axis& ax = p.campaign.axes[a];
    Column c = column(ax.name, ax.unit, fmt::format("axis --{} ({}) of {}", ax.name, ax.kind, src));
    for (std::size_t r = 0; r < t.rows.size(); ++r) c.cells.push_back(textCell(p.cases[t.rows[r]].values[a]));
    t.columns.push_back(std::move(c));
  }
  Column ce = column("exit_code", "",
                     fmt::format("case.json: the exit code of `bruce {}` (0 and 1 are results: 1 = a robot "
                                 "fell or a check failed; see the command's --help)",
                                 p.campaign.command));
  for (int e : exit_codes) ce.cells.push_back(textCell(std::to_string(e)));
  t.columns.push_back(std::move(ce));
  std::map<std::string, bool> keys;  // sorted union
  for (const auto& l : leaves)
    for (const auto& kv : l) keys[kv.first] = true;
  for (const auto& kv : keys) {
    Column c = column(
        "summary." + kv.first, unitOfKey(kv.first),
        fmt::format("summary.json of each case: {} (written by `bruce {}`)", kv.first, p.campaign.command));
    for (const auto& l : leaves) {
      auto it = l.find(kv.first);
      c.cells.push_back(it == l.end() ? Cell{} : cellOf(it->second));
    }
    t.columns.push_back(std::move(c));
  }
  for (auto& c : t.columns) finishColumn(c);
  return t;
}

std::string tableCsv(const Table& t) {
  std::ostringstream o;
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    const Column& col = t.columns[c];
    o << (c ? "," : "") << csvField(col.unit.empty() ? col.name : col.name + "[" + col.unit + "]");
  }
  o << '\n';
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      const Cell& cell = t.columns[c].cells[r];
      o << (c ? "," : "") << (cell.present ? csvField(cell.text) : "");
    }
    o << '\n';
  }
  return o.str();
}

std::string columnsCsv(const Table& t) {
  std::ostringstream o;
  o << "column,unit,type,provenance\n";
  for (const auto& c : t.columns)
    o << csvField(c.name) << ',' << csvField(c.unit) << ',' << (c.numeric ? "number" : "text") << ','
      << csvField(c.provenance) << '\n';
  return o.str();
}

std::vector<MapPoint> largestRecovered(const Plan& p, const Table& t) {
  std::vector<MapPoint> out;
  const MapSpec& m = p.campaign.map;
  if (!m.enabled()) return out;
  auto find = [&](const std::string& name) -> const Column* {
    for (const auto& c : t.columns)
      if (c.name == name) return &c;
    return nullptr;
  };
  const Column *cx = find(m.x), *cy = find(m.y), *ce = find("exit_code");
  const Column* cser = m.series.empty() ? nullptr : find(m.series);
  if (!cx || !cy || !ce || !cx->numeric || !cy->numeric) return out;
  // (series in axis order, x) -> (y, recovered)
  std::vector<std::string> series_order;
  if (cser)
    for (const auto& a : p.campaign.axes)
      if (a.name == m.series) series_order = a.values;
  if (series_order.empty()) series_order = {""};
  std::map<std::pair<std::size_t, double>, std::vector<std::pair<double, bool>>> groups;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const std::string s = cser ? cser->cells[r].text : "";
    const std::size_t si = static_cast<std::size_t>(std::find(series_order.begin(), series_order.end(), s) -
                                                    series_order.begin());
    const Cell& cell = cy->cells[r];
    groups[{si, cx->cells[r].number}].push_back(
        {cell.present ? cell.number : std::nan(""), ce->cells[r].text == "0"});
  }
  for (auto& [key, ys] : groups) {
    if (m.valueMap()) {  // the mean of the group's values (NaN cells left out)
      MapPoint pt;
      pt.series = series_order[std::min(key.first, series_order.size() - 1)];
      pt.x = key.second;
      pt.cases = ys.size();
      pt.first_failure = std::nan("");
      double sum = 0;
      std::size_t n = 0;
      for (const auto& [y, ok] : ys)
        if (std::isfinite(y)) sum += y, ++n;
      pt.largest_ok = n > 0 ? sum / static_cast<double>(n) : std::nan("");
      out.push_back(pt);
      continue;
    }
    std::sort(ys.begin(), ys.end());
    MapPoint pt;
    pt.series = series_order[std::min(key.first, series_order.size() - 1)];
    pt.x = key.second;
    pt.cases = ys.size();
    pt.largest_ok = std::nan("");
    pt.first_failure = std::nan("");
    for (const auto& [y, ok] : ys) {
      if (!ok) {
        pt.first_failure = y;
        break;
      }
      pt.largest_ok = y;
    }
    out.push_back(pt);
  }
  return out;
}

std::string mapCsv(const Plan& p, const std::vector<MapPoint>& m) {
  const MapSpec& s = p.campaign.map;
  auto unitOf = [&](const std::string& axis) {
    for (const auto& a : p.campaign.axes)
      if (a.name == axis && !a.unit.empty()) return "[" + a.unit + "]";
    return std::string();
  };
  std::ostringstream o;
  auto num = [](double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(); };
  if (s.valueMap()) {
    o << (s.series.empty() ? "series" : s.series) << ',' << s.x << unitOf(s.x) << ',' << s.y << ",cases\n";
    for (const auto& pt : m)
      o << csvField(pt.series) << ',' << num(pt.x) << ',' << num(pt.largest_ok) << ',' << pt.cases << '\n';
    return o.str();
  }
  o << (s.series.empty() ? "series" : s.series) << ',' << s.x << unitOf(s.x) << ",largest_recovered_" << s.y
    << unitOf(s.y) << ",first_failure_" << s.y << unitOf(s.y) << ",cases\n";
  for (const auto& pt : m)
    o << csvField(pt.series) << ',' << num(pt.x) << ',' << num(pt.largest_ok) << ',' << num(pt.first_failure)
      << ',' << pt.cases << '\n';
  return o.str();
}

}  // namespace bruce::campaign
