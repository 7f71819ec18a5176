#pragma once
// The motor side of one series-elastic joint, templated on the scalar (double, or Ceres Jets in the
// tests), with its forward sensitivities for the fit (rk4SampleSens; never through Simbody, whose
// types stay in model/):
//
//   J theta_dd + D theta_d + F_c tanh(theta_d / v_s) + K phi_b(theta - q - delta) = tau_m
//
// with phi_b(d) = d for a linear spring, or the smoothed dead band of total width b (transmission
// backlash: deadBand below) when MotorParams::dead_band is set; driven by the link angle q(t) and the motor
// torque tau_m(t). tau_m is held over each sample period (zero-order hold, as the 1 kHz loop applies it); q
// is the cubic Hermite interpolant of the sampled q and dq. One sample period is integrated with `substeps`
// classical RK4 steps.
//
// Example (double): MotorParams<double> p{250, 0.02, 0.00182, 0, 0};
//   std::array<double,2> x{theta0, dtheta0};
//   rk4Sample(p, v_s, tau_k, qk, dqk, qk1, dqk1, dt, 2, x);
#include <array>
#include <cmath>

namespace bruce::identification {

template <typename T>
struct MotorParams {
  T K;                     ///< stiffness [N m/rad]
  T D;                     ///< motor damping [N m s/rad]
  T J;                     ///< motor inertia [kg m^2]
  T Fc;                    ///< Coulomb friction [N m]
  T delta;                 ///< spring offset (encoder zero of theta against q) [rad]
  T backlash = T(0);       ///< total width b of the spring's dead band [rad] (used when dead_band)
  bool dead_band = false;  ///< false: a linear spring (bit for bit the law without backlash)
};

/// Smoothing width eps of the fit's dead band [rad]: |x| is sqrt(x^2 + eps^2) at the band's two
/// corners, so the spring law and its derivatives are smooth for the solver. 0.1 mrad is 3 % of
/// the 3 mrad band of the hardware-like truth and 2 encoder steps of the link side (17 bit).
constexpr double kDeadBandSmoothing = 1e-4;

/// The spring's effective deflection through a dead band of total width b: d - clamp(d, -b/2, b/2),
/// with clamp(d, -a, a) = (|d + a| - |d - a|) / 2 and |x| smoothed by kDeadBandSmoothing. Exactly d
/// at b = 0; the model's law (docs/hardware_truth.md) in the limit eps -> 0. A negative b is a
/// spring stiffer about zero (the fit may cross it; such a fit is not kept).
template <typename T>
inline T deadBand(const T& d, const T& b) {
  using std::sqrt;
  const T a = 0.5 * b;
  constexpr double e2 = kDeadBandSmoothing * kDeadBandSmoothing;
  return d - 0.5 * (sqrt((d + a) * (d + a) + e2) - sqrt((d - a) * (d - a) + e2));
}

/// deadBand and its partial derivatives by d and by b.
inline double deadBandSens(double d, double b, double& by_d, double& by_b) {
  const double a = 0.5 * b;
  constexpr double e2 = kDeadBandSmoothing * kDeadBandSmoothing;
  const double s1 = std::sqrt((d + a) * (d + a) + e2), s2 = std::sqrt((d - a) * (d - a) + e2);
  const double u1 = (d + a) / s1, u2 = (d - a) / s2;
  by_d = 1.0 - 0.5 * (u1 - u2);
  by_b = -0.25 * (u1 + u2);
  return d - 0.5 * (s1 - s2);
}

/// Cubic Hermite interpolation on [0, h] at s in [0, 1].
inline void hermite(double q0, double dq0, double q1, double dq1, double h, double s, double& q, double& dq) {
  const double s2 = s * s, s3 = s2 * s;
  q = (2 * s3 - 3 * s2 + 1) * q0 + (s3 - 2 * s2 + s) * h * dq0 + (-2 * s3 + 3 * s2) * q1 +
      (s3 - s2) * h * dq1;
  dq = ((6 * s2 - 6 * s) * q0 + (3 * s2 - 4 * s + 1) * h * dq0 + (-6 * s2 + 6 * s) * q1 +
        (3 * s2 - 2 * s) * h * dq1) /
       h;
}

/// The Stribeck part of the friction law (docs/identification.md): a breakaway excess F_s over
/// the Coulomb level that decays with the rate, F_s exp(-(theta_d / v_st)^2) s(theta_d), on the
/// same sign function s as the Coulomb term.
template <typename T>
struct StribeckParams {
  T Fs;   ///< breakaway excess over F_c [N m]
  T vst;  ///< Stribeck velocity [rad/s]
};

template <typename T>
inline T motorAccel(const MotorParams<T>& p, double v_s, double tau, double q, const T& th, const T& dth,
                    const StribeckParams<T>* st = nullptr) {
  using std::exp;
  using std::tanh;
  const T sgn = tanh(dth / v_s);
  T fr = p.Fc * sgn;
  if (st) {
    const T u = dth / st->vst;
    fr += st->Fs * exp(-(u * u)) * sgn;
  }
  if (p.dead_band) return (tau - p.D * dth - fr - p.K * deadBand(T(th - q - p.delta), p.backlash)) / p.J;
  return (tau - p.D * dth - fr - p.K * (th - q - p.delta)) / p.J;
}

/// Advance x = (theta, theta_dot) by one sample period h with `substeps` RK4 steps. The link
/// angle inside the period comes from Hermite interpolation of (q0, dq0) -> (q1, dq1).
template <typename T>
inline void rk4Sample(const MotorParams<T>& p, double v_s, double tau, double q0, double dq0, double q1,
                      double dq1, double h, int substeps, std::array<T, 2>& x,
                      const StribeckParams<T>* st = nullptr) {
  const double hs = h / substeps;
  double qa, qm, qb, dummy;
  hermite(q0, dq0, q1, dq1, h, 0.0, qa, dummy);
  for (int i = 0; i < substeps; ++i) {
    const double s0 = static_cast<double>(i) / substeps;
    hermite(q0, dq0, q1, dq1, h, s0 + 0.5 / substeps, qm, dummy);
    hermite(q0, dq0, q1, dq1, h, s0 + 1.0 / substeps, qb, dummy);
    const T th = x[0], w = x[1];
    const T k1x = w, k1v = motorAccel(p, v_s, tau, qa, th, w, st);
    const T k2x = w + 0.5 * hs * k1v, k2v = motorAccel(p, v_s, tau, qm, T(th + 0.5 * hs * k1x), k2x, st);
    const T k3x = w + 0.5 * hs * k2v, k3v = motorAccel(p, v_s, tau, qm, T(th + 0.5 * hs * k2x), k3x, st);
    const T k4x = w + hs * k3v, k4v = motorAccel(p, v_s, tau, qb, T(th + hs * k3x), k4x, st);
    x[0] = th + (hs / 6.0) * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    x[1] = w + (hs / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    qa = qb;
  }
}

/// Forward sensitivities of one sample period (the analytic Jacobian of rk4Sample, used by the fit
/// instead of automatic differentiation): the state x = (theta, theta_dot) and its derivatives
/// dx/dz for N directions z = (K, D, J, F_c, delta, theta_0, theta_dot_0[, F_s, v_st][, b]) in
/// physical units (N = 7; 9 with the Stribeck part; 8 with the dead band b; 10 with both). x and the values
/// are computed exactly as rk4Sample<double> computes them; the derivative columns are the RK4 scheme
/// differentiated (not the ODE's sensitivity equation integrated separately), so they are the exact
/// derivatives of the discrete map. Initialise with MotorSensitivity::start.
template <int N>
struct MotorSensitivity {
  static_assert(N >= 7 && N <= 10,
                "7 directions (K, D, J, F_c, delta, theta_0, theta_dot_0), + F_s, v_st (9), + b (8, 10)");
  static constexpr bool kStribeck = N == 9 || N == 10;  ///< directions 7, 8: F_s, v_st
  static constexpr bool kDeadBand = N == 8 || N == 10;  ///< direction N - 1: the band width b
  std::array<double, 2> x{};
  std::array<double, N> sth{}, sw{};  ///< d theta / dz, d theta_dot / dz
  /// The state at a segment's start: its own initial state, so dx/dx0 = I and dx/dp = 0.
  void start(double theta, double dtheta) {
    x = {theta, dtheta};
    sth.fill(0.0), sw.fill(0.0);
    sth[5] = 1.0, sw[6] = 1.0;
  }
};

namespace detail {

/// motorAccel<double> and its derivative along every direction of the stage state (th, w) with
/// sensitivities (sth, sw): out = a_th sth + a_w sw + a_z.
template <int N>
inline double motorAccelSens(const MotorParams<double>& p, double v_s, double tau, double q, double th,
                             double dth, const std::array<double, N>& sth, const std::array<double, N>& sw,
                             const StribeckParams<double>* st, std::array<double, N>& out) {
  using std::exp;
  using std::tanh;
  const double sgn = tanh(dth / v_s);
  double fr = p.Fc * sgn;
  const double dsgn = (1.0 - sgn * sgn) / v_s;  // d sgn / d theta_dot
  double dfr_dw = p.Fc * dsgn, dfr_dfs = 0, dfr_dvst = 0;
  if (st) {
    const double u = dth / st->vst;
    const double e = exp(-(u * u));
    fr += st->Fs * e * sgn;
    const double de_dw = -2.0 * u * e / st->vst, de_dvst = 2.0 * u * u * e / st->vst;
    dfr_dw += st->Fs * (e * dsgn + sgn * de_dw);
    dfr_dfs = e * sgn;
    dfr_dvst = st->Fs * sgn * de_dvst;
  }
  double defl = th - q - p.delta, slope = 1.0, by_b = 0.0;  // phi_b(d) and its partials
  if constexpr (MotorSensitivity<N>::kDeadBand) defl = deadBandSens(defl, p.backlash, slope, by_b);
  const double acc = MotorSensitivity<N>::kDeadBand ? (tau - p.D * dth - fr - p.K * defl) / p.J
                                                    : (tau - p.D * dth - fr - p.K * (th - q - p.delta)) / p.J;
  const double ij = 1.0 / p.J;
  const double a_th = -p.K * slope * ij, a_w = -(p.D + dfr_dw) * ij;
  for (int z = 0; z < N; ++z) out[z] = a_th * sth[z] + a_w * sw[z];
  out[0] -= defl * ij;
  out[1] -= dth * ij;
  out[2] -= acc * ij;
  out[3] -= sgn * ij;
  out[4] += p.K * slope * ij;
  if constexpr (MotorSensitivity<N>::kStribeck) {
    out[7] -= dfr_dfs * ij;
    out[8] -= dfr_dvst * ij;
  }
  if constexpr (MotorSensitivity<N>::kDeadBand) out[N - 1] -= p.K * by_b * ij;
  return acc;
}

}  // namespace detail

/// rk4Sample with forward sensitivities (MotorSensitivity): the same state update, bit for bit, and
/// its derivatives. `st` must be given exactly when N is 9 or 10 (the Stribeck part); `p.dead_band`
/// must be set exactly when N is 8 or 10.
template <int N>
inline void rk4SampleSens(const MotorParams<double>& p, double v_s, double tau, double q0, double dq0,
                          double q1, double dq1, double h, int substeps, MotorSensitivity<N>& m,
                          const StribeckParams<double>* st = nullptr) {
  using A = std::array<double, N>;
  const double hs = h / substeps;
  double qa, qm, qb, dummy;
  hermite(q0, dq0, q1, dq1, h, 0.0, qa, dummy);
  A d1, d2, d3, d4, s2, s3, s4, w2, w3, w4;
  for (int i = 0; i < substeps; ++i) {
    const double s0 = static_cast<double>(i) / substeps;
    hermite(q0, dq0, q1, dq1, h, s0 + 0.5 / substeps, qm, dummy);
    hermite(q0, dq0, q1, dq1, h, s0 + 1.0 / substeps, qb, dummy);
    const double th = m.x[0], w = m.x[1];
    const double k1x = w, k1v = detail::motorAccelSens<N>(p, v_s, tau, qa, th, w, m.sth, m.sw, st, d1);
    const double hh = 0.5 * hs;
    for (int z = 0; z < N; ++z) s2[z] = m.sth[z] + hh * m.sw[z], w2[z] = m.sw[z] + hh * d1[z];
    const double k2x = w + 0.5 * hs * k1v,
                 k2v = detail::motorAccelSens<N>(p, v_s, tau, qm, th + 0.5 * hs * k1x, k2x, s2, w2, st, d2);
    for (int z = 0; z < N; ++z) s3[z] = m.sth[z] + hh * w2[z], w3[z] = m.sw[z] + hh * d2[z];
    const double k3x = w + 0.5 * hs * k2v,
                 k3v = detail::motorAccelSens<N>(p, v_s, tau, qm, th + 0.5 * hs * k2x, k3x, s3, w3, st, d3);
    for (int z = 0; z < N; ++z) s4[z] = m.sth[z] + hs * w3[z], w4[z] = m.sw[z] + hs * d3[z];
    const double k4x = w + hs * k3v,
                 k4v = detail::motorAccelSens<N>(p, v_s, tau, qb, th + hs * k3x, k4x, s4, w4, st, d4);
    m.x[0] = th + (hs / 6.0) * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    m.x[1] = w + (hs / 6.0) * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    for (int z = 0; z < N; ++z) {
      m.sth[z] += (hs / 6.0) * (m.sw[z] + 2.0 * w2[z] + 2.0 * w3[z] + w4[z]);
      m.sw[z] += (hs / 6.0) * (d1[z] + 2.0 * d2[z] + 2.0 * d3[z] + d4[z]);
    }
    qa = qb;
  }
}

}  // namespace bruce::identification
