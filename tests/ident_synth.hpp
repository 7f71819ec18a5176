#pragma once
// Synthetic motor-side logs for the identification tests: the motor equation integrated finely
// (RK4, 20 steps per sample) against an analytic link motion q(t), a multisine motor torque
// held over each sample, then the recorder's sensor model. No Simbody involved.
#include "bruce/identification/motor_log.hpp"
#include "bruce/identification/motor_model.hpp"
#include "bruce/identification/recorder.hpp"
#include "test_support.hpp"

#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace bruce::test {

struct SynthJoint {
  std::string name = "knee_pitch_r";
  identification::MotorParams<double> p{250.0, 0.02, 0.00182, 0.05, 0.004};
  double amplitude = 1.5;  ///< torque multisine peak [N m]
  bool constant = false;   ///< constant torque, still link: nothing to identify
};

/// The ten leg joints (issue 4's timing target), stiffness 120 + 15 i N m/rad, the rest the defaults.
inline std::vector<SynthJoint> tenLegJoints() {
  const char* names[10] = {"hip_yaw_r", "hip_pitch_r", "hip_roll_r", "knee_pitch_r", "ankle_pitch_r",
                           "hip_yaw_l", "hip_pitch_l", "hip_roll_l", "knee_pitch_l", "ankle_pitch_l"};
  std::vector<SynthJoint> js;
  for (int i = 0; i < 10; ++i) {
    SynthJoint j;
    j.name = names[i];
    j.p.K = 120.0 + 15.0 * i;
    js.push_back(j);
  }
  return js;
}

/// The recorder's hanging experiment on the bundled robot, noise-free and unquantised, 12 digits in
/// the log: the simulated truth logs of the identification tests.
inline identification::RecordOptions noiseFreeHanging(const std::vector<std::string>& joints, double duration,
                                                      double settle, unsigned long seed) {
  identification::RecordOptions o;
  o.urdf = urdf();
  o.plant = plantYaml();
  o.duration = duration;
  o.settle = settle;
  o.joints = joints;
  o.sensor.noise = false;
  o.sensor.quantise = false;
  o.digits = 12;
  o.seed = seed;
  return o;
}

/// noiseFreeHanging on the one joint `joint`, the truth plant's parameters of that joint changed by
/// `change(JointParams&)` (RecordOptions::modify).
template <class Change>
inline identification::RecordOptions noiseFreeHangingWith(const std::string& joint, double duration,
                                                          double settle, unsigned long seed, Change change) {
  identification::RecordOptions o = noiseFreeHanging({joint}, duration, settle, seed);
  o.modify = [joint, change](model::PlantParams& p) {
    for (auto& j : p.joints)
      if (j.name == joint) change(j);
  };
  return o;
}

