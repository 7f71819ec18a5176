#include "bruce/identification/identify.hpp"

#include "bruce/common/error.hpp"
#include "bruce/identification/motor_model.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <glog/logging.h>
#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <Eigen/Sparse>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <future>
#include <memory>
#include <mutex>
#include <random>
#include <thread>

namespace bruce::identification {

namespace {

constexpr int kNp = 5;                          // K, D, J, F_c, delta
constexpr double kStribeckVelocityScale = 0.1;  // [rad/s] scale of v_st
constexpr double kDeadBandScale = 1e-3;         // [rad] scale of the dead band width b

/// One log's signals for one joint, as the fit uses them (raw: inverse-filtered when asked).
struct Series {
  std::vector<double> th, w, tau, q, dq;
  std::vector<double> th_log, w_log;  ///< the motor columns as logged (filtered), same indices
  double alpha = 1.0;                 ///< on-board filter weight the fit assumes (1: none)
  double h = 1e-3;
  double t0 = 0;              ///< time of the first sample [s]
  std::vector<double> t, hk;  ///< sample times and the step to the next sample (timestamp jitter)
  long fit_end = 0;           ///< samples [0, fit_end) fit, [fit_end, size) held out
  long size() const { return static_cast<long>(th.size()); }
};

struct Weights {
  double s_th = 1e-4, s_w = 0.05;  // channel noise std
  double huber = 3.0;
  double cont = 3.0;
  double v_s = 0.5;
  int substeps = 1;
  std::array<double, kNp> scale{};
  bool stribeck = false;                    ///< the Stribeck law (F_s, v_st in the extra block)
  bool dead_band = false;                   ///< the spring's dead band (b last in the extra block)
  std::array<double, 2> fscale{0.05, 0.1};  ///< scales of F_s [N m] and v_st [rad/s]
  /// Entries of the extra parameter block shared by every segment: (F_s, v_st) with the Stribeck
  /// law, then b with the dead band; 0: no extra block.
  int extra() const { return (stribeck ? 2 : 0) + (dead_band ? 1 : 0); }
};

/// The motor parameters of the scaled vector p and the extra block f (Weights::extra).
template <typename T>
MotorParams<T> motorParams(const T* p, const T* f, const Weights& wt) {
  MotorParams<T> mp{p[0] * wt.scale[0], p[1] * wt.scale[1], p[2] * wt.scale[2], p[3] * wt.scale[3],
                    p[4] * wt.scale[4]};
  if (wt.dead_band) mp.backlash = f[wt.extra() - 1] * kDeadBandScale, mp.dead_band = true;
  return mp;
}

/// RK4 steps per sample: `substeps` per millisecond of the log's period (at least one), so the
/// step stays the same at 500 Hz - 2 kHz.
inline int substepsFor(const Series& s, const Weights& wt) {
  return std::max(1, static_cast<int>(std::lround(wt.substeps * s.h / 1e-3)));
}

inline bool finite(double v) { return std::isfinite(v); }
template <typename T, int N>
bool finite(const ceres::Jet<T, N>& v) {
  return std::isfinite(v.a);
}

template <typename T>
MotorParams<T> unscale(const T* p, const std::array<double, kNp>& s) {
  return MotorParams<T>{p[0] * s[0], p[1] * s[1], p[2] * s[2], p[3] * s[3], p[4] * s[4]};
}

template <typename T>
T huberTransform(const T& r, double c) {
  if (c <= 0) return r;
  const T ar = r < T(0) ? T(-r) : r;
  if (ar <= T(c)) return r;
  using std::sqrt;
  const T v = sqrt(2.0 * c * ar - c * c);
  return r < T(0) ? T(-v) : v;
}

/// Residuals of one segment [s, s + n): theta and theta_dot at every sample; with `next`, two
/// more entries: the model state at sample s + n (the continuity residual is formed outside, so
/// the automatic differentiation carries 7 partials, not 9). The Stribeck law adds a third
/// parameter block (F_s, v_st, scaled), shared by every segment.
struct SegmentCore {
  const Series* d;
  const Weights* wt;
  long s, n;
  bool next;
  template <typename T>
  bool operator()(const T* p, const T* x0, T* r) const {
    return run(p, x0, static_cast<const T*>(nullptr), r);
  }
  template <typename T>
  bool operator()(const T* p, const T* x0, const T* f, T* r) const {
    return run(p, x0, f, r);
  }
  template <typename T>
  bool run(const T* p, const T* x0, const T* f, T* r) const {
    if (!(p[0] > T(1e-3) && p[1] > T(1e-3) && p[2] > T(1e-3))) return false;  // K, D, J > 0
    const MotorParams<T> mp = motorParams(p, f, *wt);
    StribeckParams<T> sp{T(0), T(1)};
    if (wt->stribeck) {
      if (!(f[1] > T(0.02))) return false;  // v_st > 0
      sp = StribeckParams<T>{f[0] * wt->fscale[0], f[1] * wt->fscale[1]};
    }
    const int sub = substepsFor(*d, *wt);
    std::array<T, 2> x{x0[0], x0[1]};
    for (long k = 0; k < n; ++k) {
      const auto i = static_cast<std::size_t>(s + k);
      r[2 * k] = huberTransform(T((x[0] - d->th[i]) / wt->s_th), wt->huber);
      r[2 * k + 1] = huberTransform(T((x[1] - d->w[i]) / wt->s_w), wt->huber);
      if (k + 1 < n || next) {
        rk4Sample(mp, wt->v_s, d->tau[i], d->q[i], d->dq[i], d->q[i + 1], d->dq[i + 1], d->hk[i], sub, x,
                  wt->stribeck ? &sp : nullptr);
        if (!finite(x[0]) || !finite(x[1])) return false;  // a trial step made the model unstable
      }
    }
    if (next) r[2 * n] = x[0], r[2 * n + 1] = x[1];
    return true;
  }
};

/// d huberTransform(r) / dr: 1 inside the threshold, c / |huberTransform(r)| outside.
inline double huberSlope(double r, double c) {
  if (c <= 0) return 1.0;
  const double ar = std::abs(r);
  if (ar <= c) return 1.0;
  return c / std::sqrt(2.0 * c * ar - c * c);
}

/// One segment's residuals (SegmentCore's) with the analytic Jacobian: forward sensitivities of
/// the RK4 map (rk4SampleSens, motor_model.hpp) instead of automatic differentiation (the profile's
/// Jets; docs/identification.md "Wall time"). With a successor, the continuity defect
/// (x_end - x0_next) * weight follows the samples. Parameter blocks (p, x0, [f,] [x0_next]);
/// N = 7 directions, or 7 + the extra block f (Weights::extra: the Stribeck part 2, the dead band 1).
/// Residual-only evaluations run SegmentCore on doubles, as before.
template <int N>
class SegmentCost final : public ceres::CostFunction {
 public:
  SegmentCost(const SegmentCore& core, double c_th, double c_w) : core_(core), c_th_(c_th), c_w_(c_w) {
    set_num_residuals(static_cast<int>(2 * core.n + (core.next ? 2 : 0)));
    std::vector<int32_t>& b = *mutable_parameter_block_sizes();
    b = {kNp, 2};
    if (kNe > 0) b.push_back(kNe);
    if (core.next) b.push_back(2);
  }
  static constexpr int kNe = N - 7;  ///< entries of the extra block
  bool Evaluate(double const* const* x, double* r, double** jac) const override {
    constexpr int nb = kNe > 0 ? 3 : 2;  // blocks of the core; the next state is block nb
    const long e = 2 * core_.n;
    if (!jac) {
      if (!core_.run(x[0], x[1], kNe > 0 ? x[2] : static_cast<const double*>(nullptr), r)) return false;
      if (core_.next) r[e] = (r[e] - x[nb][0]) * c_th_, r[e + 1] = (r[e + 1] - x[nb][1]) * c_w_;
      return true;
    }
    const double* p = x[0];
    if (!(p[0] > 1e-3 && p[1] > 1e-3 && p[2] > 1e-3)) return false;  // K, D, J > 0
    const Weights& wt = *core_.wt;
    const Series& d = *core_.d;
    const MotorParams<double> mp = motorParams(p, kNe > 0 ? x[2] : static_cast<const double*>(nullptr), wt);
    StribeckParams<double> sp{0.0, 1.0};
    if constexpr (MotorSensitivity<N>::kStribeck) {
      const double* f = x[2];
      if (!(f[1] > 0.02)) return false;  // v_st > 0
      sp = StribeckParams<double>{f[0] * wt.fscale[0], f[1] * wt.fscale[1]};
    }
    // Column scale of each direction: the parameters are scaled, the states are not.
    std::array<double, N> sc{};
    for (int c = 0; c < kNp; ++c) sc[static_cast<std::size_t>(c)] = wt.scale[static_cast<std::size_t>(c)];
    sc[5] = sc[6] = 1.0;
    if constexpr (MotorSensitivity<N>::kStribeck) sc[7] = wt.fscale[0], sc[8] = wt.fscale[1];
    if constexpr (MotorSensitivity<N>::kDeadBand) sc[N - 1] = kDeadBandScale;
    double* jp = jac[0];
    double* jx = jac[1];
    double* jf = kNe > 0 ? jac[2] : nullptr;
    // One row of the Jacobian: g * (d x_j / dz), scaled.
    auto row = [&](long rr, double g, const std::array<double, N>& sv) {
      if (jp)
        for (int c = 0; c < kNp; ++c)
          jp[rr * kNp + c] = g * sv[static_cast<std::size_t>(c)] * sc[static_cast<std::size_t>(c)];
      if (jx) jx[rr * 2] = g * sv[5], jx[rr * 2 + 1] = g * sv[6];
      if constexpr (kNe > 0)
        if (jf)
          for (int c = 0; c < kNe; ++c)
            jf[rr * kNe + c] = g * sv[static_cast<std::size_t>(7 + c)] * sc[static_cast<std::size_t>(7 + c)];
    };
    const int sub = substepsFor(d, wt);
    MotorSensitivity<N> m;
    m.start(x[1][0], x[1][1]);
    const StribeckParams<double>* stp = MotorSensitivity<N>::kStribeck ? &sp : nullptr;
    for (long k = 0; k < core_.n; ++k) {
      const auto i = static_cast<std::size_t>(core_.s + k);
      const double rt = (m.x[0] - d.th[i]) / wt.s_th, rw = (m.x[1] - d.w[i]) / wt.s_w;
      r[2 * k] = huberTransform(rt, wt.huber);
      r[2 * k + 1] = huberTransform(rw, wt.huber);
      row(2 * k, huberSlope(rt, wt.huber) / wt.s_th, m.sth);
      row(2 * k + 1, huberSlope(rw, wt.huber) / wt.s_w, m.sw);
      if (k + 1 < core_.n || core_.next) {
        rk4SampleSens<N>(mp, wt.v_s, d.tau[i], d.q[i], d.dq[i], d.q[i + 1], d.dq[i + 1], d.hk[i], sub, m,
                         stp);
        if (!std::isfinite(m.x[0]) || !std::isfinite(m.x[1])) return false;  // an unstable trial step
      }
    }
    if (core_.next) {
      const double* xn = x[nb];
      r[e] = (m.x[0] - xn[0]) * c_th_;
      r[e + 1] = (m.x[1] - xn[1]) * c_w_;
      row(e, c_th_, m.sth);
      row(e + 1, c_w_, m.sw);
      if (double* jn = jac[nb]) {
        std::fill(jn, jn + (e + 2) * 2, 0.0);
        jn[e * 2] = -c_th_;
        jn[(e + 1) * 2 + 1] = -c_w_;
      }
    }
    return true;
  }

