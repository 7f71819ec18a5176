#include "svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace bruce::app {

namespace {

const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                          "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};

/// "Nice" tick step for a range.
double niceStep(double range, int target) {
  if (!(range > 0)) return 1.0;
  const double raw = range / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double r = raw / mag;
  return mag * (r < 1.5 ? 1 : r < 3.5 ? 2 : r < 7.5 ? 5 : 10);
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return b;
}

/// Where a panel's plot area lies [px] and the data ranges it shows.
struct PanelFrame {
  int left, y_top, pw, ph;
  double x0, x1, y0, y1;
  double X(double x) const { return left + (x - x0) / (x1 - x0) * pw; }
  double Y(double y) const { return y_top + ph - (y - y0) / (y1 - y0) * ph; }
};

// The panel's grid lines and tick labels: about 5 on y, 8 on x.
void drawTicks(std::ostream& o, const PanelFrame& f) {
  const int left = f.left, pw = f.pw, y_top = f.y_top, ph = f.ph;
  const double x0 = f.x0, x1 = f.x1, y0 = f.y0, y1 = f.y1;
  auto X = [&](double x) { return f.X(x); };
  auto Y = [&](double y) { return f.Y(y); };
  const double ys = niceStep(y1 - y0, 5);
  for (double t = std::ceil(y0 / ys) * ys; t <= y1; t += ys) {
    o << "<line x1=\"" << left << "\" x2=\"" << left + pw << "\" y1=\"" << Y(t) << "\" y2=\"" << Y(t)
      << "\" stroke=\"#ddd\"/>\n<text x=\"" << left - 6 << "\" y=\"" << Y(t) + 4 << "\" text-anchor=\"end\">"
      << num(t) << "</text>\n";
  }
  const double xs = niceStep(x1 - x0, 8);
  for (double t = std::ceil(x0 / xs) * xs; t <= x1; t += xs) {
    o << "<line y1=\"" << y_top << "\" y2=\"" << y_top + ph << "\" x1=\"" << X(t) << "\" x2=\"" << X(t)
      << "\" stroke=\"#eee\"/>\n<text x=\"" << X(t) << "\" y=\"" << y_top + ph + 16
      << "\" text-anchor=\"middle\">" << num(t) << "</text>\n";
  }
}

// The series as one SVG path ("M x,y L x,y ..."), the pen lifted at every non-finite sample.
std::string seriesPath(const Series& s, const PanelFrame& f) {
  const int pw = f.pw;
  auto X = [&](double x) { return f.X(x); };
  auto Y = [&](double y) { return f.Y(y); };
  std::ostringstream path;
  bool pen = false;
  // At most ~2 points per pixel column: a series longer than that is cut into buckets of
  // `stride` samples and each bucket drawn by its smallest and its largest value, in their
  // order, so no peak is dropped (a NaN in a bucket breaks the line there).
  const std::size_t n = std::min(s.x.size(), s.y.size());
  const std::size_t stride = std::max<std::size_t>(1, n / static_cast<std::size_t>(pw));
  auto point = [&](std::size_t i) {
    path << (pen ? " L" : " M") << X(s.x[i]) << "," << Y(s.y[i]);
    pen = true;
  };
  if (n <= static_cast<std::size_t>(2 * pw)) {
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
        pen = false;
        continue;
      }
      point(i);
    }
  } else {
    for (std::size_t b = 0; b < n; b += stride) {
      const std::size_t e = std::min(n, b + stride);
      std::size_t lo = n, hi = n;
      for (std::size_t i = b; i < e; ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) {
          if (lo != n) point(std::min(lo, hi)), point(std::max(lo, hi));
          lo = hi = n;
          pen = false;
          continue;
        }
        if (lo == n || s.y[i] < s.y[lo]) lo = i;
        if (hi == n || s.y[i] > s.y[hi]) hi = i;
      }
      if (lo != n) {
        point(std::min(lo, hi));
        if (hi != lo) point(std::max(lo, hi));
      }
    }
  }
  return path.str();
}

}  // namespace

std::string xmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '&')
      o += "&amp;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

