#include "bruce/control/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

namespace bruce::control {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
std::size_t firstFrom(const std::vector<double>& t, double t_from) {
  return static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), t_from) - t.begin());
}
double cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}
double segmentDistance(const Eigen::Vector2d& x, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double L2 = d.squaredNorm();
  const double s = L2 > 0 ? std::clamp((x - a).dot(d) / L2, 0.0, 1.0) : 0.0;
  return (x - (a + s * d)).norm();
}
}  // namespace

Peak peakAbs(const std::vector<double>& t, const std::vector<double>& e, double t_from) {
  Peak p;
  const std::size_t n = std::min(t.size(), e.size());
  for (std::size_t i = firstFrom(t, t_from); i < n; ++i) {
    if (p.index < 0 || std::abs(e[i]) > p.value) {
      p.value = std::abs(e[i]);
      p.signed_value = e[i];
      p.time = t[i];
      p.index = static_cast<long>(i);
    }
  }
  return p;
}

double steadyState(const std::vector<double>& t, const std::vector<double>& e, double t_from) {
  const std::size_t n = std::min(t.size(), e.size());
  double s = 0;
  std::size_t m = 0;
  for (std::size_t i = firstFrom(t, t_from); i < n; ++i, ++m) s += e[i];
  return m ? s / static_cast<double>(m) : kNaN;
}

double improvement(double peak_first, double peak_last, double e_ss) {
  return (peak_first - peak_last) / (peak_first - e_ss);
}

double settlingTime(const std::vector<double>& t, const std::vector<double>& e, double e_peak, double e_ss,
                    double t_from, double band) {
  const std::size_t n = std::min(t.size(), e.size());
  const double tol = band * std::abs(e_peak - e_ss);
  const std::size_t i0 = firstFrom(t, t_from);
  if (i0 >= n) return kNaN;
  if (std::abs(e[n - 1] - e_ss) > tol) return kNaN;
  for (std::size_t i = n; i-- > i0;)
    if (std::abs(e[i] - e_ss) > tol) return t[i] - t_from;
  return 0.0;
}

double rmsWindow(const std::vector<double>& t, const std::vector<double>& e, double t0, double t1) {
  const std::size_t n = std::min(t.size(), e.size());
  double s = 0;
  std::size_t m = 0;
  for (std::size_t i = firstFrom(t, t0); i < n && t[i] <= t1; ++i, ++m) s += e[i] * e[i];
  return m ? std::sqrt(s / static_cast<double>(m)) : kNaN;
}

double rms(const std::vector<double>& e) {
  if (e.empty()) return kNaN;
  double s = 0;
  for (double x : e) s += x * x;
  return std::sqrt(s / static_cast<double>(e.size()));
}

std::vector<long> localPeaksAbs(const std::vector<double>& e, long begin, long end) {
  std::vector<long> out;
  const long n = static_cast<long>(e.size());
  begin = std::max(begin, 1L);
  end = std::min(end, n - 1);
  for (long i = begin; i < end; ++i) {
    const double a = std::abs(e[static_cast<std::size_t>(i - 1)]);
    const double x = std::abs(e[static_cast<std::size_t>(i)]);
    const double c = std::abs(e[static_cast<std::size_t>(i + 1)]);
    if (x >= a && x > c) out.push_back(i);
  }
  return out;
}

std::vector<double> peakRms(const std::vector<double>& e, long window, int peaks) {
  std::vector<double> out;
  if (window <= 0 || peaks <= 0) return out;
  const long n = static_cast<long>(e.size());
  for (long w0 = 0; w0 + window <= n; w0 += window) {
    std::vector<double> v;
    for (long i : localPeaksAbs(e, w0, w0 + window)) v.push_back(std::abs(e[static_cast<std::size_t>(i)]));
    std::sort(v.begin(), v.end(), std::greater<double>());
    if (v.size() > static_cast<std::size_t>(peaks)) v.resize(static_cast<std::size_t>(peaks));
    out.push_back(v.empty() ? 0.0 : rms(v));
  }
  return out;
}

double meanPeakRms(const std::vector<double>& e, long window, int peaks) {
  const std::vector<double> r = peakRms(e, window, peaks);
  if (r.empty()) return kNaN;
  double s = 0;
  for (double x : r) s += x;
  return s / static_cast<double>(r.size());
}

std::vector<Eigen::Vector2d> convexHull(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<Eigen::Vector2d> h(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {  // lower hull
    while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i-- > 0;) {  // upper hull
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  h.resize(k - 1);
  return h;
}

double supportMargin(const Eigen::Vector2d& x, const std::vector<Eigen::Vector2d>& pts) {
  const std::vector<Eigen::Vector2d> h = convexHull(pts);
  if (h.empty()) return kNaN;
  if (h.size() == 1) return -(x - h[0]).norm();
  if (h.size() == 2) return -segmentDistance(x, h[0], h[1]);
  double d = std::numeric_limits<double>::infinity();
  bool inside = true;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d& a = h[i];
    const Eigen::Vector2d& b = h[(i + 1) % h.size()];
    if (cross(a, b, x) < 0) inside = false;
    d = std::min(d, segmentDistance(x, a, b));
  }
  return inside ? d : -d;
}

long fallIndex(const std::vector<double>& com_z, double drop) {
  for (std::size_t i = 0; i < com_z.size(); ++i)
    if (!std::isfinite(com_z[i]) || com_z[i] < com_z.front() - drop) return static_cast<long>(i);
  return -1;
}

bool fell(const std::vector<double>& com_z, double drop) { return fallIndex(com_z, drop) >= 0; }

PushRecovery pushRecovery(const std::vector<double>& t, const std::vector<double>& e,
                          const std::vector<double>& zmp_e, const std::vector<double>& com_z, double t_push,
                          double ss_window) {
  PushRecovery r;
  r.peak = peakAbs(t, e, t_push);
  r.e_ss = steadyState(t, e, t.empty() ? 0.0 : t.back() - ss_window);
  std::vector<double> ea(e.size());
  for (std::size_t i = 0; i < e.size(); ++i) ea[i] = std::abs(e[i]);
  r.settling_time = settlingTime(t, ea, r.peak.value, std::abs(r.e_ss), t_push);
  r.zmp_rms = rmsWindow(t, zmp_e, t_push, t.empty() ? 0.0 : t.back());
  const std::size_t i0 = firstFrom(t, t_push);
  const std::vector<double> tail(zmp_e.begin() + static_cast<long>(std::min(i0, zmp_e.size())), zmp_e.end());
  r.zmp_peak_rms = meanPeakRms(tail);
  r.fell = fell(com_z);
  return r;
}

}  // namespace bruce::control