 private:
  SegmentCore core_;
  double c_th_, c_w_;
};

/// The link angle and rate at every sample: where the link stream has no sample (a lower rate,
/// dropped samples), the cubic Hermite interpolant of the neighbouring link samples when they
/// are at most `max_gap` apart; `ok[k]` false where there is none (a longer gap, the ends).
void fillLink(const MotorLog& log, const JointSeries& j, double max_gap, std::vector<double>& q,
              std::vector<double>& dq, std::vector<bool>& ok) {
  const long n = static_cast<long>(j.q.size());
  q.assign(static_cast<std::size_t>(n), 0.0), dq.assign(static_cast<std::size_t>(n), 0.0);
  ok.assign(static_cast<std::size_t>(n), false);
  long prev = -1;
  for (long k = 0; k < n; ++k) {
    if (std::isnan(j.q[k])) continue;
    const auto u = static_cast<std::size_t>(k);
    q[u] = j.q[k], dq[u] = j.dq[k], ok[u] = true;
    if (prev >= 0 && k - prev > 1) {
      const double H = log.time[k] - log.time[prev];
      if (H <= max_gap + 1e-12)
        for (long i = prev + 1; i < k; ++i) {
          const auto v = static_cast<std::size_t>(i);
          hermite(j.q[prev], j.dq[prev], j.q[k], j.dq[k], H, (log.time[i] - log.time[prev]) / H, q[v], dq[v]);
          ok[v] = true;
        }
    }
    prev = k;
  }
}

/// The fit's series of one joint in one log: inverse-filtered motor signals, the link stream
/// filled (fillLink), one series per run of samples with a link angle (a longer link gap splits
/// the log; runs under 50 samples are dropped), each with its held-out end.
std::vector<Series> prepare(const MotorLog& log, const JointSeries& j, const IdentifyOptions& o) {
  const long n = static_cast<long>(j.theta.size());
  const double a = log.filter_alpha;
  const bool inv = o.use_filter && a < 1.0;
  std::vector<double> lq, ldq;
  std::vector<bool> ok;
  fillLink(log, j, o.max_link_gap, lq, ldq, ok);
  std::vector<Series> out;
  // Inverse filter: x_k = (y_k - (1 - a) y_{k-1}) / a, defined from the second sample on.
  const long first = inv ? 1 : 0;
  for (long k = first; k < n;) {
    if (!ok[static_cast<std::size_t>(k)]) {
      ++k;
      continue;
    }
    Series s;
    s.h = log.dt;
    s.alpha = inv ? a : 1.0;
    s.t0 = log.time[k];
    for (; k < n && ok[static_cast<std::size_t>(k)]; ++k) {
      auto raw = [&](const Eigen::VectorXd& y) { return inv ? (y[k] - (1 - a) * y[k - 1]) / a : y[k]; };
      s.th.push_back(raw(j.theta));
      s.w.push_back(raw(j.dtheta));
      s.tau.push_back(raw(j.tau));
      s.q.push_back(lq[static_cast<std::size_t>(k)]);
      s.dq.push_back(ldq[static_cast<std::size_t>(k)]);
      s.th_log.push_back(j.theta[k]);
      s.w_log.push_back(j.dtheta[k]);
      s.t.push_back(log.time[k]);
      s.hk.push_back(k + 1 < n ? log.time[k + 1] - log.time[k] : log.dt);
    }
    const long m = s.size();
    if (m < 50) continue;
    s.fit_end = std::max<long>(2, static_cast<long>(std::lround((1.0 - o.holdout) * static_cast<double>(m))));
    if (o.holdout <= 0) s.fit_end = m;
    out.push_back(std::move(s));
  }
  return out;
}

/// Equation-error least squares for a starting point: tau = J a + D w + F_c s(w) + K phi_b(th - q) + c,
/// phi_b the dead band of width b (deadBand; b = 0: the linear spring). `sse` gets the residual sum of
/// squares.
bool equationError(const std::vector<Series>& ss, double v_s, std::array<double, kNp>& out, double b = 0,
                   double* sse = nullptr) {
  const double b_band = b;
  Eigen::Matrix<double, 5, 5> A = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Matrix<double, 5, 1> rhs = Eigen::Matrix<double, 5, 1>::Zero();
  double yy = 0;
  for (const Series& s : ss) {
    // The acceleration by a central difference over about +-1 ms whatever the rate: over +-1
    // sample at 2 kHz its noise (the inverse-filtered rate noise / h) would bias J towards 0
    // (errors in variables) and start the fit in a wrong minimum.
    const long m = std::max(1L, std::lround(1e-3 / s.h));
    for (long k = m; k + m < s.fit_end; ++k) {
      const auto u = static_cast<std::size_t>(k), um = static_cast<std::size_t>(m);
      Eigen::Matrix<double, 5, 1> phi;
      phi << (s.w[u + um] - s.w[u - um]) / (s.t[u + um] - s.t[u - um]), s.w[u], std::tanh(s.w[u] / v_s),
          b_band > 0 ? deadBand(s.th[u] - s.q[u], b_band) : s.th[u] - s.q[u], 1.0;
      const double y = 0.5 * (s.tau[u - 1] + s.tau[u]);
      A += phi * phi.transpose();
      rhs += phi * y;
      yy += y * y;
    }
  }
  const Eigen::Matrix<double, 5, 1> d = A.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::Matrix<double, 5, 5> As = d.asDiagonal() * A * d.asDiagonal();
  Eigen::LDLT<Eigen::Matrix<double, 5, 5>> ldlt(As);
  if (ldlt.info() != Eigen::Success || ldlt.rcond() < 1e-12) return false;
  const Eigen::Matrix<double, 5, 1> x = d.asDiagonal() * ldlt.solve(d.asDiagonal() * rhs);
  out = {x[3], x[1], x[0], x[2], x[3] != 0 ? -x[4] / x[3] : 0.0};
  if (sse) *sse = yy - x.dot(rhs);  // the normal equations' residual sum of squares
  return x.allFinite();
}

/// Free-run simulation over the held-out samples from the measured state at their start; the
/// model output goes through the on-board filter and is compared with the logged columns
/// (deflection theta - q and theta_dot), so the figure is not dominated by the raw noise.
void holdoutNrmse(const Series& s, const MotorParams<double>& p, const StribeckParams<double>* st,
                  const Weights& wt, double& sum_sq_def, double& sum_sq_w, double& var_def, double& var_w,
                  long& count, JointResult::Trace* trace) {
  const long a = s.fit_end, b = s.size();
  if (b - a < 10) return;
  if (trace) {
    trace->t.reserve(static_cast<std::size_t>(b - a));
    trace->deflection_measured.reserve(static_cast<std::size_t>(b - a));
    trace->deflection_model.reserve(static_cast<std::size_t>(b - a));
    trace->rate_measured.reserve(static_cast<std::size_t>(b - a));
    trace->rate_model.reserve(static_cast<std::size_t>(b - a));
  }
  count += b - a;
  std::array<double, 2> x{s.th[static_cast<std::size_t>(a)], s.w[static_cast<std::size_t>(a)]};
  double md = 0, mw = 0;
  for (long k = a; k < b; ++k) {
    const auto u = static_cast<std::size_t>(k);
    md += s.th_log[u] - s.q[u], mw += s.w_log[u];
  }
  md /= static_cast<double>(b - a), mw /= static_cast<double>(b - a);
  double yth = s.th_log[static_cast<std::size_t>(a)], yw = s.w_log[static_cast<std::size_t>(a)];
  for (long k = a; k < b; ++k) {
    const auto u = static_cast<std::size_t>(k);
    if (k > a) yth = (1 - s.alpha) * yth + s.alpha * x[0], yw = (1 - s.alpha) * yw + s.alpha * x[1];
    const double dm = s.th_log[u] - s.q[u], dp = yth - s.q[u];
    sum_sq_def += (dm - dp) * (dm - dp), var_def += (dm - md) * (dm - md);
    sum_sq_w += (s.w_log[u] - yw) * (s.w_log[u] - yw), var_w += (s.w_log[u] - mw) * (s.w_log[u] - mw);
    if (trace) {
      trace->t.push_back(s.t[u]);
      trace->deflection_measured.push_back(dm);
      trace->deflection_model.push_back(dp);
      trace->rate_measured.push_back(s.w_log[u]);
      trace->rate_model.push_back(yw);
    }
    if (k + 1 < b)
      rk4Sample(p, wt.v_s, s.tau[u], s.q[u], s.dq[u], s.q[u + 1], s.dq[u + 1], s.hk[u], substepsFor(s, wt), x,
                st);
  }
}

/// Sums of squared errors of theta and theta_dot (raw) over the held-out samples, predicted
/// segment by segment (`length` seconds) from the measured state at each segment's start.
void holdoutPredictionSse(const Series& s, const MotorParams<double>& p, const StribeckParams<double>* st,
                          const Weights& wt, double length, double& sse_th, double& sse_w, long& count) {
  const long L = std::max<long>(2, std::lround(length / s.h));
  const int sub = substepsFor(s, wt);
  for (long a = s.fit_end; a + 1 < s.size(); a += L) {
    std::array<double, 2> x{s.th[static_cast<std::size_t>(a)], s.w[static_cast<std::size_t>(a)]};
    for (long k = a; k < std::min(a + L, s.size()); ++k) {
      const auto u = static_cast<std::size_t>(k);
      if (k > a) {
        sse_th += (x[0] - s.th[u]) * (x[0] - s.th[u]), sse_w += (x[1] - s.w[u]) * (x[1] - s.w[u]);
        ++count;
      }
      if (k + 1 < s.size())
        rk4Sample(p, wt.v_s, s.tau[u], s.q[u], s.dq[u], s.q[u + 1], s.dq[u + 1], s.hk[u], sub, x, st);
    }
  }
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

const char* const kNames[kNp] = {"stiffness", "motor_damping", "motor_inertia", "coulomb_friction",
                                 "spring_offset"};
const char* const kUnits[kNp] = {"N m/rad", "N m s/rad", "kg m^2", "N m", "rad"};

/// Nominal values (the scales) and the starting point: equation error, clipped into the
/// physical range; the nominal values as fallback.
struct Start {
  std::array<double, kNp> nominal{}, start{};
};

/// The dead band's starting width: the equation-error fit on a grid of widths 0-10 mrad (0.25 mrad
/// apart), the width with the least residual (its K, D, J, F_c, delta go to `ee`).
double deadBandStart(const std::vector<Series>& ss, double v_s, std::array<double, kNp>& ee, bool& ok) {
  double best = 1e300, b_best = 0;
  ok = false;
  for (int i = 0; i <= 40; ++i) {
    const double b = 0.25e-3 * i;
    std::array<double, kNp> x{};
    double sse = 0;
    if (!equationError(ss, v_s, x, b, &sse) || !(sse < best) || !(x[0] > 0)) continue;
    best = sse, b_best = b, ee = x, ok = true;
  }
  return b_best;
}

Start startPoint(const std::vector<Series>& ss, const model::JointParams* nom, const IdentifyOptions& o,
                 double* band_start = nullptr) {
  Start st;
  st.nominal = {nom && nom->stiffness > 0 ? nom->stiffness : 200.0,
                nom && nom->motor_damping > 0 ? nom->motor_damping : 0.02,
                nom && nom->motor_inertia > 0 ? nom->motor_inertia : 0.00182, 0.0, 0.0};
  const std::array<double, kNp>& nominal = st.nominal;
  std::array<double, kNp>& start = st.start;
  start = nominal;
  std::array<double, kNp> ee{};
  bool ee_ok = false;
  if (band_start)
    *band_start = deadBandStart(ss, o.v_s, ee, ee_ok);
  else
    ee_ok = equationError(ss, o.v_s, ee);
  if (ee_ok) {
    for (int i = 0; i < 3; ++i)
      if (std::isfinite(ee[static_cast<std::size_t>(i)]) &&
          ee[static_cast<std::size_t>(i)] > 0.05 * nominal[static_cast<std::size_t>(i)] &&
          ee[static_cast<std::size_t>(i)] < 20 * nominal[static_cast<std::size_t>(i)])
        start[static_cast<std::size_t>(i)] = ee[static_cast<std::size_t>(i)];
    if (std::isfinite(ee[3]) && ee[3] > 0 && ee[3] < 10 * o.friction_scale) start[3] = ee[3];
    if (std::isfinite(ee[4]) && std::abs(ee[4]) < 0.2) start[4] = ee[4];
  }
  return st;
}

/// Noise level of each channel a priori: from the sample-to-sample differences of theta_dot
/// (an upper bound); theta from the same scaled by the sample period.
void aprioriNoise(const std::vector<Series>& ss, Weights& wt) {
  std::vector<double> dw;
  for (const Series& s : ss)
    for (long k = 2; k < s.fit_end; ++k) {
      const auto u = static_cast<std::size_t>(k);
      dw.push_back(std::abs(s.w[u] - 2 * s.w[u - 1] + s.w[u - 2]));
    }
  wt.s_w = std::max(1e-6, 1.4826 * median(dw) / std::sqrt(6.0));
  wt.s_th = std::max(1e-8, wt.s_w * ss.front().h);
}

/// One multiple-shooting segment: samples [a, a + n) of a series, with its own initial state.
struct Seg {
  const Series* s;
  long a, n;
  std::array<double, 2> x0;
  int next;  // index of next segment of the same log, -1 for the last
};

/// Cut the fitted part of every series into segments of about `length` seconds (a short tail
/// is merged into the last one); `samples` gets the number of fitted samples.
std::vector<Seg> cutSegments(const std::vector<Series>& ss, double length, long& samples) {
  std::vector<Seg> segs;
  for (const Series& s : ss) {
    const long L = std::max<long>(10, std::lround(length / s.h));
    const long first = static_cast<long>(segs.size());
    for (long a = 0; a < s.fit_end;) {
      long n = std::min(L, s.fit_end - a);
      if (s.fit_end - (a + n) < L / 2) n = s.fit_end - a;  // merge a short tail
      segs.push_back({&s, a, n, {s.th[static_cast<std::size_t>(a)], s.w[static_cast<std::size_t>(a)]}, -1});
      a += n;
    }
    for (long i = first; i + 1 < static_cast<long>(segs.size()); ++i)
      segs[static_cast<std::size_t>(i)].next = static_cast<int>(i + 1);
    samples += s.fit_end;
  }
  return segs;
}

/// The multiple-shooting problem of one joint: scaled parameters, noise weights, segments.
struct ShootingProblem {
  Weights wt;
  std::array<double, kNp> p{};
  /// The extra block (Weights::extra), scaled: Stribeck F_s, v_st, then the dead band b.
  std::array<double, 3> f{0.0, 1.0, 0.0};
  std::vector<Seg> segs;
  bool fix_fc = false;

  /// The Stribeck part at the current estimate (nullptr for the other laws).
  const StribeckParams<double>* stribeck(StribeckParams<double>& buf) const {
    if (!wt.stribeck) return nullptr;
    buf = {f[0] * wt.fscale[0], f[1] * wt.fscale[1]};
    return &buf;
  }

  /// The motor parameters at the current estimate (with the dead band when the law has one).
  MotorParams<double> motor() const { return motorParams(p.data(), f.data(), wt); }
  /// The dead band width b [rad] at the current estimate (0 without one).
  double backlash() const {
    return wt.dead_band ? f[static_cast<std::size_t>(wt.extra() - 1)] * kDeadBandScale : 0;
  }

  /// Every `stride`-th segment; stride 1: all of them with continuity, else each alone.
  void build(ceres::Problem& prob, int stride) {
    prob.AddParameterBlock(p.data(), kNp);
    const int ne = wt.extra();
    for (std::size_t i = 0; i < segs.size(); i += static_cast<std::size_t>(stride)) {
      Seg& g = segs[i];
      const bool next = g.next >= 0 && stride == 1;
      const SegmentCore core{g.s, &wt, g.a, g.n, next};
      const double c_th = wt.cont / wt.s_th, c_w = wt.cont / wt.s_w;
      std::vector<double*> blocks{p.data(), g.x0.data()};
      if (ne > 0) blocks.push_back(f.data());
      if (next) blocks.push_back(segs[static_cast<std::size_t>(g.next)].x0.data());
      ceres::CostFunction* cost = nullptr;
      if (ne == 0) cost = new SegmentCost<7>(core, c_th, c_w);
      if (ne == 1) cost = new SegmentCost<8>(core, c_th, c_w);
      if (ne == 2) cost = new SegmentCost<9>(core, c_th, c_w);
      if (ne == 3) cost = new SegmentCost<10>(core, c_th, c_w);
      prob.AddResidualBlock(cost, nullptr, blocks);
    }
    // Positivity: K, D, J > 0 is enforced by the cost functions (a trial step leaving the domain
    // is an invalid step, which shrinks the trust region), not by Ceres bounds: bounds make
    // every iteration pay a projected line search (one more Jacobian evaluation, +30 % time).
    // F_c >= 0: solved free, and if it ends negative, fixed at the bound and solved again
    // (Ceres' projected steps crawl along an active bound: 100 iterations instead of 15).
    if (fix_fc) prob.SetManifold(p.data(), new ceres::SubsetManifold(kNp, {3}));
  }

  /// Robust (MAD) noise level of each channel from the raw residuals of every `stride`-th segment.
  void residualStd(int stride) {
    std::vector<double> rt, rw;
    const MotorParams<double> mp = motor();
    StribeckParams<double> sb{};
    const StribeckParams<double>* st = stribeck(sb);
    for (std::size_t gi = 0; gi < segs.size(); gi += static_cast<std::size_t>(stride)) {
      const Seg& g = segs[gi];
      std::array<double, 2> x = g.x0;
      for (long k = 0; k < g.n; ++k) {
        const auto i = static_cast<std::size_t>(g.a + k);
        rt.push_back(std::abs(x[0] - g.s->th[i]));
        rw.push_back(std::abs(x[1] - g.s->w[i]));
        if (k + 1 < g.n)
          rk4Sample(mp, wt.v_s, g.s->tau[i], g.s->q[i], g.s->dq[i], g.s->q[i + 1], g.s->dq[i + 1], g.s->hk[i],
                    substepsFor(*g.s, wt), x, st);
      }
    }
    wt.s_th = std::max(1e-9, 1.4826 * median(rt));
    wt.s_w = std::max(1e-7, 1.4826 * median(rw));
  }

  /// Segment initial states back at the measured states.
  void resetStates() {
    for (Seg& g : segs)
      g.x0 = {g.s->th[static_cast<std::size_t>(g.a)], g.s->w[static_cast<std::size_t>(g.a)]};
  }
};

ceres::Solver::Options solverOptions(const IdentifyOptions& o) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = o.max_iterations;
  so.num_threads = std::max(1, o.threads);
  so.function_tolerance = o.function_tolerance;
  so.parameter_tolerance = o.parameter_tolerance;
  so.gradient_tolerance = o.gradient_tolerance;
  so.logging_type = ceres::SILENT;
  return so;
}

/// Which Ceres criterion ended a solve, from its termination type and message.
std::string terminationName(const ceres::Solver::Summary& sum) {
  if (sum.termination_type == ceres::NO_CONVERGENCE) return "iteration limit";
  if (sum.termination_type != ceres::CONVERGENCE) return "failure";
  for (const char* c : {"Function", "Gradient", "Parameter"})
    if (sum.message.rfind(c, 0) == 0) {
      std::string n = std::string(c) + " tolerance";
      n[0] = static_cast<char>(std::tolower(n[0]));
      return n;
    }
  return "converged";
}

/// Why a solve failed: non-finite model evaluations are named as such.
std::string failureMessage(const ceres::Solver::Summary& sum) {
  if (sum.message.find("invalid steps") != std::string::npos ||
      sum.message.find("evaluation failed") != std::string::npos)
    return "the motor model cannot be evaluated on this joint's data (non-finite residuals: a sample of its "
           "theta, dtheta, tau, q or dq columns, or the time step, is probably extreme): not fitted";
  return "the solver failed: " + sum.message;
}

/// Why a joint did not converge, in terms of that joint's data: the last relative cost change
/// against the tolerance, and how far its spring deflection stands above the motor-angle noise.
std::string notConvergedMessage(const std::string& joint, const ceres::Solver::Summary& sum,
                                const ShootingProblem& sp, const IdentifyOptions& o) {
  if (sum.termination_type != ceres::NO_CONVERGENCE) return failureMessage(sum);
  double last = 0;
  if (sum.iterations.size() >= 2) {
    const auto& a = sum.iterations[sum.iterations.size() - 2];
    const auto& b = sum.iterations.back();
    last = a.cost > 0 ? std::abs(a.cost - b.cost) / a.cost : 0.0;
  }
  double ss = 0, n = 0;
  for (const Seg& g : sp.segs)
    for (long k = 0; k < g.n; ++k) {
      const auto i = static_cast<std::size_t>(g.a + k);
      const double d = g.s->th[i] - g.s->q[i];
      ss += d * d, n += 1;
    }
  double mean = 0;
  for (const Seg& g : sp.segs)
    for (long k = 0; k < g.n; ++k) {
      const auto i = static_cast<std::size_t>(g.a + k);
      mean += g.s->th[i] - g.s->q[i];
    }
  mean = n > 0 ? mean / n : 0.0;
  const double rms = n > 0 ? std::sqrt(std::max(0.0, ss / n - mean * mean)) : 0.0;
  return fmt::format(
      "the solver used its {} iterations without meeting a tolerance (last relative cost change {:.2g}, "
      "function tolerance {:.2g}): the estimates are not used. The spring deflection theta - q of {} varies "
      "by {:.2g} rad rms, {:.3g} times its motor-angle noise ({:.2g} rad){}",
      o.max_iterations, last, o.function_tolerance, joint, rms, rms / std::max(sp.wt.s_th, 1e-300),
      sp.wt.s_th,
      rms < 10 * sp.wt.s_th ? ": the spring barely deflects in this log, so K and J are nearly degenerate "
                              "(excite it harder or under load, docs/identification.md)"
                            : "");
}

/// Pass 1 of the two-pass solve: a spread subset of the segments (about 24), each alone, for
/// starting values and the noise levels (the residual MAD of that subset). Sets iterations.
ceres::Solver::Summary firstPass(ShootingProblem& sp, const ceres::Solver::Options& so, JointResult& res) {
  ceres::Solver::Summary sum;
  const int stride = std::max(1, static_cast<int>(sp.segs.size() / 24));
  {
    ceres::Problem problem;
    sp.build(problem, stride);
    ceres::Solve(so, &problem, &sum);
    res.iterations = static_cast<int>(sum.iterations.size());
    sp.residualStd(stride);
  }
  return sum;
}

/// The two-pass solve: pass 1 (firstPass); pass 2 on every segment with continuity; F_c fixed at
/// 0 and solved again when it ends negative. Fills iterations, converged, final cost, noise
/// levels and values.
ceres::Solver::Summary solveTwoPass(ShootingProblem& sp, const ceres::Solver::Options& so,
                                    const IdentifyOptions& o, JointResult& res) {
  ceres::Solver::Summary sum;
  if (o.two_pass) {
    firstPass(sp, so, res);
    sp.resetStates();
  }
  auto problem = std::make_unique<ceres::Problem>();
  std::array<double, kNp>& p = sp.p;
  p[3] = std::max(p[3], 0.0);
  // Pass 2: every segment, continuity on.
  problem = std::make_unique<ceres::Problem>();
  sp.build(*problem, 1);
  ceres::Solve(so, problem.get(), &sum);
  res.iterations += static_cast<int>(sum.iterations.size());
  if (p[3] < 0) {
    p[3] = 0;
    sp.fix_fc = true;
    problem = std::make_unique<ceres::Problem>();
    sp.build(*problem, 1);
    ceres::Solve(so, problem.get(), &sum);
    res.iterations += static_cast<int>(sum.iterations.size());
    sp.fix_fc = false;  // the covariance below works on all five
  }
  sp.residualStd(1);
  res.converged = sum.termination_type == ceres::CONVERGENCE;
  res.termination = terminationName(sum);
  if (!res.converged) res.message = notConvergedMessage(res.joint, sum, sp, o);
  res.final_cost = sum.final_cost;
  res.sigma_theta = sp.wt.s_th;
  res.sigma_dtheta = sp.wt.s_w;
  const MotorParams<double> est = unscale(p.data(), sp.wt.scale);
  const double vals[kNp] = {est.K, est.D, est.J, est.Fc, est.delta};
  for (int i = 0; i < kNp; ++i) res.params[static_cast<std::size_t>(i)].value = vals[i];
  res.fitted = sum.IsSolutionUsable();
  if (!res.fitted) res.message = failureMessage(sum);
  return sum;
}

/// What the data say about the five (scaled) joint parameters at the solution.
struct Information {
  Eigen::Matrix<double, kNp, kNp> S =
      Eigen::Matrix<double, kNp, kNp>::Zero();  ///< marginal information (segment states marginalised)
  Eigen::Matrix<double, kNp, kNp> Csand = Eigen::Matrix<double, kNp, kNp>::Zero();  ///< sandwich
  bool sand_ok = false;
  bool finite = true;  ///< residuals and Jacobian finite at the solution (else nothing else is set)
  Eigen::Matrix<double, kNp, 1> lam =
      Eigen::Matrix<double, kNp, 1>::Zero();  ///< eigenvalues of S, clipped at 0
  /// Influence of each segment on the (scaled) joint parameters, H^-1 J_c^T r_c (sandwich only).
  std::vector<Eigen::Matrix<double, kNp, 1>> y;
  /// The joint parameters' columns of H^-1 (every parameter block, in information()'s order);
  /// empty where H is not positive definite.
  Eigen::MatrixXd X;
};

/// Linearised circular block bootstrap over segments: each replicate draws blocks of `block`
/// consecutive segments (seconds, rounded to whole segments) of each log with replacement, with
/// wrap-around so that every segment has expected weight 1, and moves the estimate by the
/// weighted sum of the segment influences, theta_b = theta_hat + sum_c (w_c - 1) y_c (one
/// Gauss-Newton step from the solution). Its covariance over `replicates` draws, from an
/// mt19937_64 seeded with `seed` (modulo reduction: the same draws on every platform).
Eigen::Matrix<double, kNp, kNp> blockBootstrap(const Information& info, const std::vector<Seg>& segs,
                                               double block, int replicates, unsigned long seed) {
  Eigen::Matrix<double, kNp, kNp> C = Eigen::Matrix<double, kNp, kNp>::Zero();
  if (info.y.size() != segs.size() || segs.empty() || replicates < 2) return C;
  // Logs as runs of consecutive segments of the same series.
  std::vector<std::pair<std::size_t, std::size_t>> runs;
  for (std::size_t c = 0; c < segs.size(); ++c)
    if (c == 0 || segs[c].s != segs[c - 1].s)
      runs.emplace_back(c, c + 1);
    else
      runs.back().second = c + 1;
  std::mt19937_64 rng(seed);
  std::vector<Eigen::Matrix<double, kNp, 1>> d(static_cast<std::size_t>(replicates));
  Eigen::Matrix<double, kNp, 1> mean = Eigen::Matrix<double, kNp, 1>::Zero();
  std::vector<double> w(segs.size());
  for (auto& db : d) {
    std::fill(w.begin(), w.end(), -1.0);
    for (const auto& [a, b] : runs) {
      const std::size_t m = b - a;
      const double seg_s = static_cast<double>(segs[a].n) * segs[a].s->h;
      const std::size_t L = std::clamp<std::size_t>(
          static_cast<std::size_t>(std::lround(block / std::max(seg_s, 1e-12))), 1, m);
      for (std::size_t drawn = 0; drawn < m;) {
        const std::size_t start = static_cast<std::size_t>(rng() % m);
        for (std::size_t i = 0; i < L && drawn < m; ++i, ++drawn) w[a + (start + i) % m] += 1.0;
      }
    }
    db.setZero();
    for (std::size_t c = 0; c < segs.size(); ++c) db += w[c] * info.y[c];
    mean += db;
  }
  mean /= static_cast<double>(replicates);
  for (const auto& db : d) C += (db - mean) * (db - mean).transpose();
  return C / static_cast<double>(replicates - 1);
}

/// The Jacobian at the solution, the marginal information by one Cholesky factorisation of the
/// whole information matrix (the Schur complement over the states where H is not positive
/// definite) and the segment sandwich.
Information information(ShootingProblem& sp, const ceres::Solver::Options& so) {
  Information info;
  std::vector<Seg>& segs = sp.segs;
  auto problem = std::make_unique<ceres::Problem>();
  sp.build(*problem, 1);
  ceres::CRSMatrix jac;
  ceres::Problem::EvaluateOptions eo;
  eo.num_threads = so.num_threads;
  std::vector<double*> blocks{sp.p.data()};
  for (Seg& g : segs) blocks.push_back(g.x0.data());
  // The Stribeck parameters and the dead band are nuisance parameters: marginalised with the
  // segment states.
  if (sp.wt.extra() > 0) blocks.push_back(sp.f.data());
  eo.parameter_blocks = blocks;
  std::vector<double> resid;
  problem->Evaluate(eo, nullptr, &resid, nullptr, &jac);
  const int nc = jac.num_cols;
  // The information matrix H = J^T J is sparse (an arrow: the joint parameters couple to every
  // segment state, the states only to their neighbours through continuity).
  // Rows of one residual block share their columns: their products are summed in a small dense
  // block first, one triplet per entry of each block (a triplet per product was 81 per row).
  std::vector<Eigen::Triplet<double>> trip;
  {
    std::vector<int> cols;
    Eigen::MatrixXd acc;
    auto flush = [&] {
      for (std::size_t a = 0; a < cols.size(); ++a)
        for (std::size_t b = 0; b < cols.size(); ++b)
          trip.emplace_back(cols[a], cols[b],
                            acc(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b)));
    };
    for (int r = 0; r < jac.num_rows; ++r) {
      const auto r0 = static_cast<std::size_t>(jac.rows[static_cast<std::size_t>(r)]);
      const auto r1 = static_cast<std::size_t>(jac.rows[static_cast<std::size_t>(r) + 1]);
      if (!std::equal(cols.begin(), cols.end(), jac.cols.begin() + static_cast<long>(r0),
                      jac.cols.begin() + static_cast<long>(r1))) {
        flush();
        cols.assign(jac.cols.begin() + static_cast<long>(r0), jac.cols.begin() + static_cast<long>(r1));
        acc.setZero(static_cast<Eigen::Index>(cols.size()), static_cast<Eigen::Index>(cols.size()));
      }
      const Eigen::Map<const Eigen::VectorXd> v(jac.values.data() + r0, static_cast<Eigen::Index>(r1 - r0));
      acc.noalias() += v * v.transpose();
    }
    flush();
  }
  Eigen::SparseMatrix<double> H(nc, nc);
  H.setFromTriplets(trip.begin(), trip.end());
  info.finite = std::all_of(resid.begin(), resid.end(), [](double v) { return std::isfinite(v); }) &&
                std::all_of(jac.values.begin(), jac.values.end(), [](double v) { return std::isfinite(v); });
  if (!info.finite) return info;
  const int ns = nc - kNp;
  // One sparse Cholesky factorisation of the whole information matrix gives both the marginal
  // information of the joint parameters, S = ((H^-1)_gg)^-1, and H^-1 E_g for the sandwich.
  // Where H is not positive definite (nothing excited), the Schur complement over the states.
  Eigen::Matrix<double, kNp, kNp>& S = info.S;
  S = Eigen::MatrixXd(H.topLeftCorner(kNp, kNp));
  Eigen::MatrixXd X;
  bool have_x = false;
  {
    Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> hl(H);
    if (hl.info() == Eigen::Success) {
      X = hl.solve(Eigen::MatrixXd::Identity(nc, kNp));
      const Eigen::Matrix<double, kNp, kNp> Cg = 0.5 * (X.topRows(kNp) + X.topRows(kNp).transpose());
      Eigen::LLT<Eigen::Matrix<double, kNp, kNp>> cl(Cg);
      if (X.allFinite() && cl.info() == Eigen::Success) {
        S = cl.solve(Eigen::Matrix<double, kNp, kNp>::Identity());
        have_x = true;
      }
    }
  }
  if (!have_x && ns > 0) {
    const Eigen::SparseMatrix<double> Hss = H.bottomRightCorner(ns, ns);
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(Hss);
    const Eigen::MatrixXd Hsg = Eigen::MatrixXd(H.bottomLeftCorner(ns, kNp));
    const Eigen::MatrixXd Y = ldlt.solve(Hsg);
    if (ldlt.info() == Eigen::Success && Y.allFinite()) S -= Hsg.transpose() * Y;
  }
  S = 0.5 * (S + S.transpose());
  // Robust (sandwich) covariance of the joint parameters with segments as clusters and a
  // Bartlett lag-1 term between neighbours: the residuals are not white when the input noise
  // (torque from current, link encoder) drives the lightly damped motor mode.
  Eigen::Matrix<double, kNp, kNp>& Csand = info.Csand;
  if (have_x) {
    std::vector<Eigen::Matrix<double, kNp, 1>> y(segs.size(), Eigen::Matrix<double, kNp, 1>::Zero());
    int row = 0;
    for (std::size_t c = 0; c < segs.size(); ++c) {
      const int rows = static_cast<int>(2 * segs[c].n + (segs[c].next >= 0 ? 2 : 0));
      for (int r = row; r < row + rows; ++r) {
        Eigen::Matrix<double, kNp, 1> jx = Eigen::Matrix<double, kNp, 1>::Zero();
        for (int a = jac.rows[static_cast<std::size_t>(r)]; a < jac.rows[static_cast<std::size_t>(r) + 1];
             ++a)
          jx += jac.values[static_cast<std::size_t>(a)] *
                X.row(jac.cols[static_cast<std::size_t>(a)]).transpose();
        y[c] += resid[static_cast<std::size_t>(r)] * jx;
      }
      row += rows;
    }
    for (std::size_t c = 0; c < segs.size(); ++c) {
      Csand += y[c] * y[c].transpose();
      if (segs[c].next >= 0) Csand += 0.5 * (y[c] * y[c + 1].transpose() + y[c + 1] * y[c].transpose());
    }
    info.sand_ok = Csand.allFinite() && row == jac.num_rows;
    info.y = std::move(y);
    info.X = std::move(X);
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, kNp, kNp>> es(S);
  info.lam = es.eigenvalues().cwiseMax(0.0);
  return info;
}

/// The joint parameters' part of the Gauss-Newton step of `sp` at its current point,
/// -X^T J^T r, with X = H^-1's parameter columns of a factorisation made elsewhere (information():
/// the same problem, the same block order). Zero when the evaluation fails.
Eigen::Matrix<double, kNp, 1> gaussNewtonShift(ShootingProblem& sp, const Eigen::MatrixXd& X,
                                               const ceres::Solver::Options& so, bool& ok) {
  Eigen::Matrix<double, kNp, 1> d = Eigen::Matrix<double, kNp, 1>::Zero();
  ceres::Problem problem;
  sp.build(problem, 1);
  ceres::Problem::EvaluateOptions eo;
  eo.num_threads = so.num_threads;
  std::vector<double*> blocks{sp.p.data()};
  for (Seg& g : sp.segs) blocks.push_back(g.x0.data());
  if (sp.wt.extra() > 0) blocks.push_back(sp.f.data());
  eo.parameter_blocks = blocks;
  std::vector<double> resid;
  ceres::CRSMatrix jac;
  ok = problem.Evaluate(eo, nullptr, &resid, nullptr, &jac) && jac.num_cols == X.rows();
  if (!ok) return d;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(jac.num_cols);
  for (int r = 0; r < jac.num_rows; ++r)
    for (int a = jac.rows[static_cast<std::size_t>(r)]; a < jac.rows[static_cast<std::size_t>(r) + 1]; ++a)
      g[jac.cols[static_cast<std::size_t>(a)]] +=
          jac.values[static_cast<std::size_t>(a)] * resid[static_cast<std::size_t>(r)];
  d = -(X.transpose() * g);
  ok = d.allFinite();
  return ok ? d : Eigen::Matrix<double, kNp, 1>::Zero().eval();
}

/// Robust noise level of a signal from its fourth differences over [4, end) (white noise: variance
/// 70 sigma^2; a band-limited signal's fourth difference is (omega h)^4 of it, small below
/// a tenth of the sample rate), as 1.4826 MAD / sqrt(70).
double fourthDifferenceNoise(const std::vector<const std::vector<double>*>& xs,
                             const std::vector<long>& ends) {
  std::vector<double> d;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const std::vector<double>& x = *xs[i];
    for (long k = 4; k < ends[i]; ++k) {
      const auto u = static_cast<std::size_t>(k);
      d.push_back(std::abs(x[u] - 4 * x[u - 1] + 6 * x[u - 2] - 4 * x[u - 3] + x[u - 4]));
    }
  }
  return d.empty() ? 0.0 : 1.4826 * median(d) / std::sqrt(70.0);
}

/// Standard normal draws from a mt19937_64 by Box-Muller on 53-bit uniforms (the same on every
/// platform, unlike std::normal_distribution).
struct NormalDraws {
  std::mt19937_64 rng;
  bool have = false;
  double spare = 0;
  explicit NormalDraws(unsigned long seed) : rng(seed) {}
  double uniform() { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; }
  double operator()() {
    if (have) return have = false, spare;
    const double r = std::sqrt(-2.0 * std::log(uniform())), a = 2.0 * M_PI * uniform();
    spare = r * std::sin(a), have = true;
    return r * std::cos(a);
  }
};

/// Input-noise spread (IdentifyOptions::input_noise_replicates, docs/identification.md "Input
/// noise"): the torque and the link angle are inputs of the output-error model, and their noise
/// moves its optimum through the model's noise gain, which depends on the parameters. A
/// parametric bootstrap of that noise, linearised: each replicate adds one more independent
/// realisation (white, levels from the log's fourth differences) to the torque, link angle and
/// rate and takes the Gauss-Newton step of the refit from the solution (H^-1 of the solution);
/// the standard deviation of the steps (scaled parameters) is returned. `ok` false when an
/// evaluation failed. (The mean step, a simulation-extrapolation estimate of the bias, is not
/// used: docs/identification.md.)
Eigen::Matrix<double, kNp, 1> inputNoiseSpread(const std::vector<Series>& ss, ShootingProblem& sp,
                                               const Information& info, const IdentifyOptions& o,
                                               const ceres::Solver::Options& so, JointResult& res, bool& ok) {
  using V = Eigen::Matrix<double, kNp, 1>;
  V sd = V::Zero();
  ok = false;
  const int R = o.input_noise_replicates;
  if (R < 2 || info.X.size() == 0) return sd;
  std::vector<const std::vector<double>*> tau, q, dq;
  std::vector<long> ends;
  for (const Series& s : ss)
    tau.push_back(&s.tau), q.push_back(&s.q), dq.push_back(&s.dq), ends.push_back(s.fit_end);
  res.sigma_tau = fourthDifferenceNoise(tau, ends);
  res.sigma_q = fourthDifferenceNoise(q, ends);
  res.sigma_dq = fourthDifferenceNoise(dq, ends);
  const V base = gaussNewtonShift(sp, info.X, so, ok);
  if (!ok) return sd;
  NormalDraws g(o.input_noise_seed);
  std::vector<V> d;
  V mean = V::Zero();
  for (int r = 0; r < R; ++r) {
    std::vector<Series> pert = ss;
    for (Series& s : pert)
      for (std::size_t k = 0; k < s.tau.size(); ++k) {
        s.tau[k] += res.sigma_tau * g();
        s.q[k] += res.sigma_q * g();
        s.dq[k] += res.sigma_dq * g();
      }
    ShootingProblem sq = sp;
    for (Seg& seg : sq.segs) seg.s = &pert[static_cast<std::size_t>(seg.s - ss.data())];
    bool rok = false;
    const V step = gaussNewtonShift(sq, info.X, so, rok);
    if (!rok) return ok = false, V::Zero();
    d.push_back(step - base);
    mean += d.back();
  }
  mean /= static_cast<double>(R);
  for (const V& v : d) sd += (v - mean).cwiseAbs2();
  sd = (sd / static_cast<double>(R - 1)).cwiseSqrt();
  ok = sd.allFinite();
  return ok ? sd : V::Zero().eval();
}

/// A linear surrogate problem with exactly this information: r = Lambda^1/2 V^T (p - p_hat).
struct Surrogate final : ceres::SizedCostFunction<kNp, kNp> {
  Eigen::Matrix<double, kNp, kNp, Eigen::RowMajor> R;
  bool Evaluate(double const* const* x, double* r, double** jac_out) const override {
    const Eigen::Map<const Eigen::Matrix<double, kNp, 1>> xv(x[0]);
    Eigen::Map<Eigen::Matrix<double, kNp, 1>> rv(r);
    rv = R * xv;
    if (jac_out && jac_out[0]) {
      Eigen::Map<Eigen::Matrix<double, kNp, kNp, Eigen::RowMajor>> jv(jac_out[0]);
      jv = R;
    }
    return true;
  }
};

/// Covariance of the parameters `idx` (scaled) from the information S, by ceres::Covariance.
bool covarianceOf(const Eigen::Matrix<double, kNp, kNp>& S, const std::vector<int>& idx, Eigen::MatrixXd& C) {
  const int m = static_cast<int>(idx.size());
  Eigen::MatrixXd Ssub(m, m);
  for (int a = 0; a < m; ++a)
    for (int b = 0; b < m; ++b)
      Ssub(a, b) = S(idx[static_cast<std::size_t>(a)], idx[static_cast<std::size_t>(b)]);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> e2(Ssub);
  auto* sur = new Surrogate;
  sur->R.setZero();
  const Eigen::MatrixXd Rm =
      e2.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * e2.eigenvectors().transpose();
  sur->R.topLeftCorner(m, m) = Rm;
  for (int a = m; a < kNp; ++a) sur->R(a, a) = 1.0;  // padding rows for unused slots
  ceres::Problem cp;
  std::array<double, kNp> z{};
  cp.AddResidualBlock(sur, nullptr, z.data());
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = 0;
  co.min_reciprocal_condition_number = 1e-12;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> pairs{{z.data(), z.data()}};
  if (!cov.Compute(pairs, &cp)) return false;
  Eigen::Matrix<double, kNp, kNp, Eigen::RowMajor> full;
  if (!cov.GetCovarianceBlock(z.data(), z.data(), full.data())) return false;
  C = full.topLeftCorner(m, m);
  return C.allFinite();
}

/// Which parameters the data determine, their sigmas (the larger of the white-noise and the
/// sandwich one), the correlation matrix and its condition number; the message lists the rest.
void identifiability(const Information& info, const std::vector<Seg>& segs, const std::array<double, kNp>& p,
                     const Weights& wt, const IdentifyOptions& o,
                     const Eigen::Matrix<double, kNp, 1>* sd_input, JointResult& res) {
  const Eigen::Matrix<double, kNp, kNp>& S = info.S;
  std::vector<int> all{0, 1, 2, 3, 4};
  Eigen::MatrixXd C;
  res.covariance_ok = covarianceOf(S, all, C);
  std::vector<int> ident;
  if (res.covariance_ok) {
    ident = all;
  } else {
    // Rank deficient: a Tikhonov-regularised inverse gives every parameter touching the
    // numerical null space a huge variance; keep the others and recompute on them.
    const double lmax = std::max(info.lam.maxCoeff(), 1.0);
    const Eigen::Matrix<double, kNp, kNp> Creg =
        (S + 1e-8 * lmax * Eigen::Matrix<double, kNp, kNp>::Identity()).inverse();
    for (int i = 0; i < kNp; ++i)
      if (std::sqrt(std::max(0.0, Creg(i, i))) <= o.max_relative_sigma) ident.push_back(i);
    if (ident.empty() || !covarianceOf(S, ident, C)) ident.clear();
  }
  // Too uncertain for the excitation: not identifiable either (then refit the covariance of the rest).
  for (int pass = 0; pass < kNp && !ident.empty(); ++pass) {
    std::vector<int> keep;
    for (std::size_t a = 0; a < ident.size(); ++a)
      if (std::sqrt(std::max(0.0, C(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(a)))) <=
          o.max_relative_sigma)
        keep.push_back(ident[a]);
    if (keep.size() == ident.size()) break;
    ident = keep;
    if (ident.empty() || !covarianceOf(S, ident, C)) ident.clear();
  }
  // Physical plausibility: an estimate of K, D or J beyond a factor 20 from its nominal value
  // means the data did not pin it down (a constant input drifts the fit there); delta exists
  // only through K (K delta is a torque offset), so it goes with K.
  {
    std::vector<int> keep;
    const bool k_ok = std::find(ident.begin(), ident.end(), 0) != ident.end() && p[0] > 0.05 && p[0] < 20.0;
    for (const int i : ident) {
      const double v = p[static_cast<std::size_t>(i)];
      if (i <= 2 && !(v > 0.05 && v < 20.0)) continue;
      // Conservative: without K the rest is only a conditional estimate (K fixed at a value
      // the data did not determine), so nothing is reported.
      if (!k_ok) continue;
      keep.push_back(i);
    }
    if (keep.size() != ident.size()) {
      ident = keep;
      if (ident.empty() || !covarianceOf(S, ident, C)) ident.clear();
    }
  }
  const bool full = ident.size() == static_cast<std::size_t>(kNp) && info.sand_ok;
  const Eigen::Matrix<double, kNp, kNp>& Csand = info.Csand;
  const Eigen::Matrix<double, kNp, kNp> Cboot =
      full ? blockBootstrap(info, segs, o.bootstrap_block, o.bootstrap_replicates, o.bootstrap_seed)
           : Eigen::Matrix<double, kNp, kNp>::Zero();
  for (std::size_t a = 0; a < ident.size(); ++a) {
    const int i = ident[a];
    ParamEstimate& pe = res.params[static_cast<std::size_t>(i)];
    pe.identifiable = true;
    pe.sigma_model = std::sqrt(C(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(a))) *
                     wt.scale[static_cast<std::size_t>(i)];
    pe.sigma_robust =
        full ? std::sqrt(std::max(0.0, Csand(i, i))) * wt.scale[static_cast<std::size_t>(i)] : 0.0;
    pe.sigma_bootstrap =
        full ? std::sqrt(std::max(0.0, Cboot(i, i))) * wt.scale[static_cast<std::size_t>(i)] : 0.0;
    pe.sigma_input = sd_input ? (*sd_input)[i] * wt.scale[static_cast<std::size_t>(i)] : 0.0;
    pe.sigma = std::max({pe.sigma_model, pe.sigma_robust, pe.sigma_bootstrap, pe.sigma_input});
    // The robust sigma may exceed the limit where the white-noise one did not.
    if (pe.sigma > o.max_relative_sigma * wt.scale[static_cast<std::size_t>(i)])
      pe.identifiable = false, pe.sigma = 0;
  }
  if (full) {
    const Eigen::Matrix<double, kNp, 1> sdv = Csand.diagonal().cwiseMax(1e-300).cwiseSqrt();
    const Eigen::Matrix<double, kNp, 1> sdm = C.diagonal().cwiseMax(1e-300).cwiseSqrt();
    // Report the correlation of whichever covariance gives the larger spread (sandwich usually).
    if (sdv.sum() > sdm.sum()) C = Csand;
  }
  if (!ident.empty()) {
    const Eigen::VectorXd sd = C.diagonal().cwiseSqrt();
    const Eigen::MatrixXd R = sd.cwiseInverse().asDiagonal() * C * sd.cwiseInverse().asDiagonal();
    for (std::size_t a = 0; a < ident.size(); ++a)
      for (std::size_t b = 0; b < ident.size(); ++b)
        res.correlation(ident[a], ident[b]) = R(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> er(R);
    res.condition_number = er.eigenvalues().maxCoeff() / std::max(er.eigenvalues().minCoeff(), 1e-300);
  }
  if (std::any_of(res.params.begin(), res.params.end(),
                  [](const ParamEstimate& q) { return !q.identifiable; })) {
    std::string m = "not identifiable from this excitation:";
    for (int i = 0; i < kNp; ++i)
      if (!res.params[static_cast<std::size_t>(i)].identifiable) m += std::string(" ") + kNames[i];
    res.message = res.message.empty() ? m : res.message + "; " + m;
  }
}

/// Whether the data determine K beyond its interval (docs/identification.md, "The hanging ankles"):
/// the spring's signature per sample s_1 = sigma_K,white sqrt(n) / K, n the measurement residuals. The
/// white-noise sigma shrinks as 1 / sqrt(n) however weakly each sample sees the spring, so on a long log
/// a spring that barely transmits torque (a light link that follows its motor, a deflection inside the
/// dead band) gets a small interval; s_1 says how far a systematic misfit of one noise standard deviation
/// per sample (a friction law or band corner the model lacks, the torque noise a free motor integrates)
/// could move K. Above `max_sample_sigma` K is reported not identifiable, and with it the rest of the
/// joint (conditional on a K the data did not determine).
void stiffnessSignature(const IdentifyOptions& o, JointResult& res) {
  const ParamEstimate& k = res.params[0];
  if (!k.identifiable || !(k.sigma_model > 0) || !(k.value > 0) || res.samples <= 0) return;
  res.stiffness_sample_sigma = k.sigma_model * std::sqrt(2.0 * static_cast<double>(res.samples)) / k.value;
  if (o.max_sample_sigma <= 0 || res.stiffness_sample_sigma <= o.max_sample_sigma) return;
  for (ParamEstimate& p : res.params) p.identifiable = false, p.sigma = 0;
  const std::string m = fmt::format(
      "stiffness not determined by this log: its spring's signature per sample is {:.3g} (the white-noise "
      "sigma of K, {:.3g} N m/rad, times the square root of the {} residuals, over K {:.4g}; at most "
      "{:.3g}): "
      "the spring barely transmits torque here (a light link that follows its motor, or a deflection inside "
      "the dead band), so a model error the size of the noise moves K by about that fraction; K and the rest "
      "of this joint are not identifiable (excite it under load, docs/identification.md)",
      res.stiffness_sample_sigma, k.sigma_model, 2 * res.samples, k.value, o.max_sample_sigma);
  res.message = res.message.empty() ? m : res.message + "; " + m;
}

/// What a law's fit hands to the other laws of the same joint (IdentifyOptions::warm_start): its
/// solution (scaled parameters), its segment states and its final noise levels.
struct WarmStart {
  bool ok = false;  ///< a converged, finite fit
  std::array<double, kNp> p{};
  std::vector<std::array<double, 2>> x0;
  double s_th = 0, s_w = 0;
};

/// Held-out figures of the current estimate: the NRMSE of the free run over each log's held-out
/// end (with the validation traces when asked) and the information criterion of predictions over
/// the segment length.
void heldOutFigures(const std::vector<Series>& ss, const ShootingProblem& sp, const IdentifyOptions& o,
                    bool traces, JointResult& res) {
  const Weights& wt = sp.wt;
  const MotorParams<double> est = sp.motor();
  StribeckParams<double> sb{};
  const StribeckParams<double>* stp = sp.stribeck(sb);
  double sd = 0, sw = 0, vd = 0, vw = 0;
  for (const Series& s : ss) {
    JointResult::Trace* tr = nullptr;
    if (traces) tr = &res.validation.emplace_back();
    holdoutNrmse(s, est, stp, wt, sd, sw, vd, vw, res.holdout_samples, tr);
    res.holdout_seconds += static_cast<double>(s.size() - s.fit_end) * s.h;
  }
  res.nrmse_deflection = vd > 0 ? std::sqrt(sd / vd) : 0.0;
  res.nrmse_rate = vw > 0 ? std::sqrt(sw / vw) : 0.0;
  // Information criterion on the held-out part from predictions over the segment length, each
  // started from the measured (raw) state: the free run over the whole held-out part (the NRMSE
  // above) drifts with the initial error and ranks the friction laws by that drift.
  double pt = 0, pw = 0;
  long pn = 0;
  const double horizon = o.prediction_segment > 0 ? o.prediction_segment : o.segment;
  for (const Series& s : ss) holdoutPredictionSse(s, est, stp, wt, horizon, pt, pw, pn);
  if (pn > 0) {
    const double n = static_cast<double>(pn);
    res.aic = n * std::log(std::max(pt, 1e-300) / n) + n * std::log(std::max(pw, 1e-300) / n) +
              2.0 * (kNp + wt.extra());
  }
}

/// The fit of one joint with one law. `first_pass_only` (FrictionLaw::Auto's selection on a
/// subsample): the first pass alone, on its spread subset of segments, and the held-out figures
/// of its estimate; no second pass, covariance or validation traces.
JointResult fitJoint(const std::string& name, const std::vector<Series>& ss, const model::JointParams* nom,
                     const IdentifyOptions& o, const WarmStart* warm = nullptr, WarmStart* keep = nullptr,
                     bool first_pass_only = false) {
  const auto w0 = std::chrono::steady_clock::now();
  JointResult res;
  res.joint = name;
  res.smooth_sign_velocity = o.v_s;
  for (int i = 0; i < kNp; ++i)
    res.params[static_cast<std::size_t>(i)].name = kNames[i],
    res.params[static_cast<std::size_t>(i)].unit = kUnits[i];
  ShootingProblem sp;
  Weights& wt = sp.wt;
  wt.dead_band = o.spring == SpringLaw::DeadBand;
  double band0 = 0;
  const Start st = startPoint(ss, nom, o, wt.dead_band ? &band0 : nullptr);
  wt.huber = o.huber;
  wt.cont = o.continuity_weight;
  wt.v_s = o.v_s;
  wt.substeps = std::max(1, o.substeps);
  wt.scale = {st.nominal[0], st.nominal[1], st.nominal[2], o.friction_scale, o.offset_scale};
  wt.stribeck = o.friction == FrictionLaw::Stribeck;
  wt.fscale = {o.friction_scale, kStribeckVelocityScale};
  // Breakaway excess and Stribeck velocity start at half the friction scale and half the scale.
  sp.f = {0.5, 0.5, 0.0};
  if (wt.dead_band) sp.f[static_cast<std::size_t>(wt.extra() - 1)] = band0 / kDeadBandScale;
  res.dead_band = wt.dead_band;
  aprioriNoise(ss, wt);
  for (int i = 0; i < kNp; ++i)
    sp.p[static_cast<std::size_t>(i)] =
        st.start[static_cast<std::size_t>(i)] / wt.scale[static_cast<std::size_t>(i)];
  // A motor inside its dead band is held by no spring: it integrates the torque-from-current noise
  // (process noise to an output-error fit), so the dead-band fits use shorter segments
  // (IdentifyOptions::band_segment); the held-out predictions keep o.segment for every law.
  const double seg_len = wt.dead_band && o.band_segment > 0 ? std::min(o.segment, o.band_segment) : o.segment;
  sp.segs = cutSegments(ss, seg_len, res.samples);
  res.segments = static_cast<int>(sp.segs.size());
  const ceres::Solver::Options so = solverOptions(o);
  IdentifyOptions po = o;
  if (warm && warm->ok && warm->x0.size() == sp.segs.size()) {
    // Warm start from another law's solution on the same segments: its parameters, segment
    // states and noise levels replace the first pass (which exists to find exactly those).
    sp.p = warm->p;
    for (std::size_t i = 0; i < sp.segs.size(); ++i) sp.segs[i].x0 = warm->x0[i];
    wt.s_th = warm->s_th;
    wt.s_w = warm->s_w;
    po.two_pass = false;
  }
  if (first_pass_only) {
    ceres::Solver::Summary sum = firstPass(sp, so, res);
    if (sp.p[3] < 0) {
      // As the full fit does: F_c fixed at its bound and solved again (an F_c clipped without the
      // others following would rank the law by a point off its constrained optimum).
      const int it = res.iterations;
      sp.p[3] = 0;
      sp.fix_fc = true;
      sum = firstPass(sp, so, res);
      sp.fix_fc = false;
      res.iterations += it;
    }
    res.converged = sum.termination_type == ceres::CONVERGENCE;
    res.termination = terminationName(sum);
    res.fitted = sum.IsSolutionUsable() &&
                 std::all_of(sp.p.begin(), sp.p.end(), [](double v) { return std::isfinite(v); });
    if (res.fitted) {
      const MotorParams<double> est = unscale(sp.p.data(), wt.scale);
      const double vals[kNp] = {est.K, est.D, est.J, est.Fc, est.delta};
      for (int i = 0; i < kNp; ++i) {
        res.params[static_cast<std::size_t>(i)].value = vals[i];
        res.params[static_cast<std::size_t>(i)].identifiable = true;
      }
      if (wt.stribeck)
        res.stribeck_excess = sp.f[0] * wt.fscale[0], res.stribeck_velocity = sp.f[1] * wt.fscale[1];
      res.backlash = sp.backlash();
      heldOutFigures(ss, sp, o, false, res);
    }
    res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    return res;
  }
  solveTwoPass(sp, so, po, res);
  const bool p_finite = std::all_of(sp.p.begin(), sp.p.end(), [](double v) { return std::isfinite(v); });
  if (res.fitted && (!p_finite || !std::isfinite(res.final_cost))) {
    res.fitted = res.converged = false;
    res.message = name +
                  ": the fit went non-finite (parameters or cost); a sample of this joint's columns is "
                  "probably extreme: not fitted";
  }
  if (!res.fitted) {
    res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    return res;
  }
  if (keep && res.converged) {
    keep->ok = true;
    keep->p = sp.p;
    keep->x0.clear();
    for (const Seg& g : sp.segs) keep->x0.push_back(g.x0);
    keep->s_th = wt.s_th;
    keep->s_w = wt.s_w;
  }
  const Information info = information(sp, so);
  if (!info.finite || !info.S.allFinite() || !info.Csand.allFinite()) {
    res.fitted = res.converged = false;
    res.message = name +
                  ": non-finite residuals, Jacobian or covariance at the solution (a sample of this "
                  "joint's columns is probably extreme): not fitted";
    res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    return res;
  }
  bool input_ok = false;
  const Eigen::Matrix<double, kNp, 1> sd_input = o.input_noise_replicates > 1
                                                     ? inputNoiseSpread(ss, sp, info, o, so, res, input_ok)
                                                     : Eigen::Matrix<double, kNp, 1>::Zero().eval();
  identifiability(info, sp.segs, sp.p, wt, o, input_ok ? &sd_input : nullptr, res);
  stiffnessSignature(o, res);
  if (wt.stribeck) {
    res.stribeck_excess = sp.f[0] * wt.fscale[0];
    res.stribeck_velocity = sp.f[1] * wt.fscale[1];
  }
  res.backlash = sp.backlash();
  heldOutFigures(ss, sp, o, true, res);
  res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  return res;
}

/// One model of the joint: a friction law and a spring law.
struct Law {
  FrictionLaw friction;
  bool dead_band;
};

/// The laws fitted for `asked`: FrictionLaw::Auto every friction law (the smooth one first), else
/// that one; each with the linear spring, the dead band or (SpringLaw::Auto) the linear spring and
/// then the dead band.
std::vector<Law> lawsFor(FrictionLaw asked, SpringLaw spring) {
  std::vector<FrictionLaw> fl{asked};
  if (asked == FrictionLaw::Auto) fl = {FrictionLaw::Smooth, FrictionLaw::Sharp, FrictionLaw::Stribeck};
  std::vector<Law> out;
  for (const bool band : {false, true}) {
    if ((band && spring == SpringLaw::Linear) || (!band && spring == SpringLaw::DeadBand)) continue;
    for (const FrictionLaw f : fl) out.push_back({f, band});
  }
  return out;
}

/// The fit with one law.
JointResult fitLaw(const std::string& name, const std::vector<Series>& ss, const model::JointParams* nom,
                   const IdentifyOptions& o, Law model, const WarmStart* warm = nullptr,
                   WarmStart* keep = nullptr, bool first_pass_only = false) {
  IdentifyOptions lo = o;
  const FrictionLaw law = model.friction;
  lo.friction = law;
  lo.spring = model.dead_band ? SpringLaw::DeadBand : SpringLaw::Linear;
  if (lo.prediction_segment <= 0 && o.spring == SpringLaw::Auto && o.band_segment > 0)
    lo.prediction_segment = std::min(o.segment, o.band_segment);
  // Sharp sign: v_s 0.02 rad/s with 4 RK4 sub-steps a sample (its time constant J v_s / F_c).
  if (law != FrictionLaw::Smooth) lo.v_s = 0.02, lo.substeps = std::max(lo.substeps, 4);
  JointResult r = fitJoint(name, ss, nom, lo, warm, keep, first_pass_only);
  r.friction_law = law == FrictionLaw::Sharp ? "sharp" : law == FrictionLaw::Stribeck ? "stribeck" : "smooth";
  return r;
}

/// A law's selection score: its held-out information criterion when it converged. A Stribeck fit
/// whose breakaway excess came out negative has no Stribeck effect (static friction above the
/// Coulomb level): its F_c and D mean something else, so it is not a candidate.
/// A dead band fitted negative (a spring stiffer about zero) is no backlash: not a candidate either.
double lawScore(const JointResult& r) {
  const bool physical =
      (r.friction_law != "stribeck" || r.stribeck_excess >= 0) && (!r.dead_band || r.backlash > 0);
  return r.fitted && r.converged && physical ? r.aic : 1e300;
}

/// Model selection on the held-out data: the converged law with the lowest information criterion
/// (n ln(SSE / n) per channel + 2 k; Stribeck has k = 7, the others 5); the first law when none
/// converged.
std::size_t bestLaw(const std::vector<JointResult>& tried) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < tried.size(); ++i)
    if (lawScore(tried[i]) < lawScore(tried[best])) best = i;
  return best;
}

