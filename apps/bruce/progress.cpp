#include "progress.hpp"

#include "output.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bruce::app {

namespace {
bool g_plain = false;
}

void setPlainProgress(bool on) { g_plain = on; }
bool plainProgress() { return g_plain; }

std::string formatDuration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 10) return fmt::format("{:.1f} s", s);
  if (s < 60) return fmt::format("{:.0f} s", s);
  const long t = std::lround(s);
  if (t < 3600) return fmt::format("{} min {:02d} s", t / 60, static_cast<int>(t % 60));
  return fmt::format("{} h {:02d} min", t / 3600, static_cast<int>((t % 3600) / 60));
}

Progress::Progress(std::string label, double total, std::string unit)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      tty_(stderrIsTerminal()),
      plain_(g_plain),
      start_(std::chrono::steady_clock::now()) {}

void Progress::update(double done, const std::string& what) {
  if ((!tty_ && !plain_) || !(total_ > 0)) return;
  const double f = std::clamp(done / total_, 0.0, 1.0);
  const int step = static_cast<int>(std::floor(10.0 * f + 1e-9));  // one line per 10 %
  if (step == last_step_) return;
  last_step_ = step;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::string amount = unit_.empty() ? fmt::format("{:g} of {:g}", done, total_)
                                     : fmt::format("{:.2f} of {:g} {}", done, total_, unit_);
  std::string left = f > 0 ? formatDuration(elapsed * (1 - f) / f) : "?";
  std::string line = fmt::format("{}: {:3.0f}% ({}{}{}), {} elapsed, {} left", label_, 100 * f, amount,
                                 what.empty() ? "" : ", ", what, formatDuration(elapsed), left);
  if (plain_) {
    std::fprintf(stderr, "%s\n", line.c_str());
  } else {
    std::fprintf(stderr, "\r%s   ", line.c_str());
    open_line_ = true;
  }
  std::fflush(stderr);
}

void Progress::finish() {
  if (open_line_) std::fprintf(stderr, "\n");
  open_line_ = false;
}

Progress::~Progress() { finish(); }

}  // namespace bruce::app
