#include "bruce/identification/log_table.hpp"

#include "bruce/common/input_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace bruce::identification {

int LogTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

static std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) {
    cell.erase(0, cell.find_first_not_of(" \t\r"));
    cell.erase(cell.find_last_not_of(" \t\r") + 1);
    out.push_back(cell);
  }
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

LogTable readLogCsv(const std::string& path, const LogReadOptions& opt) {
  refuseFolder(path, "the log");
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the log");
  LogTable t;
  t.source = path;
  std::string line;
  long lineno = 0;
  do {
    if (!std::getline(in, line)) throw InputError(path, "", "is empty (no header line)");
    chompCr(line);
    if (lineno == 0) stripUtf8Bom(line);
    ++lineno;
    if (!line.empty() && line[0] == '#') t.comments.push_back(line.substr(1));
  } while (line.empty() || line[0] == '#');
  for (const std::string& h : splitCsv(line)) {
    const auto a = h.find('['), b = h.rfind(']');
    if (a == std::string::npos || b == std::string::npos || b < a || b != h.size() - 1)
      throw InputError(path, h, "header cell must be name[unit], e.g. time[s]");
    t.names.push_back(h.substr(0, a));
    t.units.push_back(h.substr(a + 1, b - a - 1));
  }
  const int tc = t.column(opt.time_column);
  if (tc < 0) throw InputError(path, opt.time_column, "required column is missing");
  if (t.units[static_cast<std::size_t>(tc)] != "s")
    throw InputError(path, opt.time_column,
                     "unit must be s, got '" + t.units[static_cast<std::size_t>(tc)] + "'");
  std::vector<double> values;
  long rows = 0;
  const std::size_t nc = t.names.size();
  std::vector<bool> may_miss(nc, false);
  for (std::size_t c = 0; c < nc; ++c)
    for (const std::string& p : opt.missing_allowed)
      if (t.names[c].compare(0, p.size(), p) == 0) may_miss[c] = true;
  while (std::getline(in, line)) {
    chompCr(line);
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    const auto cells = splitCsv(line);
    if (cells.size() != nc)
      throw InputError(
          path, "line " + std::to_string(lineno),
          "has " + std::to_string(cells.size()) + " cells, the header has " + std::to_string(nc));
    for (std::size_t c = 0; c < nc; ++c) {
      if (may_miss[c] && (cells[c].empty() || cells[c] == "nan" || cells[c] == "NaN")) {
        values.push_back(std::nan(""));
        continue;
      }
      const char* s = cells[c].c_str();
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(s, &end);
      if (cells[c].empty() || end == s || *end != '\0')
        throw InputError(path, t.names[c],
                         "row " + std::to_string(rows + 1) + " (line " + std::to_string(lineno) +
                             "): not a number: '" + cells[c] + "'");
      if (!std::isfinite(v))
        throw InputError(path, t.names[c],
                         "row " + std::to_string(rows + 1) + " (line " + std::to_string(lineno) +
                             "): " + cells[c] + " is not finite");
      values.push_back(v);
    }
    ++rows;
  }
  if (rows < 2) throw InputError(path, "", "has fewer than two samples");
  t.data = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      values.data(), rows, static_cast<Eigen::Index>(nc));
  std::vector<double> steps;
  for (long r = 1; r < rows; ++r) {
    const double dt = t.data(r, tc) - t.data(r - 1, tc);
    if (!(dt > 0))
      throw InputError(path, opt.time_column, "row " + std::to_string(r + 1) + ": time does not increase");
    steps.push_back(dt);
  }
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
  const double median = sorted[sorted.size() / 2];
  for (std::size_t r = 0; r < steps.size(); ++r)
    if (steps[r] > opt.max_gap_factor * median)
      throw InputError(path, opt.time_column,
                       "row " + std::to_string(r + 2) + ": gap of " + std::to_string(steps[r]) +
                           " s (median step " + std::to_string(median) + " s)");
  return t;
}

}  // namespace bruce::identification