/// The kept fit `kept` among the laws tried (with FrictionLaw::Auto every law, in lawsFor's order;
/// `tried[best]` is the kept law's entry), with the candidates listed and the spread over the laws
/// added to its sigma. `subsample`: `tried` are first-pass fits (FrictionLaw::Auto's selection on
/// a subsample) and `kept` the full fit of the chosen law; the spread is then measured between the
/// first-pass estimates, which share the subsample.
JointResult withLaws(JointResult kept, const std::vector<JointResult>& tried, std::size_t best,
                     bool subsample) {
  JointResult r = std::move(kept);
  double wall = subsample ? r.wall_time : 0.0;
  for (const JointResult& t : tried) {
    JointResult::Candidate c;
    c.law = t.friction_law;
    c.dead_band = t.dead_band;
    c.backlash = t.backlash;
    c.converged = t.fitted && t.converged;
    c.subsample = subsample;
    c.nrmse_deflection = t.nrmse_deflection;
    c.nrmse_rate = t.nrmse_rate;
    c.aic = t.aic;
    c.stiffness = t.params[0].value;
    for (int i = 0; i < kNp; ++i) {
      c.values[static_cast<std::size_t>(i)] = t.params[static_cast<std::size_t>(i)].value;
      c.identifiable[static_cast<std::size_t>(i)] = t.params[static_cast<std::size_t>(i)].identifiable;
    }
    r.friction_candidates.push_back(c);
    wall += t.wall_time;
  }
  r.wall_time = wall;
  // Uncertainty of the choice of law (Buckland, Burnham & Augustin 1997, Biometrics 53:603): the
  // Akaike weights w_l = exp(-(AIC_l - AIC_min) / 2) of the converged laws give the spread
  // sigma_law^2 = sum_l w_l (theta_l - theta_kept)^2, added to the kept law's sigma in quadrature.
  // Laws the held-out data clearly reject have weight ~0; it matters when they cannot tell.
  const JointResult& ref = tried[best];
  if (tried.size() > 1 && lawScore(ref) < 1e300) {
    double wsum = 0;
    std::vector<double> w(tried.size(), 0.0);
    for (std::size_t l = 0; l < tried.size(); ++l)
      if (lawScore(tried[l]) < 1e300) w[l] = std::exp(-0.5 * (tried[l].aic - ref.aic)), wsum += w[l];
    for (int i = 0; i < kNp; ++i) {
      ParamEstimate& pe = r.params[static_cast<std::size_t>(i)];
      if (!pe.identifiable) continue;
      const double center = ref.params[static_cast<std::size_t>(i)].value;
      double v = 0;
      for (std::size_t l = 0; l < tried.size(); ++l)
        if (w[l] > 0 && tried[l].params[static_cast<std::size_t>(i)].identifiable) {
          const double d = tried[l].params[static_cast<std::size_t>(i)].value - center;
          v += w[l] / wsum * d * d;
        }
      pe.sigma_law = std::sqrt(v);
      pe.sigma = std::sqrt(pe.sigma * pe.sigma + v);
    }
  }
  return r;
}