inline identification::MotorLog synthLog(const std::vector<SynthJoint>& joints, double duration,
                                         const identification::SensorOptions& sensor, unsigned long seed,
                                         double v_s = 0.5) {
  using namespace bruce::identification;
  const double h = 1e-3;
  const long n = static_cast<long>(std::lround(duration / h)) + 1;
  MotorLog log;
  log.source = "<synthetic>";
  log.dt = h;
  log.filter_alpha = sensor.actuator.filter_alpha;
  log.time = Eigen::VectorXd::LinSpaced(n, 0.0, h * static_cast<double>(n - 1));
  const int nj = static_cast<int>(joints.size());
  std::vector<Eigen::MatrixXd> truth(static_cast<std::size_t>(nj), Eigen::MatrixXd(n, 5));
  std::mt19937_64 rng(seed * 7919 + 3);
  std::uniform_real_distribution<double> u(0, 2 * M_PI);
  for (int j = 0; j < nj; ++j) {
    const SynthJoint& sj = joints[static_cast<std::size_t>(j)];
    const int m = 20;
    std::vector<double> f(m), ph(m), fq(3), phq(3);
    for (int k = 0; k < m; ++k)
      f[static_cast<std::size_t>(k)] = 2 * M_PI * 0.5 * std::pow(160.0, k / (m - 1.0)),
      ph[static_cast<std::size_t>(k)] = u(rng);
    for (int k = 0; k < 3; ++k)
      fq[static_cast<std::size_t>(k)] = 2 * M_PI * (0.3 + 0.9 * k), phq[static_cast<std::size_t>(k)] = u(rng);
    auto qa = [&](double t, double& q, double& dq) {
      q = 0.1, dq = 0;
      if (sj.constant) return;
      for (int k = 0; k < 3; ++k) {
        const double w = fq[static_cast<std::size_t>(k)];
        q += 0.05 * std::sin(w * t + phq[static_cast<std::size_t>(k)]);
        dq += 0.05 * w * std::cos(w * t + phq[static_cast<std::size_t>(k)]);
      }
    };
    auto tau_at = [&](long i) {
      if (sj.constant) return 0.8;
      double v = 0;
      for (int k = 0; k < m; ++k)
        v += std::sin(f[static_cast<std::size_t>(k)] * static_cast<double>(i) * h +
                      ph[static_cast<std::size_t>(k)]);
      return sj.amplitude * v / 8.0;
    };
    double q0, dq0;
    qa(0, q0, dq0);
    std::array<double, 2> x{q0 + sj.p.delta + (tau_at(0)) / sj.p.K, 0.0};
    auto& T = truth[static_cast<std::size_t>(j)];
    for (long i = 0; i < n; ++i) {
      double q, dq;
      qa(static_cast<double>(i) * h, q, dq);
      const double tau = tau_at(i);
      T.row(i) << x[0], x[1], tau, q, dq;
      // Fine integration with the analytic q inside the sample.
      const int sub = 20;
      for (int s = 0; s < sub; ++s) {
        const double t0 = static_cast<double>(i) * h + s * h / sub;
        double qq0, qq1, qqm, d0, d1, dm;
        qa(t0, qq0, d0);
        qa(t0 + h / sub, qq1, d1);
        qa(t0 + 0.5 * h / sub, qqm, dm);
        const double hs = h / sub;
        auto acc = [&](double qq, double th, double w) { return motorAccel(sj.p, v_s, tau, qq, th, w); };
        const double k1x = x[1], k1v = acc(qq0, x[0], x[1]);
        const double k2x = x[1] + 0.5 * hs * k1v, k2v = acc(qqm, x[0] + 0.5 * hs * k1x, k2x);
        const double k3x = x[1] + 0.5 * hs * k2v, k3v = acc(qqm, x[0] + 0.5 * hs * k2x, k3x);
        const double k4x = x[1] + hs * k3v, k4v = acc(qq1, x[0] + hs * k3x, k4x);
        x[0] += hs / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
        x[1] += hs / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      }
    }
  }
  SensorModel sm(sensor, nj, seed);
  Eigen::VectorXd th(nj), w(nj), tq(nj), q(nj), dq(nj), a, b, c, d, e;
  for (int j = 0; j < nj; ++j) {
    identification::JointSeries s;
    s.name = joints[static_cast<std::size_t>(j)].name;
    s.has_link = true;
    s.theta.resize(n), s.dtheta.resize(n), s.tau.resize(n), s.q.resize(n), s.dq.resize(n);
    log.joints.push_back(s);
  }
  for (long i = 0; i < n; ++i) {
    for (int j = 0; j < nj; ++j) {
      const auto& T = truth[static_cast<std::size_t>(j)];
      th[j] = T(i, 0), w[j] = T(i, 1), tq[j] = T(i, 2), q[j] = T(i, 3), dq[j] = T(i, 4);
    }
    sm.measure(th, w, tq, q, dq, a, b, c, d, e);
    for (int j = 0; j < nj; ++j) {
      auto& s = log.joints[static_cast<std::size_t>(j)];
      s.theta[i] = a[j], s.dtheta[i] = b[j], s.tau[i] = c[j], s.q[i] = d[j], s.dq[i] = e[j];
    }
  }
  return log;
}

inline identification::SensorOptions noiseFree() {
  identification::SensorOptions s;
  s.noise = false;
  s.quantise = false;
  return s;
}

}  // namespace bruce::test
