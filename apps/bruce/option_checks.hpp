#pragma once
// CLI11 validators for the command-line values, so a bad value is refused while the command line is
// parsed (exit 2, the option named, nothing run or written) with the ranges the YAML readers use.
// CLI::Range alone lets NaN through (every comparison with NaN is false) and admits infinities.
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <string>

namespace bruce::app {

inline std::string optionNumber(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// A finite number in [lo, hi], or (lo, hi] when lo_open.
inline CLI::Validator finiteIn(double lo, double hi, bool lo_open = false) {
  const std::string range = (lo_open ? "(" : "[") + optionNumber(lo) + ", " + optionNumber(hi) + "]";
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        const char* b = s.c_str();
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(b, &end);
        if (s.empty() || end == b || *end != '\0') return "must be a number, got '" + s + "'";
        if (!std::isfinite(v) || errno == ERANGE) return "must be a finite number in " + range + ", got " + s;
        if (v > hi || v < lo || (lo_open && v == lo)) return "must be in " + range + ", got " + s;
        return {};
      },
      "FINITE in " + range);
}

/// A finite number in (0, hi].
inline CLI::Validator positiveAtMost(double hi) { return finiteIn(0, hi, true); }

/// A whole number in [lo, hi] (refuses "-1" for unsigned options, which CLI11 would wrap around).
inline CLI::Validator integerIn(long long lo, long long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        const char* b = s.c_str();
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(b, &end, 10);
        if (s.empty() || end == b || *end != '\0' || errno == ERANGE)
          return "must be a whole number, got '" + s + "'";
        if (v < lo || v > hi) return "must be in " + range + ", got " + s;
        return {};
      },
      "INT in " + range);
}

/// A plain file name (no folder part, not "." or ".."), so outputs stay inside --out.
inline CLI::Validator plainFileName() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        if (s.empty() || s == "." || s == ".." || s.find('/') != std::string::npos ||
            s.find('\0') != std::string::npos)
          return "must be a plain file name (no '/', not '.' or '..'), got '" + s + "'";
        return {};
      },
      "NAME");
}

}  // namespace bruce::app