/// Ceres reports through glog; its warnings (e.g. a rank-deficient covariance) are conditions
/// the result states itself, so they are kept off stderr.
void silenceCeresLogging() {
  static std::once_flag once;
  std::call_once(once, [] { FLAGS_minloglevel = google::GLOG_FATAL; });
}

}  // namespace

IdentifyResult identify(const std::vector<MotorLog>& logs, const model::PlantParams& nominal,
                        const IdentifyOptions& o,
                        const std::function<void(int, int, const std::string&)>& progress) {
  const auto w0 = std::chrono::steady_clock::now();
  if (logs.empty()) throw InputError("", "--log", "at least one log is required");
  std::vector<std::string> names;
  for (const MotorLog& l : logs)
    for (const JointSeries& j : l.joints)
      if (std::find(names.begin(), names.end(), j.name) == names.end()) names.push_back(j.name);
  if (!o.joints.empty()) {
    for (const std::string& j : o.joints)
      if (std::find(names.begin(), names.end(), j) == names.end())
        throw InputError(logs.front().source, "theta_" + j,
                         "joint '" + j + "' asked for is in none of the logs");
    names = o.joints;
  }
  // Only elastic joints have a spring to identify: a log column of any other joint is refused.
  for (const std::string& n : names) {
    const model::JointParams* jp = nominal.find(n);
    if (jp && jp->mode == model::JointMode::Elastic) continue;
    std::string src;
    for (const MotorLog& l : logs)
      if (l.find(n) && src.empty()) src = l.source;
    throw InputError(
        src, "theta_" + n,
        "joint '" + n + "' is " + (jp ? std::string("a ") + model::toString(jp->mode) : "not a") +
            " joint of the plant, not an elastic one: only series-elastic joints are identified");
  }
  silenceCeresLogging();
  IdentifyResult out;
  out.joints.resize(names.size());
  // Joints and, with FrictionLaw::Auto, their friction laws are independent problems: run them
  // on `threads` workers, one Ceres thread each. First every joint's first law (which also
  // prepares its signals), then the other laws of each joint; a task of the second kind waits for
  // its joint's first (claimed earlier, so running or done). Every fit is a function of its
  // inputs alone: the results do not depend on the thread count or the order.
  const std::vector<Law> laws = lawsFor(o.friction, o.spring);
  const std::size_t nl = laws.size();
  IdentifyOptions jo = o;
  jo.threads = 1;
  // FrictionLaw::Auto by default selects the law from first-pass fits (subsample) and fits only
  // that one fully (IdentifyOptions::select_on_subsample).
  const bool subsample = nl > 1 && o.select_on_subsample && !o.warm_start;
  // SpringLaw::Auto with several friction laws: the spring law is chosen first, between the smooth law's
  // linear and dead-band fits (the same held-out criterion), and the other friction laws are fitted
  // with the chosen spring only (docs/identification.md, "Wall time"): on a log with a band the linear
  // sharp and Stribeck fits, without one the dead-band fits on 5x the segments, are not made.
  const std::size_t nfl = o.friction == FrictionLaw::Auto ? 3 : 1;
  const bool spring_first =
      o.spring == SpringLaw::Auto && nfl > 1 && nl == 2 * nfl && !subsample && !o.warm_start;
  // The order in which each joint's laws are fitted: lawsFor's, or with spring_first the smooth law's
  // dead-band fit second (index nfl), so that the choice of the spring is made before the rest.
  std::vector<std::size_t> fit_order(nl);
  for (std::size_t l = 0; l < nl; ++l) fit_order[l] = l;
  if (spring_first) {
    fit_order.erase(fit_order.begin() + static_cast<std::ptrdiff_t>(nfl));
    fit_order.insert(fit_order.begin() + 1, nfl);
  }
  struct JointWork {
    std::vector<Series> ss;
    std::vector<JointResult> tried;
    bool skip = false;  // no fit: `tried` stays empty, `direct` is the result
    JointResult direct;
    WarmStart warm;               // the first law's solution (IdentifyOptions::warm_start)
    std::promise<void> prepared;  // set once the signals are ready (or there is no fit)
    bool signalled = false;
    std::shared_future<void> ready = prepared.get_future().share();
    std::atomic<std::size_t> remaining{0};
    std::promise<void> spring_chosen;  // spring_first: set once the smooth law's two fits are done
    bool chosen_signalled = false;
    std::shared_future<void> chosen = spring_chosen.get_future().share();
    bool band = false, choice = false;  // spring_first: the chosen spring (`choice`: one was chosen)
    std::vector<char> skipped;          // laws not fitted (spring_first: the other spring)
  };
  std::vector<JointWork> jw(names.size());
  for (JointWork& w : jw) w.tried.resize(nl), w.skipped.assign(nl, 0), w.remaining = nl;
  const std::size_t tasks = names.size() * nl;
  const int workers = std::max(1, std::min(o.threads, static_cast<int>(tasks)));
  std::atomic<std::size_t> next{0};
  std::atomic<int> done{0};
  std::mutex mu;
  std::exception_ptr failure;
  // Selection on a subsample: the final fits (the chosen law of each joint on its whole log) are
  // tasks of their own, queued when a joint's last first pass ends and taken by the next free
  // worker before any further first pass, so the long fits run side by side on the workers
  // instead of one after another inside the task that finished a joint's first passes.
  std::deque<std::size_t> finals;                             // joints whose final fit is due (guarded by mu)
  std::size_t finals_to_come = subsample ? names.size() : 0;  // joints not yet queued (mu)
  bool aborted = false;                                       // a task failed: the waiting workers stop (mu)
  std::condition_variable finals_cv;
  auto finishJoint = [&](std::size_t k, JointResult r) {
    out.joints[k] = std::move(r);
    jw[k].ss.clear();
    const int d = ++done;
    std::lock_guard<std::mutex> lock(mu);
    if (progress) progress(d, static_cast<int>(names.size()), names[k]);
  };
  auto finishTask = [&](std::size_t k) {
    JointWork& w = jw[k];
    if (--w.remaining > 0) return;
    if (subsample) {
      {
        std::lock_guard<std::mutex> lock(mu);
        --finals_to_come;
        if (!w.skip) finals.push_back(k);
      }
      finals_cv.notify_all();
      if (w.skip) finishJoint(k, std::move(w.direct));
      return;
    }
    if (w.skip) {
      finishJoint(k, std::move(w.direct));
    } else {
      std::vector<JointResult> tried;
      for (std::size_t l = 0; l < nl; ++l)
        if (!w.skipped[l]) tried.push_back(std::move(w.tried[l]));
      const std::size_t best = bestLaw(tried);
      finishJoint(k, withLaws(tried[best], tried, best, false));
    }
  };
  // spring_first: the smooth law's linear (fit_order[0]) and dead-band (fit_order[1]) fits are done; the one
  // with the better held-out criterion (lawScore) gives the spring of the other friction laws' fits.
  // Neither usable: every law is fitted.
  auto chooseSpring = [&](JointWork& w) {
    const double lin = lawScore(w.tried[fit_order[0]]), band = lawScore(w.tried[fit_order[1]]);
    if (lin < 1e300 || band < 1e300) w.choice = true, w.band = band < lin;
    w.chosen_signalled = true;
    w.spring_chosen.set_value();
  };
  // The final fit of joint k (selection on a subsample).
  auto finalFit = [&](std::size_t k) {
    JointWork& w = jw[k];
    const std::size_t best = bestLaw(w.tried);
    // Only the chosen law is fitted on the whole log; if that fit does not converge, the next
    // law by the first-pass criterion (among those whose first pass converged), as the
    // selection on full fits would have kept a converged law.
    std::vector<std::size_t> order(nl);
    for (std::size_t l = 0; l < nl; ++l) order[l] = l;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return lawScore(w.tried[a]) < lawScore(w.tried[b]);
    });
    JointResult kept;
    std::size_t used = best;
    double spent = 0;
    for (const std::size_t l : order) {
      if (l != best && lawScore(w.tried[l]) >= 1e300) break;
      JointResult f = fitLaw(names[k], w.ss, nominal.find(names[k]), jo, laws[l]);
      spent += f.wall_time;
      const bool ok = f.fitted && f.converged;
      if (l == best || ok) kept = std::move(f), used = l;
      if (ok) break;
    }
    kept.wall_time = spent;
    finishJoint(k, withLaws(std::move(kept), w.tried, used, true));
  };
  // Signals of joint k from every log, and its first law's fit (or why there is none).
  auto first = [&](std::size_t k) {
    JointWork& w = jw[k];
    const std::string& name = names[k];
    bool link_missing = false;
    for (const MotorLog& l : logs) {
      const JointSeries* j = l.find(name);
      if (!j) continue;
      if (!j->has_link) {
        link_missing = true;
        continue;
      }
      if (j->theta.size() < 50)
        throw InputError(l.source, "time", "too short for identification (fewer than 50 samples)");
      for (Series& s : prepare(l, *j, jo)) w.ss.push_back(std::move(s));
    }
    if (w.ss.empty()) {
      w.skip = true;
      w.direct.joint = name;
      w.direct.message =
          link_missing ? "no link-side columns (q_, dq_): the motor-side fit needs q(t); not identifiable"
                       : fmt::format(
                             "no stretch of 50 samples with a link angle (link-stream gaps over {} s "
                             "are not bridged): not fitted",
                             jo.max_link_gap);
      w.signalled = true;
      w.prepared.set_value();
      return;
    }
    if (!jo.warm_start || nl == 1) {
      w.signalled = true;
      w.prepared.set_value();  // the signals are ready for the other laws' tasks
    }
    w.tried[0] = fitLaw(name, w.ss, nominal.find(name), jo, laws[0], nullptr,
                        jo.warm_start ? &w.warm : nullptr, subsample);
    if (!w.signalled) {
      w.signalled = true;
      w.prepared.set_value();  // the signals and the warm start are ready for the other laws' tasks
    }
  };
  // A queued final fit, if any (selection on a subsample).
  auto takeFinal = [&](std::size_t& k, bool wait) {
    std::unique_lock<std::mutex> lock(mu);
    if (wait) finals_cv.wait(lock, [&] { return !finals.empty() || finals_to_come == 0 || aborted; });
    if (finals.empty() || aborted) return false;
    k = finals.front();
    finals.pop_front();
    return true;
  };
  // The first failure is kept (rethrown after the workers end); waiting workers stop.
  auto fail = [&] {
    {
      std::lock_guard<std::mutex> lock(mu);
      if (!failure) failure = std::current_exception();
      aborted = true;
    }
    finals_cv.notify_all();
  };
  auto runFinal = [&](std::size_t k) {
    try {
      finalFit(k);
    } catch (...) {
      fail();
    }
  };
  auto work = [&] {
    for (;;) {
      std::size_t fk = 0;
      if (subsample && takeFinal(fk, false)) {
        runFinal(fk);
        continue;
      }
      const std::size_t t = next++;
      if (t >= tasks) break;
      // Every joint's first law, then (spring_first) every joint's second, then the rest joint by joint.
      const std::size_t nj = names.size(), lead = spring_first ? 2 : 1;
      const std::size_t k = t < lead * nj ? t % nj : (t - lead * nj) / (nl - lead);
      const std::size_t l = fit_order[t < lead * nj ? t / nj : lead + (t - lead * nj) % (nl - lead)];
      const bool second = spring_first && l == fit_order[1];
      JointWork& w = jw[k];
      try {
        if (l == 0) {
          try {
            first(k);
          } catch (...) {
            if (!w.signalled) w.skip = true, w.signalled = true, w.prepared.set_value();
            throw;
          }
        } else {
          w.ready.wait();
          if (spring_first && !second) {
            w.chosen.wait();
            if (w.choice && laws[l].dead_band != w.band) w.skipped[l] = 1;
          }
          if (!w.skip && !w.skipped[l])
            w.tried[l] = fitLaw(names[k], w.ss, nominal.find(names[k]), jo, laws[l],
                                jo.warm_start ? &w.warm : nullptr, nullptr, subsample);
          if (second) chooseSpring(w);
        }
        finishTask(k);
      } catch (...) {
        if (second && !w.chosen_signalled) w.chosen_signalled = true, w.spring_chosen.set_value();
        fail();
      }
    }
    // Every first pass is taken: the final fits still due, as their joints' first passes end.
    for (std::size_t fk = 0; subsample && takeFinal(fk, true);) runFinal(fk);
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
  if (!o.link.urdf.empty()) {
    // The motor-side K (where its fit converged) fixes the spring torque of the link-side balance.
    std::vector<std::pair<double, double>> k_known(names.size(), {0.0, 0.0});
    for (std::size_t k = 0; k < names.size(); ++k) {
      const JointResult& r = out.joints[k];
      if (r.fitted && r.converged && r.params[0].identifiable)
        k_known[k] = {r.params[0].value, r.params[0].sigma};
    }
    const auto l0 = std::chrono::steady_clock::now();
    const std::vector<LinkDampingEstimate> n = identifyLinkDamping(logs, nominal, names, o.link, k_known);
    for (std::size_t k = 0; k < names.size(); ++k) {
      LinkDampingEstimate& e = out.joints[k].link_damping = n[k];
      // Without a converged motor-side K the balance would need K_l, which the encoder noise
      // biases for a light link (the hanging foot): no number then.
      if (e.identifiable && !e.stiffness_fixed) {
        e.identifiable = false;
        e.message =
            "link damping N not identifiable: the spring torque K (theta - q) needs the motor-side K, "
            "whose fit did not converge or is not identifiable (a link-side K_l is biased by the encoder "
            "noise for a light link)";
      }
    }
    out.link_damping_wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - l0).count();
  } else {
    for (std::size_t k = 0; k < names.size(); ++k)
      out.joints[k].link_damping.joint = names[k],
      out.joints[k].link_damping.message = "link damping N: not attempted (no robot model given)";
  }
  out.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  return out;
}

