#pragma once
// An independent generator of hanging-rig identification logs for the tests of `bruce identify`.
//
// Written from the equations of docs/identification.md and the format of docs/logs.md only: it
// shares no code with the recorder (identification/src/recorder.cpp), the fit's motor model
// (motor_model.hpp) or the Simbody plant. What differs from the recorder on purpose:
// - link: one rigid pendulum per joint (inertia I, gravity torque m g l sin q, viscous N),
//   not the multibody leg;
// - excitation: a log-swept chirp (up, then down again) added to a motor-side PD hold, not a
//   random-phase multisine;
// - friction: smooth (tanh, v_s 0.5 rad/s: the fit's law), sharp Coulomb (tanh with v_s 0.01
//   rad/s, 50x sharper, integrated with steps short enough for its time constant) or Stribeck
//   (a breakaway torque F_s > F_c decaying over v_st, on the sharp sign) plus viscous D;
// - spring: linear, or with an exact (unsmoothed) dead band of width `backlash` (transmission
//   backlash: no torque while |theta - q - delta| < backlash / 2);
// - sensors: its own noise levels, encoder steps and sample rate; the on-board low-pass
//   y_k = (1 - a) y_{k-1} + a x_k on the three motor columns as docs/logs.md describes;
// - logs as rigs write them (RigOptions): a slower link stream with dropouts (empty cells),
//   timestamp jitter (the plant sampled at the jittered times), a clamped link (fixture).
// The truth stays with the test; the fit sees only the CSV file.
//
// Example:
//   RigLog r = generateRigLog(rigJoints(7, RigFriction::Sharp), RigOptions{}, 7);
//   writeRigCsv(r, "/tmp/rig.csv");   // then readMotorLog + identify
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace bruce::test {

enum class RigFriction { Smooth, Sharp, Stribeck };

inline const char* rigFrictionName(RigFriction f) {
  return f == RigFriction::Smooth ? "smooth" : f == RigFriction::Sharp ? "sharp" : "stribeck";
}

struct RigJoint {
  std::string name;
  // Motor side: J theta_dd + D theta_d + F(theta_d) + K (theta - q - delta) = tau.
  double K = 250, D = 0.02, J = 0.00182, Fc = 0.05, delta = 0.0;
  RigFriction friction = RigFriction::Smooth;
  double Fs = 0.075, v_st = 0.1;  ///< Stribeck breakaway torque [N m] and velocity [rad/s]
  /// Total width of the spring's dead band [rad] (0: a linear spring): the spring torque is
  /// K (d -+ backlash / 2) outside the band, 0 inside, d = theta - q - delta.
  double backlash = 0;
  // Link: I q_dd + N q_d + m g l sin(q) = K (theta - q - delta).
  double I = 0.01, mgl = 0.5, N = 0.004;
  // Excitation: tau = kp (theta_hold - theta_meas) - kd dtheta_meas + A chirp(t).
  double kp = 8.0, kd = 0.08, A = 1.0, f0 = 0.3, f1 = 40.0;
};

struct RigOptions {
  double duration = 14.0;                         ///< [s]
  double rate = 1000.0;                           ///< [Hz]
  int substeps = 40;                              ///< integration steps per sample (RK4)
  double alpha = 0.1;                             ///< on-board filter weight
  double motor_step = 2 * M_PI / (8192.0 * 9.0);  ///< 13-bit motor encoder behind a gear of 9
  double link_step = 2 * M_PI / 65536.0;          ///< 16-bit link encoder
  double n_theta = 3e-5, n_dtheta = 0.02, n_tau = 0.01, n_q = 2e-5, n_dq = 0.008;
  // Logs as rigs write them (docs/logs.md); the defaults give a plain 1 kHz log.
  double link_rate = 0;      ///< [Hz] link stream (q, dq) rate, 0 = every sample; a divisor of `rate`
  double link_dropout = 0;   ///< probability that a link sample starts a dropout (NaN cells)
  int link_dropout_max = 8;  ///< longest dropout [link samples]
  double jitter = 0;         ///< timestamps t_k = (k + U(-jitter, jitter)) / rate; the plant is sampled then
  bool clamped = false;      ///< link held in a fixture at q = `clamp_angle` (q column constant, dq 0)
  double clamp_angle = 0.2;
};

struct RigLog {
  std::vector<RigJoint> joints;  ///< the truth
  RigOptions options;
  unsigned long seed = 0;
  std::vector<double> time;
  /// Per joint, per sample: theta, dtheta, tau (filtered as logged), q, dq.
  std::vector<std::vector<std::array<double, 5>>> rows;
};

/// Hip pitch, knee and ankle of the right leg with seed-drawn truths around BRUCE's nominal
/// values (K +-15 %, D, J, F_c +-30 %) and pendulum links of the hanging leg's size.
inline std::vector<RigJoint> rigJoints(unsigned long seed, RigFriction friction) {
  std::mt19937_64 rng(seed * 104729ul + 17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto around = [&](double v, double rel) { return v * (1.0 + rel * u(rng)); };
  struct Link {
    const char* name;
    double K, I, mgl, A;
  };
  const Link links[3] = {{"hip_pitch_r", 250, 0.06, 2.5, 1.6},
                         {"knee_pitch_r", 250, 0.012, 0.6, 1.2},
                         {"ankle_pitch_r", 120, 0.0004, 0.04, 0.6}};
  std::vector<RigJoint> js;
  for (const Link& l : links) {
    RigJoint j;
    j.name = l.name;
    j.K = around(l.K, 0.15);
    j.D = around(0.02, 0.3);
    j.J = around(0.00182, 0.3);
    j.Fc = around(0.05, 0.3);
    j.delta = 0.003 * u(rng);
    j.friction = friction;
    j.Fs = 1.6 * j.Fc;
    j.I = around(l.I, 0.2);
    j.mgl = around(l.mgl, 0.2);
    j.N = around(0.004, 0.5);
    j.A = l.A;
    js.push_back(j);
  }
  return js;
}

/// Friction torque of the motor at rate v (without the viscous part).
inline double rigFriction(const RigJoint& j, double v) {
  switch (j.friction) {
    case RigFriction::Smooth:
      return j.Fc * std::tanh(v / 0.5);
    case RigFriction::Sharp:
      return j.Fc * std::tanh(v / 0.01);
    case RigFriction::Stribeck:
      return (j.Fc + (j.Fs - j.Fc) * std::exp(-(v / j.v_st) * (v / j.v_st))) * std::tanh(v / 0.01);
  }
  return 0;
}

inline RigLog generateRigLog(const std::vector<RigJoint>& joints, const RigOptions& o, unsigned long seed) {
  RigLog log;
  log.joints = joints;
  log.options = o;
  log.seed = seed;
  const double h = 1.0 / o.rate;
  const long n = static_cast<long>(std::floor(o.duration * o.rate)) + 1;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  // Timestamps and link dropouts from their own streams (the sensor noise draws stay as without them).
  std::mt19937_64 rng_t(seed * 31ul + 7);
  std::uniform_real_distribution<double> uj(-1.0, 1.0);
  log.time.resize(static_cast<std::size_t>(n));
  for (long k = 0; k < n; ++k)
    log.time[static_cast<std::size_t>(k)] =
        (static_cast<double>(k) + (k > 0 && o.jitter > 0 ? o.jitter * uj(rng_t) : 0.0)) * h;
  // Rows with a link sample: every (rate / link_rate)-th, minus the dropouts.
  std::vector<bool> link_ok(static_cast<std::size_t>(n), true);
  {
    const long every = o.link_rate > 0 ? std::max(1L, std::lround(o.rate / o.link_rate)) : 1;
    std::mt19937_64 rng_d(seed * 131ul + 3);
    std::uniform_real_distribution<double> ud(0.0, 1.0);
    long drop = 0;
    for (long k = 0; k < n; ++k) {
      if (k % every != 0) {
        link_ok[static_cast<std::size_t>(k)] = false;
        continue;
      }
      if (drop == 0 && o.link_dropout > 0 && ud(rng_d) < o.link_dropout)
        drop = 1 + static_cast<long>(ud(rng_d) * o.link_dropout_max);
      if (drop > 0) link_ok[static_cast<std::size_t>(k)] = false, --drop;
    }
  }
  log.rows.assign(joints.size(), std::vector<std::array<double, 5>>(static_cast<std::size_t>(n)));
  auto quant = [](double v, double step) { return step * std::round(v / step); };
  for (std::size_t ji = 0; ji < joints.size(); ++ji) {
    const RigJoint& j = joints[ji];
    // Chirp phase: log-swept f0 -> f1 over the first half, back down over the second.
    const double T2 = 0.5 * o.duration, r = std::log(j.f1 / j.f0);
    auto phaseUp = [&](double t) { return 2 * M_PI * j.f0 * T2 / r * (std::exp(r * t / T2) - 1.0); };
    auto chirp = [&](double t) {
      if (t <= T2) return std::sin(phaseUp(t));
      // Mirror: the down-sweep continues the phase with a falling frequency.
      return std::sin(2.0 * phaseUp(T2) - phaseUp(2 * T2 - t));
    };
    // Equilibrium at rest (hanging straight down, no torque): q = 0, theta = delta. Clamped: the
    // link held at the clamp angle, the PD holding the motor where the spring is relaxed.
    const double q_c = o.clamped ? o.clamp_angle : 0.0;
    double th = j.delta + q_c, w = 0, q = q_c, dq = 0;
    double fth = 0, fw = 0, ftau = 0;  // on-board filter states
    const double hold = j.delta + q_c;
    auto deriv = [&](double tau, const std::array<double, 4>& x, std::array<double, 4>& dx) {
      const double d = x[0] - x[2] - j.delta, hb = 0.5 * j.backlash;
      const double spring = j.backlash <= 0 ? j.K * d
                            : d > hb        ? j.K * (d - hb)
                            : d < -hb       ? j.K * (d + hb)
                                            : 0.0;
      dx[0] = x[1];
      dx[1] = (tau - j.D * x[1] - rigFriction(j, x[1]) - spring) / j.J;
      dx[2] = o.clamped ? 0.0 : x[3];
      dx[3] = o.clamped ? 0.0 : (spring - j.N * x[3] - j.mgl * std::sin(x[2])) / j.I;
    };
    double m_th = th, m_w = 0;  // last raw measurement (what the PD sees)
    for (long k = 0; k < n; ++k) {
      const double t = log.time[static_cast<std::size_t>(k)];
      // Measure.
      const double raw_th = quant(th + o.n_theta * g(rng), o.motor_step);
      const double raw_w = w + o.n_dtheta * g(rng);
      double raw_q = quant(q + o.n_q * g(rng), o.link_step);
      double raw_dq = dq + o.n_dq * g(rng);
      if (o.clamped) raw_q = q_c, raw_dq = 0.0;  // a fixture: the clamp angle, no encoder
      if (!link_ok[static_cast<std::size_t>(k)]) raw_q = raw_dq = std::nan("");
      m_th = raw_th, m_w = raw_w;
      // Command held over [t_k, t_k+1): PD on the measured motor state plus the chirp.
      const double tau = j.kp * (hold - m_th) - j.kd * m_w + j.A * chirp(t);
      const double raw_tau = tau + o.n_tau * g(rng);
      if (k == 0) {
        fth = raw_th, fw = raw_w, ftau = raw_tau;
      } else {
        fth = (1 - o.alpha) * fth + o.alpha * raw_th;
        fw = (1 - o.alpha) * fw + o.alpha * raw_w;
        ftau = (1 - o.alpha) * ftau + o.alpha * raw_tau;
      }
      log.rows[ji][static_cast<std::size_t>(k)] = {fth, fw, ftau, raw_q, raw_dq};
      // Integrate to the next sample (at its own, jittered time).
      const double step = o.jitter > 0 && k + 1 < n ? log.time[static_cast<std::size_t>(k + 1)] - t : h;
      const double hs = step / o.substeps;
      std::array<double, 4> x{th, w, q, dq}, k1, k2, k3, k4, y;
      for (int s = 0; s < o.substeps; ++s) {
        deriv(tau, x, k1);
        for (int i = 0; i < 4; ++i) y[i] = x[i] + 0.5 * hs * k1[i];
        deriv(tau, y, k2);
        for (int i = 0; i < 4; ++i) y[i] = x[i] + 0.5 * hs * k2[i];
        deriv(tau, y, k3);
        for (int i = 0; i < 4; ++i) y[i] = x[i] + hs * k3[i];
        deriv(tau, y, k4);
        for (int i = 0; i < 4; ++i) x[i] += hs / 6.0 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
      }
      th = x[0], w = x[1], q = x[2], dq = x[3];
      if (!std::isfinite(th) || !std::isfinite(q)) throw std::runtime_error("rig generator diverged");
    }
  }
  return log;
}

/// The log as docs/logs.md specifies it.
/// Missing link cells (NaN) are written empty, as a logger merging a slower stream would.
inline void writeRigCsv(const RigLog& log, const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + path);
  std::fprintf(f, "# experiment: hanging\n# onboard_filter: %.17g\n# seed: %lu\n# excitation: rig chirp\n",
               log.options.alpha, log.seed);
  std::fprintf(f, "time[s]");
  for (const RigJoint& j : log.joints)
    std::fprintf(f, ",theta_%s[rad],dtheta_%s[rad/s],tau_%s[N m],q_%s[rad],dq_%s[rad/s]", j.name.c_str(),
                 j.name.c_str(), j.name.c_str(), j.name.c_str(), j.name.c_str());
  std::fprintf(f, "\n");
  for (std::size_t k = 0; k < log.time.size(); ++k) {
    std::fprintf(f, "%.10g", log.time[k]);
    for (std::size_t ji = 0; ji < log.joints.size(); ++ji)
      for (const double v : log.rows[ji][k])
        if (std::isnan(v))
          std::fprintf(f, ",");
        else
          std::fprintf(f, ",%.10g", v);
    std::fprintf(f, "\n");
  }
  std::fclose(f);
}

}  // namespace bruce::test