std::string renderSvg(const Figure& fig) {
  const int W = fig.width, left = 80, right = 170, top_title = 60, gap = 50, bottom = 50;
  const int H = top_title + static_cast<int>(fig.panels.size()) * (fig.panel_height + gap) + bottom - gap;
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
       "fill=\"white\"/>\n";
  o << "<text x=\"" << W / 2 << "\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">" << xmlEscape(fig.title)
    << "</text>\n";
  // Shared x range.
  double x0 = INFINITY, x1 = -INFINITY;
  auto xRange = [](const Panel& p, double& lo, double& hi) {
    for (const auto& s : p.series)
      for (double x : s.x)
        if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
  };
  for (const auto& p : fig.panels)
    if (p.x_label.empty()) xRange(p, x0, x1);
  if (!(x1 > x0)) x0 = 0, x1 = 1;
  const double shared_x0 = x0, shared_x1 = x1;
  const int pw = W - left - right;
  for (std::size_t pi = 0; pi < fig.panels.size(); ++pi) {
    const Panel& p = fig.panels[pi];
    x0 = shared_x0;
    x1 = shared_x1;
    if (!p.x_label.empty()) {
      x0 = INFINITY;
      x1 = -INFINITY;
      xRange(p, x0, x1);
      if (!(x1 > x0)) x0 = std::isfinite(x0) ? x0 - 0.5 : 0, x1 = x0 + 1;
    }
    const int y_top = top_title + static_cast<int>(pi) * (fig.panel_height + gap);
    const int ph = fig.panel_height;
    double y0 = INFINITY, y1 = -INFINITY;
    for (const auto& s : p.series)
      for (double y : s.y)
        if (std::isfinite(y)) y0 = std::min(y0, y), y1 = std::max(y1, y);
    if (!(y1 > y0)) {
      y0 = std::isfinite(y0) ? y0 - 1 : -1;
      y1 = y0 + 2;
    }
    const double pad = 0.05 * (y1 - y0);
    y0 -= pad;
    y1 += pad;
    const PanelFrame f{left, y_top, pw, ph, x0, x1, y0, y1};
    auto X = [&](double x) { return f.X(x); };
    o << "<rect x=\"" << left << "\" y=\"" << y_top << "\" width=\"" << pw << "\" height=\"" << ph
      << "\" fill=\"none\" stroke=\"#333\"/>\n";
    o << "<text x=\"" << left << "\" y=\"" << y_top - 8 << "\" font-size=\"13\">" << xmlEscape(p.title)
      << "</text>\n";
    drawTicks(o, f);
    // A panel's own x label, or the figure's under the last shared panel when a panel with its own
    // axis comes last (else the figure's goes at the bottom).
    const bool own_last = !fig.panels.back().x_label.empty();
    std::size_t last_shared = fig.panels.size();
    for (std::size_t k = 0; k < fig.panels.size(); ++k)
      if (fig.panels[k].x_label.empty()) last_shared = k;
    const std::string below =
        !p.x_label.empty() ? p.x_label : (own_last && pi == last_shared ? fig.x_label : std::string());
    if (!below.empty())
      o << "<text x=\"" << left + pw / 2 << "\" y=\"" << y_top + ph + 34 << "\" text-anchor=\"middle\">"
        << xmlEscape(below) << "</text>\n";
    if (p.x_label.empty())
      for (const Marker& m : fig.markers)
        if (m.x >= x0 && m.x <= x1)
          o << "<line x1=\"" << X(m.x) << "\" x2=\"" << X(m.x) << "\" y1=\"" << y_top << "\" y2=\""
            << y_top + ph << "\" stroke=\"#e08000\" stroke-dasharray=\"4,3\"/>\n<text x=\"" << X(m.x) + 3
            << "\" y=\"" << y_top + 12 << "\" fill=\"#e08000\">" << xmlEscape(m.label) << "</text>\n";
    o << "<text transform=\"translate(" << 18 << "," << y_top + ph / 2
      << ") rotate(-90)\" text-anchor=\"middle\">" << xmlEscape(p.y_label) << "</text>\n";
    for (std::size_t si = 0; si < p.series.size(); ++si) {
      const Series& s = p.series[si];
      const char* col = kColours[si % 8];
      const std::string path = seriesPath(s, f);
      o << "<path d=\"" << path << "\" fill=\"none\" stroke=\"" << col << "\" stroke-width=\""
        << (s.dashed ? "2" : "1.4") << "\"" << (s.dashed ? " stroke-dasharray=\"6,4\"" : "") << "/>\n";
      const int ly = y_top + 16 + static_cast<int>(si) * 18;
      o << "<line x1=\"" << left + pw + 12 << "\" x2=\"" << left + pw + 36 << "\" y1=\"" << ly - 4
        << "\" y2=\"" << ly - 4 << "\" stroke=\"" << col << "\" stroke-width=\"2\"/>\n<text x=\""
        << left + pw + 42 << "\" y=\"" << ly << "\">" << xmlEscape(s.label) << "</text>\n";
    }
  }
  if (fig.panels.empty() || fig.panels.back().x_label.empty())
    o << "<text x=\"" << left + pw / 2 << "\" y=\"" << H - 12 << "\" text-anchor=\"middle\">"
      << xmlEscape(fig.x_label) << "</text>\n";
  o << "</svg>\n";
  return o.str();
}

}  // namespace bruce::app
