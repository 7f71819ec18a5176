// Wall time of one QP control step (bruce::control::QpBalance::compute) on the standing robot,
// pushed with the paper's 0.2 N s: median, p90 and max over every tick of a 3 s run, for each
// solver: the preallocated Goldfarb-Idnani (the default) and each ALGLIB minqp algorithm. Usage: bench_qp
// [--config FILE] [--seconds S]
#include "bruce/control/qp_balance.hpp"
#include "bruce/scenario/config.hpp"
#include "fixtures.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  std::string config = bruce::scenario::bundledConfig();
  double seconds = 3.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--config"))
      config = argv[i + 1];
    else if (!std::strcmp(argv[i], "--seconds"))
      seconds = std::atof(argv[i + 1]);
  }
  const bruce::control::QpAlgorithm algos[] = {
      bruce::control::QpAlgorithm::GoldfarbIdnani, bruce::control::QpAlgorithm::DenseIpm,
      bruce::control::QpAlgorithm::DenseAul, bruce::control::QpAlgorithm::Bleic};
  const char* names[] = {"G-I", "DENSE-IPM", "DENSE-AUL", "BLEIC"};
  std::printf("%-10s %8s %10s %10s %10s %10s %10s %8s %6s\n", "algorithm", "ticks", "median_us", "p90_us",
              "p99_us", "max_us", "iters/tick", "failed", "fell");
  for (int a = 0; a < 4; ++a) {
    try {
      bruce::test::StandingRobot robot(true, config);
      bruce::control::QpBalanceOptions opt;
      opt.algorithm = algos[a];
      bruce::control::QpBalance qp(opt);
      bruce::test::TimedController timed(qp);
      bruce::model::Simulation& sim = robot.settle(&timed);
      timed.us.clear();
      long iters = 0;  // solver iterations of the timed ticks
      const double z0 = sim.observation().com_W.z();
      sim.runUntil(sim.time() + seconds,
                   [&](const bruce::Observation&, const Eigen::VectorXd&) { iters += qp.info().iterations; });
      std::vector<double> us = timed.us;
      std::sort(us.begin(), us.end());
      const bool fell = sim.observation().com_W.z() < z0 - 0.01 || qp.info().stopped;
      std::printf("%-10s %8zu %10.1f %10.1f %10.1f %10.1f %10.1f %8ld %6s\n", names[a], us.size(),
                  us[us.size() / 2], us[us.size() * 9 / 10], us[us.size() * 99 / 100], us.back(),
                  static_cast<double>(iters) / static_cast<double>(us.size()), qp.info().failures,
                  fell ? "yes" : "no");
    } catch (const std::exception& e) {
      std::printf("%-10s failed: %s\n", names[a], e.what());
    }
  }
  // Motor-side damping of the spring rate, -d_m (theta_dot - q_dot): RMS spring rate over the
  // second after the push, peak horizontal CoM error, and whether it fell (default solver).
  std::printf("\n%-8s %14s %12s %6s %10s\n", "d_m", "rms_rate_rad/s", "peak_mm", "fell", "saturated");
  for (const double dm : {0.0, 0.05, 0.1, 0.2, 0.3, 0.6, 1.0}) {
    try {
      bruce::test::StandingRobot robot(true, config);
      bruce::model::Plant* plant = robot.plant.get();
      bruce::control::QpBalanceOptions opt;
      opt.motor_damping = dm;
      bruce::control::QpBalance qp(opt);
      bruce::model::Simulation& sim = robot.settle(&qp);
      const Eigen::Vector3d c0 = sim.observation().com_W;
      const double t_push = plant->push().start;
      double ss = 0, peak = 0;
      long n = 0;
      sim.runUntil(t_push + 1.0, [&](const bruce::Observation& o, const Eigen::VectorXd&) {
        peak = std::max(peak, (o.com_W - c0).head<2>().norm());
        if (o.t < t_push) return;
        for (Eigen::Index i = 0; i < o.motor_vel.size(); ++i) {
          const double r = o.motor_vel[i] - o.joint_vel[o.actuator_joint[i]];
          ss += r * r;
          ++n;
        }
      });
      const bool fell = sim.observation().com_W.z() < c0.z() - 0.01 || qp.info().stopped;
      std::printf("%-8.2f %14.4f %12.2f %6s %10ld\n", dm, std::sqrt(ss / static_cast<double>(n)), 1e3 * peak,
                  fell ? "yes" : "no", sim.counters().saturated_ticks);
    } catch (const std::exception& e) {
      std::printf("%-8.2f failed: %s\n", dm, e.what());
    }
  }
  return 0;
}
