#pragma once
// A recorded log as a table: named columns with units, one row per sample. Reading validates
// what identification relies on (docs/logs.md): a header naming every column as name[unit],
// numbers only, no NaN or inf (but missing cells where the options allow them), strictly increasing time, no
// gap beyond a tolerance. Every failure is one InputError naming the file, the column and the row.
#include "bruce/common/error.hpp"

#include <Eigen/Core>
#include <string>
#include <vector>

namespace bruce::identification {

struct LogTable {
  std::string source;
  std::vector<std::string> names;             ///< column names without units
  std::vector<std::string> units;             ///< units as written in the header
  Eigen::MatrixXd data;                       ///< rows x columns
  std::vector<std::string> comments;          ///< '#' lines before the header, without the '#'
  int column(const std::string& name) const;  ///< -1 if absent
};

struct LogReadOptions {
  std::string time_column = "time";
  double max_gap_factor = 5.0;  ///< a step longer than this times the median step is a gap
  /// Columns whose name starts with one of these may have missing cells (empty or "nan"), read
  /// as NaN: a stream logged at a lower rate or with dropped samples (docs/logs.md).
  std::vector<std::string> missing_allowed{};
};

LogTable readLogCsv(const std::string& path, const LogReadOptions& options = {});

}  // namespace bruce::identification
