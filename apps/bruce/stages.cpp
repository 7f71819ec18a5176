#include "stages.hpp"

#include <fmt/core.h>

#include <cmath>

namespace bruce::app {

nlohmann::json jsonNumber(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string percent(double v) { return std::isfinite(v) ? fmt::format("{:.2f} %", 100 * v) : "n/a"; }

std::string secondsOrNotSettled(double v) {
  return std::isfinite(v) ? fmt::format("{:.3f} s", v) : "not settled";
}

}  // namespace bruce::app