model::PlantParams applyResult(const model::PlantParams& nominal, const IdentifyResult& result) {
  model::PlantParams p = nominal;
  for (const JointResult& r : result.joints) {
    // N comes from its own (link-side) regression.
    if (r.link_damping.identifiable)
      for (auto& j : p.joints)
        if (j.name == r.joint) j.link_damping = r.link_damping.value;
    if (!r.fitted || !r.converged) continue;  // a fit that did not converge is reported, not used
    for (auto& j : p.joints) {
      if (j.name != r.joint || j.mode != model::JointMode::Elastic) continue;
      if (r.params[0].identifiable) j.stiffness = r.params[0].value;
      if (r.params[0].identifiable && r.dead_band) j.backlash = r.backlash;
      if (r.params[1].identifiable) j.motor_damping = r.params[1].value;
      if (r.params[2].identifiable) j.motor_inertia = r.params[2].value;
      if (r.params[3].identifiable) {
        j.motor_coulomb = r.params[3].value;
        j.motor_coulomb_velocity = r.smooth_sign_velocity;
        // The Stribeck law kept: the plant's law (F_c + (F_s - F_c) exp(-(w / v_st)^2)) tanh(w / v_s)
        // is the fit's with F_s = F_c + the breakaway excess (docs/identification.md, "Friction law").
        if (r.friction_law == "stribeck" && r.stribeck_excess >= 0 && r.stribeck_velocity > 0) {
          j.motor_static_friction = r.params[3].value + r.stribeck_excess;
          j.motor_stribeck_velocity = r.stribeck_velocity;
        }
      }
    }
  }
  return p;
}

}  // namespace bruce::identification
