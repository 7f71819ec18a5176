#pragma once
// The motor side of one series-elastic joint, templated on the scalar so Ceres differentiates it
// by automatic differentiation (never through Simbody, whose types stay in model/):
//
//   J theta_dd + D theta_d + F_c tanh(theta_d / v_s) + K (theta - q - delta) = tau_m
//
// driven by the link angle q(t) and the motor torque tau_m(t). tau_m is held over each sample
// period (zero-order hold, as the 1 kHz loop applies it); q is the cubic Hermite interpolant of
// the sampled q and dq. One sample period is integrated with `substeps` classical RK4 steps.
//
// Example (double): MotorParams<double> p{250, 0.02, 0.00182, 0, 0};
//   std::array<double,2> x{theta0, dtheta0};
//   rk4Sample(p, v_s, tau_k, qk, dqk, qk1, dqk1, dt, 2, x);
#include <array>
#include <cmath>

namespace bruce::identification {

template <typename T>
struct MotorParams {
  T K;      ///< stiffness [N m/rad]
  T D;      ///< motor damping [N m s/rad]
  T J;      ///< motor inertia [kg m^2]
  T Fc;     ///< Coulomb friction [N m]
  T delta;  ///< spring offset (encoder zero of theta against q) [rad]
};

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

}  // namespace bruce::identification
